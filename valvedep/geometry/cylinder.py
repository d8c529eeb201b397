"""The DFG 2D-1 benchmark channel with a circular cylinder (Schäfer & Turek 1996).

Channel ``[0, 2.2] × [0, 0.41]`` m, cylinder of radius 0.05 m centred at (0.2, 0.2).

Mesh (our own, no external mesher): an O-grid ring around the cylinder blended
(transfinite, along straight rays) between the circle and the square
``[0.1, 0.3]²``, with ``n_side`` cells per quarter of the circle at equal angles and radial
cells growing geometrically from an aspect ratio of about one at the wall; eight
tensor-product blocks fill the rest of the channel with matching node distributions and a
geometric coarsening towards the outlet. Quads are split into triangles; the mesh is made
quadratic (``MeshTri2``) with the midpoints of the cylinder facets moved onto the circle, so
the P2 geometry error is O(h³) and does not pollute the drag and lift. Why this layout: the
drag and lift live in a thin layer at the cylinder, which the O-grid resolves with
near-square, wall-aligned cells; the vertices at (0.15, 0.2) and (0.25, 0.2) exist on every
level (the Δp points); and the whole hierarchy is reproducible from one integer.
"""

from __future__ import annotations

import numpy as np
from skfem import MeshTri1, MeshTri2

from ..errors import GeometryError
from .domain import make_domain
from .meshing import graded_points, merge_blocks, split_quads, orient_ccw

CENTRE = (0.2, 0.2)
RADIUS = 0.05
LENGTH = 2.2
HEIGHT = 0.41
_BOX = 0.1  # half width of the square around the cylinder


def _ring_t(n_r: int, first: float) -> np.ndarray:
    """Geometric radial parameters 0 = t_0 < … < t_n = 1 with ``t_1 ≈ first``."""
    if first * n_r >= 1.0:
        return np.linspace(0.0, 1.0, n_r + 1)
    lo, hi = 1.0 + 1e-9, 2.0
    for _ in range(200):  # bisection for the growth ratio q: (q-1)/(q^n-1) = first
        q = 0.5 * (lo + hi)
        if (q - 1.0) / (q ** n_r - 1.0) > first:
            lo = q
        else:
            hi = q
    q = 0.5 * (lo + hi)
    return (q ** np.arange(n_r + 1) - 1.0) / (q ** n_r - 1.0)


def cylinder_channel(n_side: int = 16):
    """Mesh the DFG benchmark channel; ``n_side`` cells per quarter circle (≥ 4, even).

    Returns
    -------
    Domain
        Curved (``MeshTri2``) mesh with tags ``inlet`` (x = 0), ``outlet`` (x = 2.2),
        ``wall`` (y = 0 and y = 0.41) and ``cylinder``. ``info['front']``/``info['back']``
        are the vertex indices of (0.15, 0.2) and (0.25, 0.2).
    """
    if not (isinstance(n_side, (int, np.integer)) and n_side >= 4 and n_side % 2 == 0
            and n_side <= 512):
        raise GeometryError(f"n_side = {n_side!r} is not allowed: must be an even integer "
                            "from 4 to 512")
    cx, cy = CENTRE
    a = _BOX
    phi = np.linspace(-np.pi / 4, np.pi / 4, n_side + 1)
    s = a * np.tan(phi)                                   # positions along a square side
    dphi = phi[1] - phi[0]
    n_r = max(4, int(round(0.75 * n_side)))
    t = _ring_t(n_r, first=RADIUS * dphi / (a - RADIUS))
    blocks = []
    # ring: right, top, left, bottom quarter (angle = base + phi), i along the side
    for base, side in ((0.0, lambda s: (cx + a + 0 * s, cy + s)),
                       (np.pi / 2, lambda s: (cx - s, cy + a + 0 * s)),
                       (np.pi, lambda s: (cx - a + 0 * s, cy - s)),
                       (1.5 * np.pi, lambda s: (cx + s, cy - a + 0 * s))):
        ang = base + phi
        circ = np.column_stack([cx + RADIUS * np.cos(ang), cy + RADIUS * np.sin(ang)])
        sq = np.column_stack(side(s))
        grid = circ[:, None, :] * (1 - t)[None, :, None] + sq[:, None, :] * t[None, :, None]
        blocks.append(grid)
    # tensor blocks around the box
    h_corner = 2.0 * a * dphi                              # side spacing at the box corners
    box_lo, box_hi = cx - a, cx + a
    mid = cx + s                                           # the box's node coordinates
    xs_left = graded_points(0.0, box_lo, h_corner, h_corner, 1.5 * h_corner, 1.1)
    xs_right = graded_points(box_hi, LENGTH, h_corner, None, 4.0 * h_corner, 1.06)
    ys_bottom = graded_points(0.0, cy - a, h_corner, h_corner, 1.5 * h_corner, 1.1)
    ys_top = graded_points(cy + a, HEIGHT, h_corner, h_corner, 1.5 * h_corner, 1.1)
    ys_mid = cy + s
    xcols = [xs_left, mid, xs_right]
    yrows = [ys_bottom, ys_mid, ys_top]
    for i, xs in enumerate(xcols):
        for j, ys in enumerate(yrows):
            if i == 1 and j == 1:
                continue
            X, Y = np.meshgrid(xs, ys, indexing="ij")
            blocks.append(np.stack([X, Y], axis=-1))
    points, quads = merge_blocks(blocks, tol=1e-9)
    tris = orient_ccw(points, split_quads(points, quads))
    mesh1 = MeshTri1(np.ascontiguousarray(points.T), np.ascontiguousarray(tris.T))
    eps = 1e-9

    def on_cylinder(x, y):
        return np.hypot(x - cx, y - cy) < RADIUS * (1 + 1e-3)

    rules = [("inlet", lambda x, y: x < eps), ("outlet", lambda x, y: x > LENGTH - eps),
             ("wall", lambda x, y: (y < eps) | (y > HEIGHT - eps)),
             ("cylinder", lambda x, y: np.ones_like(x, dtype=bool))]
    # quadratic geometry: cylinder facet midpoints on the circle
    m2 = MeshTri2.from_mesh(mesh1)
    bf = m2.boundary_facets()
    fm = m2.p[:, m2.facets[:, bf]].mean(axis=1)
    cyl = bf[on_cylinder(fm[0], fm[1])]
    D = m2.dofs.get_facet_dofs(cyl).flatten()
    doflocs = m2.doflocs.copy()
    r = np.hypot(doflocs[0, D] - cx, doflocs[1, D] - cy)
    doflocs[0, D] = cx + (doflocs[0, D] - cx) * RADIUS / r
    doflocs[1, D] = cy + (doflocs[1, D] - cy) * RADIUS / r
    from dataclasses import replace
    m2 = replace(m2, doflocs=doflocs)
    front = int(np.argmin(np.hypot(points[:, 0] - (cx - RADIUS), points[:, 1] - cy)))
    back = int(np.argmin(np.hypot(points[:, 0] - (cx + RADIUS), points[:, 1] - cy)))
    domain = make_domain(m2, rules, axisymmetric=False, width=1.0, length_scale=1.0,
                         wall_velocities={}, scene="cylinder_channel",
                         params={"n_side": int(n_side)},
                         info={"front": front, "back": back, "n_radial": n_r})
    return domain
