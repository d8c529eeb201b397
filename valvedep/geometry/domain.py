"""The meshed fluid domain handed from ``geometry`` to ``flow``: mesh, tags and wall pieces."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from skfem import Mesh, MeshTri1

from .meshing import orient_ccw

#: Boundary tags of every scene (walls first); ``groove`` and ``port`` where present.
WALL_TAGS = ("spool", "sleeve", "groove", "port")
OPEN_TAGS = ("inlet", "outlet")


@dataclass(frozen=True)
class Domain:
    """A meshed 2-D fluid domain with tagged boundaries.

    Attributes
    ----------
    mesh : skfem.MeshTri1 (or MeshTri2 for curved walls)
        The mesh, in metres, with named boundaries ``mesh.boundaries``.
    vertices : (n_vertices, 2) float64, m
        Mesh vertices (``x`` axial, ``y`` transverse; ``y = r`` when axisymmetric).
    triangles : (n_elements, 3) int64
        Counter-clockwise vertex indices; element ``e`` is ``mesh.t[:, e]``.
    boundaries : dict str -> int array
        Facet indices (into ``mesh.facets``) of each tagged boundary.
    wall_segments : (n_segments, 2, 2) float64, m
        Straight wall pieces, fluid on the left (see :mod:`valvedep.fieldarrays`).
    wall_tags : (n_segments,) int64
        Index into ``tag_names`` of each segment.
    wall_velocity : (n_segments, 2) float64, m/s
        Velocity of each wall piece (the spool's axial velocity on spool and groove walls).
    tag_names : tuple of str
        Wall tag names.
    wall_velocities : dict str -> (2,) tuple, m/s
        Prescribed velocity of every wall tag (no-slip walls: zero).
    axisymmetric : bool
        r–z scene (``x = z``, ``y = r > 0``).
    width : float, m
        Depth of a planar scene normal to the plane (flow rates are ``width × ∫ u·n ds``).
    length_scale : float, m
        Characteristic small length (the gap): the solver works in units of it.
    scene : str
        Scene name.
    params : object
        The validated parameter dataclass the scene was built from.
    """

    mesh: Mesh
    vertices: np.ndarray
    triangles: np.ndarray
    boundaries: dict
    wall_segments: np.ndarray
    wall_tags: np.ndarray
    wall_velocity: np.ndarray
    tag_names: tuple
    wall_velocities: dict
    axisymmetric: bool
    width: float
    length_scale: float
    scene: str = ""
    params: object = None
    info: dict = field(default_factory=dict, compare=False)

    @property
    def n_elements(self) -> int:
        return len(self.triangles)

    def facet_midpoints(self, name: str) -> np.ndarray:
        """(n, 2) midpoints of the facets of boundary ``name``, m."""
        f = self.boundaries[name]
        return self.vertices[self.mesh.facets[:, f]].mean(axis=0)

    def cells_across(self, x: float, y_lo: float, y_hi: float) -> int:
        """Number of element layers between ``y_lo`` and ``y_hi`` on the vertex column
        nearest to axial position ``x`` (m): the cells across a gap at ``x``."""
        vx = self.vertices[:, 0]
        x_near = vx[np.argmin(np.abs(vx - x))]
        col = self.vertices[np.abs(vx - x_near) <= 1e-12 * max(abs(x_near), 1e-300), 1]
        tol = 1e-9 * (y_hi - y_lo)
        ys = np.unique(col[(col >= y_lo - tol) & (col <= y_hi + tol)])
        return max(len(ys) - 1, 0)


def tag_boundary_facets(mesh: MeshTri1, rules: list[tuple[str, Callable]]) -> dict:
    """Name every boundary facet by the first rule its midpoint satisfies.

    Parameters
    ----------
    rules : list of (name, predicate(x, y) -> bool array)
        Checked in order; every boundary facet must match one rule.
    """
    bf = mesh.boundary_facets()
    mid = mesh.p[:, mesh.facets[:, bf]].mean(axis=1)
    untagged = np.ones(len(bf), dtype=bool)
    out = {}
    for name, rule in rules:
        hit = untagged & np.asarray(rule(mid[0], mid[1]), dtype=bool)
        if hit.any():
            prev = out.get(name, np.zeros(0, np.int64))
            out[name] = np.sort(np.concatenate([prev, bf[hit]])).astype(np.int64)
        untagged &= ~hit
    if untagged.any():  # a meshing bug, not a user error
        raise RuntimeError(f"{untagged.sum()} boundary facets matched no tag, e.g. at "
                           f"{mid[:, untagged][:, 0]}")
    return out


def wall_pieces(mesh, triangles: np.ndarray, boundaries: dict, tag_names: tuple,
                wall_velocities: dict):
    """Flat wall-segment arrays of the tagged wall facets, oriented with the fluid on the left.

    Returns
    -------
    segments : (n, 2, 2) float64, m ; tags : (n,) int64 ; velocity : (n, 2) float64, m/s
    """
    p = mesh.p[:, :mesh.nvertices].T
    segs, tags, vels = [], [], []
    for k, name in enumerate(tag_names):
        f = boundaries.get(name)
        if f is None or len(f) == 0:
            continue
        a, b = mesh.facets[0, f], mesh.facets[1, f]
        elem = mesh.f2t[0, f]
        tri = triangles[elem]
        c = tri.sum(axis=1) - a - b                    # the vertex opposite the facet
        pa, pb, pc = p[a], p[b], p[c]
        cross = ((pb[:, 0] - pa[:, 0]) * (pc[:, 1] - pa[:, 1])
                 - (pb[:, 1] - pa[:, 1]) * (pc[:, 0] - pa[:, 0]))
        flip = cross < 0
        a2, b2 = np.where(flip, b, a), np.where(flip, a, b)
        segs.append(np.stack([p[a2], p[b2]], axis=1))
        tags.append(np.full(len(f), k, dtype=np.int64))
        vels.append(np.tile(np.asarray(wall_velocities.get(name, (0.0, 0.0)), float),
                            (len(f), 1)))
    if not segs:
        return np.zeros((0, 2, 2)), np.zeros(0, np.int64), np.zeros((0, 2))
    return (np.ascontiguousarray(np.vstack(segs)), np.ascontiguousarray(np.concatenate(tags)),
            np.ascontiguousarray(np.vstack(vels)))


def make_domain(mesh: MeshTri1, rules, *, axisymmetric: bool, width: float,
                length_scale: float, wall_velocities: dict, scene: str, params,
                info: dict | None = None) -> Domain:
    """Tag the boundary of ``mesh`` by ``rules`` and assemble a :class:`Domain`."""
    boundaries = tag_boundary_facets(mesh, rules)
    mesh = mesh.with_boundaries(boundaries)
    vertices = np.ascontiguousarray(mesh.p[:, :mesh.nvertices].T, dtype=np.float64)
    triangles = orient_ccw(vertices, mesh.t.T.astype(np.int64))
    tag_names = tuple(t for t in WALL_TAGS if t in boundaries)
    segs, tags, vel = wall_pieces(mesh, triangles, boundaries, tag_names, wall_velocities)
    return Domain(mesh=mesh, vertices=vertices, triangles=triangles, boundaries=boundaries,
                  wall_segments=segs, wall_tags=tags, wall_velocity=vel, tag_names=tag_names,
                  wall_velocities={k: tuple(map(float, v)) for k, v in wall_velocities.items()},
                  axisymmetric=axisymmetric, width=float(width),
                  length_scale=float(length_scale), scene=scene, params=params,
                  info=dict(info or {}))
