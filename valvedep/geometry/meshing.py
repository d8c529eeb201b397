"""Structured, graded triangle meshing of unions of rectangles and of blended blocks.

The clearance scenes are unions of axis-parallel rectangles (chambers, land gap, grooves,
ports). They are meshed on one tensor grid whose 1-D coordinates are graded towards every
corner, keeping the cells whose centre lies in the fluid; each quadrilateral is split into
two triangles along the diagonal that leaves no triangle with all three vertices on the
boundary (such a triangle carries a spurious pressure mode in Taylor–Hood elements).

Why a tensor grid and not a Delaunay mesher: the gap is 100–1000 times thinner than the
chambers; a tensor grid resolves it with exactly ``n`` cells across, makes the fully developed
gap flow (a quadratic profile) exactly representable, and needs no extra dependency.
"""

from __future__ import annotations

import numpy as np
from skfem import MeshTri1


def graded_points(a: float, b: float, h_a: float | None, h_b: float | None,
                  h_max: float, growth: float = 1.2, n_min: int = 1) -> np.ndarray:
    """1-D points from ``a`` to ``b``, cell size ``h_a`` at ``a`` and ``h_b`` at ``b``.

    The target cell size is the size function

    .. math:: s(x) = \\min(h_{max},\\; h_a + (g-1)(x-a),\\; h_b + (g-1)(b-x)),

    with ``g = growth`` (``None``: no grading at that end). The number of cells is
    :math:`n = \\lceil\\int_a^b dx / s\\rceil` (at least ``n_min``) and the points are equally
    spaced in the mapped coordinate :math:`\\int dx / s`. In the graded zone neighbouring
    cells therefore differ by the factor :math:`e^{g-1}` (1.28 for g = 1.25, ≈ g for g near
    1), and the first cell is :math:`h_a (e^{g-1} - 1)/(g - 1)` (1.14 h_a for g = 1.25).

    Parameters
    ----------
    a, b : float, m
        Interval ends, ``a < b``.
    h_a, h_b : float or None, m
        Cell size at each end.
    h_max : float, m
        Largest cell size.
    growth : float
        Grading rate g > 1 (neighbouring cells differ by at most e^(g-1)).
    n_min : int
        Smallest number of cells.
    """
    length = b - a
    h_max = min(h_max, length)
    ha = h_max if h_a is None else min(h_a, h_max)
    hb = h_max if h_b is None else min(h_b, h_max)
    # sample densely near both ends (log-spaced) and uniformly in between
    s = np.unique(np.concatenate([
        np.geomspace(1e-3 * min(ha, hb), length, 2000),
        length - np.geomspace(1e-3 * min(ha, hb), length, 2000),
        np.linspace(0.0, length, 2000), [0.0, length]]))
    s = s[(s >= 0.0) & (s <= length)]
    size = np.minimum.reduce([np.full_like(s, h_max), ha + (growth - 1.0) * s,
                              hb + (growth - 1.0) * (length - s)])
    inv = 1.0 / size
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (inv[1:] + inv[:-1]) * np.diff(s))])
    n = max(n_min, int(np.ceil(cum[-1] - 1e-9)))
    pts = a + np.interp(np.linspace(0.0, cum[-1], n + 1), cum, s)
    pts[0], pts[-1] = a, b
    return pts


def join_points(*pieces: np.ndarray) -> np.ndarray:
    """Concatenate consecutive 1-D point arrays that share their end points."""
    out = [pieces[0]]
    for p in pieces[1:]:
        out.append(p[1:])
    return np.concatenate(out)


def boundary_vertex_flags(quads: np.ndarray, n_vertices: int) -> np.ndarray:
    """True for the vertices on the boundary of a quadrilateral mesh (edges used once)."""
    edges = np.sort(quads[:, [[0, 1], [1, 2], [2, 3], [3, 0]]].reshape(-1, 2), axis=1)
    uniq, count = np.unique(edges, axis=0, return_counts=True)
    flags = np.zeros(n_vertices, dtype=bool)
    flags[uniq[count == 1].ravel()] = True
    return flags


def split_quads(points: np.ndarray, quads: np.ndarray) -> np.ndarray:
    """Split counter-clockwise quads ``[a, b, c, d]`` into two triangles each.

    The diagonal a–c is used unless it makes a triangle whose three vertices all lie on the
    boundary while the diagonal b–d does not (then b–d is used). Among equally good choices
    the shorter diagonal is taken.

    Returns
    -------
    triangles : (2 n_quads, 3) int64, counter-clockwise
    """
    on_b = boundary_vertex_flags(quads, len(points))
    a, b, c, d = quads.T
    bad_ac = (on_b[a] & on_b[b] & on_b[c]) | (on_b[a] & on_b[c] & on_b[d])
    bad_bd = (on_b[a] & on_b[b] & on_b[d]) | (on_b[b] & on_b[c] & on_b[d])
    len_ac = np.linalg.norm(points[c] - points[a], axis=1)
    len_bd = np.linalg.norm(points[d] - points[b], axis=1)
    use_bd = np.where(bad_ac != bad_bd, bad_ac, len_bd < len_ac * (1.0 - 1e-12))
    t1 = np.where(use_bd[:, None], np.column_stack([a, b, d]), np.column_stack([a, b, c]))
    t2 = np.where(use_bd[:, None], np.column_stack([b, c, d]), np.column_stack([a, c, d]))
    return np.vstack([t1, t2]).astype(np.int64)


def orient_ccw(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Return ``triangles`` reordered so that every triangle is counter-clockwise."""
    p0, p1, p2 = (points[triangles[:, k]] for k in range(3))
    cross = ((p1[:, 0] - p0[:, 0]) * (p2[:, 1] - p0[:, 1])
             - (p1[:, 1] - p0[:, 1]) * (p2[:, 0] - p0[:, 0]))
    out = triangles.copy()
    out[cross < 0] = out[cross < 0][:, [0, 2, 1]]
    return np.ascontiguousarray(out, dtype=np.int64)


def tensor_union_mesh(xs: np.ndarray, ys: np.ndarray, inside) -> tuple[np.ndarray, np.ndarray]:
    """Triangulate the cells of the tensor grid ``xs × ys`` whose centre is ``inside``.

    Parameters
    ----------
    xs, ys : 1-D float64, m
        Increasing grid coordinates.
    inside : callable ``(xc, yc) -> bool array``
        Whether a cell centre lies in the fluid.

    Returns
    -------
    points : (n, 2) float64 ; triangles : (m, 3) int64 counter-clockwise
    """
    nx, ny = len(xs) - 1, len(ys) - 1
    xc = 0.5 * (xs[1:] + xs[:-1])
    yc = 0.5 * (ys[1:] + ys[:-1])
    XC, YC = np.meshgrid(xc, yc, indexing="ij")
    keep = np.asarray(inside(XC, YC), dtype=bool)
    i, j = np.nonzero(keep)

    def vid(ii, jj):
        return jj * (nx + 1) + ii

    quads = np.column_stack([vid(i, j), vid(i + 1, j), vid(i + 1, j + 1), vid(i, j + 1)])
    used, inverse = np.unique(quads, return_inverse=True)
    quads = inverse.reshape(quads.shape)
    X, Y = np.meshgrid(xs, ys, indexing="xy")
    all_points = np.column_stack([X.ravel(), Y.ravel()])
    points = np.ascontiguousarray(all_points[used])
    return points, orient_ccw(points, split_quads(points, quads))


def merge_blocks(blocks: list[np.ndarray], tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Merge structured blocks of points into one conforming quadrilateral mesh.

    Parameters
    ----------
    blocks : list of (ni+1, nj+1, 2) float64
        Block point grids; neighbouring blocks must have identical points on shared edges.
    tol : float, m
        Points closer than ``tol`` are the same vertex.

    Returns
    -------
    points : (n, 2) float64 ; quads : (m, 4) int64 counter-clockwise
    """
    pts, quads, offset = [], [], 0
    for grid in blocks:
        ni, nj = grid.shape[0] - 1, grid.shape[1] - 1
        pts.append(grid.reshape(-1, 2))
        ii, jj = np.meshgrid(np.arange(ni), np.arange(nj), indexing="ij")
        ii, jj = ii.ravel(), jj.ravel()

        def vid(a, b):
            return offset + a * (nj + 1) + b

        quads.append(np.column_stack([vid(ii, jj), vid(ii + 1, jj), vid(ii + 1, jj + 1),
                                      vid(ii, jj + 1)]))
        offset += (ni + 1) * (nj + 1)
    points = np.vstack(pts)
    quads = np.vstack(quads)
    key = np.round(points / tol).astype(np.int64)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    points = points[first]
    quads = inverse.ravel()[quads]
    # orient each quad counter-clockwise (shoelace area)
    q = points[quads]
    area = 0.5 * np.sum(q[:, :, 0] * np.roll(q[:, :, 1], -1, axis=1)
                        - np.roll(q[:, :, 0], -1, axis=1) * q[:, :, 1], axis=1)
    quads[area < 0] = quads[area < 0][:, ::-1]
    return np.ascontiguousarray(points), quads.astype(np.int64)


def skfem_mesh(points: np.ndarray, triangles: np.ndarray) -> MeshTri1:
    """A scikit-fem linear triangle mesh from ``(n, 2)`` points and ``(m, 3)`` triangles."""
    return MeshTri1(np.ascontiguousarray(points.T), np.ascontiguousarray(triangles.T))
