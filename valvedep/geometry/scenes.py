"""Parametric spool-valve clearance scenes: plain land, grooved land, metering edge.

Coordinates: ``x`` is axial (flow from the inlet at small ``x`` to the outlet at large ``x``),
``y`` transverse. In an axisymmetric scene ``y`` is the radius ``r``; the spool is the inner
body (land radius ``spool_radius``, neck radius ``spool_radius - chamber_depth``), the sleeve
bore the straight outer wall at ``r = spool_radius + gap``. In a planar scene the same
section is placed with the neck at ``y = 0`` and stands for a strip of ``width`` (default the
spool circumference ``2 π spool_radius``, so planar and axisymmetric leakages compare).

Layout of :func:`plain_land` (not to scale)::

    sleeve  ─────────────────────────────────────────────  y_sleeve = y_land + gap
    inlet  │          ┌───────── land (spool) ────────┐          │ outlet
           │ chamber  │                                │ chamber  │
    spool  └──────────┘                                └──────────┘ y_neck
         -chamber_length  0                        land_length

Every length is in metres. The parameter dataclasses validate themselves; an impossible or
under-resolved geometry raises :class:`valvedep.errors.GeometryError` naming the field, the
value and the allowed range.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import GeometryError
from .domain import Domain, make_domain
from .meshing import graded_points, join_points, skfem_mesh, tensor_union_mesh

#: The fewest P2 elements across the clearance (the issue's resolution floor).
MIN_CELLS_ACROSS_GAP = 8


def _check(cond: bool, field: str, value, allowed: str) -> None:
    if not cond:
        raise GeometryError(f"{field} = {value!r} is not allowed: {allowed}")


def _finite_positive(name: str, value) -> None:
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    _check(ok and value > 0, name, value, "must be a positive finite length in metres")


@dataclass(frozen=True)
class LandParams:
    """Dimensions shared by all scenes (metres, m/s).

    Parameters
    ----------
    gap : float, m
        Radial clearance ``h`` between land and sleeve bore (typ. 2–15 µm).
    land_length : float, m
        Axial land length ``L`` (typ. 0.5–3 mm).
    chamber_length, chamber_depth : float, m
        Axial length and radial depth (below the land) of the chambers on either side.
    axisymmetric : bool
        r–z formulation (``y = r``) instead of a planar section.
    spool_radius : float, m
        Land radius; sets the radii in axisymmetric scenes and the default planar ``width``.
    width : float or None, m
        Depth of a planar scene normal to its plane (default ``2 π spool_radius``).
    spool_velocity : float, m/s
        Axial velocity of the spool (dither/stroke); all spool and groove walls move with it.
    cells_across_gap : int
        P2 elements across the gap (≥ 8).
    growth : float
        Grading rate g of the mesh (1 < g ≤ 2): neighbouring cells differ by at most the
        factor e^(g−1) (1.28 for the default 1.25).
    """

    gap: float = 3e-6
    land_length: float = 1e-3
    chamber_length: float = 0.3e-3
    chamber_depth: float = 0.1e-3
    axisymmetric: bool = False
    spool_radius: float = 2.5e-3
    width: float | None = None
    spool_velocity: float = 0.0
    cells_across_gap: int = MIN_CELLS_ACROSS_GAP
    growth: float = 1.25

    def __post_init__(self) -> None:
        for name in ("gap", "land_length", "chamber_length", "chamber_depth", "spool_radius"):
            _finite_positive(name, getattr(self, name))
        if self.width is not None:
            _finite_positive("width", self.width)
        _check(self.gap < self.chamber_depth, "gap", self.gap,
               f"the gap must be smaller than chamber_depth = {self.chamber_depth!r} m")
        _check(self.gap < self.land_length, "gap", self.gap,
               f"the gap must be smaller than land_length = {self.land_length!r} m")
        if self.axisymmetric:
            _check(self.chamber_depth < self.spool_radius, "chamber_depth", self.chamber_depth,
                   f"must be smaller than spool_radius = {self.spool_radius!r} m "
                   "(the spool neck radius must stay positive)")
        n = self.cells_across_gap
        _check(isinstance(n, (int, np.integer)) and not isinstance(n, bool)
               and MIN_CELLS_ACROSS_GAP <= n <= 256, "cells_across_gap", n,
               f"must be an integer from {MIN_CELLS_ACROSS_GAP} to 256 (too few cells do "
               "not resolve the gap flow)")
        _check(isinstance(self.growth, (int, float)) and 1.0 < self.growth <= 2.0, "growth",
               self.growth, "must lie in (1, 2]")
        _check(isinstance(self.spool_velocity, (int, float))
               and math.isfinite(self.spool_velocity) and abs(self.spool_velocity) <= 100.0,
               "spool_velocity", self.spool_velocity, "must be finite, |U| ≤ 100 m/s")

    # --- derived levels -------------------------------------------------------------
    @property
    def y_neck(self) -> float:
        """Transverse coordinate of the spool neck (chamber floor), m."""
        return self.spool_radius - self.chamber_depth if self.axisymmetric else 0.0

    @property
    def y_land(self) -> float:
        """Transverse coordinate of the land surface (radius in r–z), m."""
        return self.y_neck + self.chamber_depth

    @property
    def y_sleeve(self) -> float:
        """Transverse coordinate of the sleeve bore, m."""
        return self.y_land + self.gap

    @property
    def planar_width(self) -> float:
        """Depth of the planar scene, m."""
        return 2.0 * math.pi * self.spool_radius if self.width is None else self.width

    @property
    def h_fine(self) -> float:
        """Cell size across the gap and at the corners, m."""
        return self.gap / self.cells_across_gap

    @property
    def h_chamber(self) -> float:
        """Largest cell size in the chambers, m."""
        return max(self.h_fine, min(self.chamber_depth, self.chamber_length) / 6.0)

    @property
    def h_land(self) -> float:
        """Largest axial cell size along the land, m (aspect ratio ≤ 4 × cells_across_gap)."""
        return max(self.h_fine, min(self.land_length / 10.0, 4.0 * self.gap))


@dataclass(frozen=True)
class PlainLand(LandParams):
    """A plain spool land in its sleeve (see the module docstring)."""


@dataclass(frozen=True)
class GroovedLand(LandParams):
    """A land carrying ``groove_count`` rectangular balancing grooves, centred on the land.

    Parameters
    ----------
    groove_count : int
        Number of grooves N ≥ 1.
    groove_width, groove_depth : float, m
        Axial width and radial depth of each groove (cut into the spool).
    groove_pitch : float, m
        Centre-to-centre distance of neighbouring grooves (> groove_width).
    """

    groove_count: int = 3
    groove_width: float = 0.1e-3
    groove_depth: float = 0.05e-3
    groove_pitch: float = 0.3e-3

    def __post_init__(self) -> None:
        super().__post_init__()
        n = self.groove_count
        _check(isinstance(n, (int, np.integer)) and not isinstance(n, bool) and 1 <= n <= 50,
               "groove_count", n, "must be an integer from 1 to 50")
        for name in ("groove_width", "groove_depth", "groove_pitch"):
            _finite_positive(name, getattr(self, name))
        if n > 1:
            _check(self.groove_pitch > self.groove_width, "groove_pitch", self.groove_pitch,
                   f"must exceed groove_width = {self.groove_width!r} m")
        span = (n - 1) * self.groove_pitch + self.groove_width
        limit = self.land_length - 2.0 * self.gap
        _check(span <= limit, "groove_pitch", self.groove_pitch,
               f"the {n} grooves span {span!r} m, more than land_length - 2 gap = {limit!r} m")
        if self.axisymmetric:
            _check(self.groove_depth < self.spool_radius, "groove_depth", self.groove_depth,
                   f"must be smaller than spool_radius = {self.spool_radius!r} m")

    def groove_edges(self) -> list[tuple[float, float]]:
        """Axial ``(start, end)`` of each groove, m."""
        c0 = 0.5 * self.land_length - 0.5 * (self.groove_count - 1) * self.groove_pitch
        return [(c0 + k * self.groove_pitch - 0.5 * self.groove_width,
                 c0 + k * self.groove_pitch + 0.5 * self.groove_width)
                for k in range(self.groove_count)]


@dataclass(frozen=True)
class MeteringEdge(LandParams):
    """A sharp spool land edge (at ``x = 0``) under a sleeve port, and the leak land beside it.

    The port is a slot in the sleeve from ``x = -opening`` to ``x = port_width - opening``,
    ``port_depth`` deep; supply fuel enters from the chamber on the left (``inlet``), leaves
    through the port (``outlet``, sub-tag ``outlet_port``) and leaks along the land into the
    drain chamber on the right (``outlet``, sub-tag ``outlet_drain``).

    Parameters
    ----------
    opening : float, m
        Metering opening ``x_v`` ≥ 0: axial distance from the port edge to the land edge
        (0 … a few hundred µm; 0 is the zero-lap position, only the radial gap is open).
    port_width, port_depth : float, m
        Axial width and radial depth of the sleeve port.
    """

    opening: float = 50e-6
    port_width: float = 0.4e-3
    port_depth: float = 0.2e-3

    def __post_init__(self) -> None:
        super().__post_init__()
        _finite_positive("port_width", self.port_width)
        _finite_positive("port_depth", self.port_depth)
        ok = (isinstance(self.opening, (int, float)) and not isinstance(self.opening, bool)
              and math.isfinite(self.opening))
        _check(ok and self.opening >= 0.0, "opening", self.opening,
               "must be a finite length ≥ 0 m")
        _check(self.opening < self.port_width, "opening", self.opening,
               f"the opening is beyond the port: must be < port_width = {self.port_width!r} m")
        _check(self.opening < self.chamber_length, "opening", self.opening,
               f"must be < chamber_length = {self.chamber_length!r} m (the port edge must lie "
               "over the supply chamber)")
        overlap = self.port_width - self.opening
        _check(overlap < self.land_length - self.gap, "port_width", self.port_width,
               f"port_width - opening = {overlap!r} m must be < land_length - gap = "
               f"{self.land_length - self.gap!r} m (the port must end over the land)")

    @property
    def y_port(self) -> float:
        """Transverse coordinate of the port exit, m."""
        return self.y_sleeve + self.port_depth


def _axis_pieces(breaks: list[float], sizes: list[tuple], growth: float) -> np.ndarray:
    """Graded points over consecutive intervals ``breaks[k]..breaks[k+1]``.

    ``sizes[k] = (h_start, h_end, h_max)`` of interval k.
    """
    pieces = [graded_points(a, b, ha, hb, hm, growth)
              for (a, b), (ha, hb, hm) in zip(zip(breaks[:-1], breaks[1:]), sizes)]
    return join_points(*pieces)


def _y_axis(p: LandParams, extra_below: float | None = None) -> np.ndarray:
    """Transverse grid: optional groove bottom, chamber (graded to the land), uniform gap."""
    hf, hc = p.h_fine, p.h_chamber
    h_floor = min(hc, p.chamber_depth / 8.0)
    pieces = []
    if extra_below is not None and extra_below < p.y_neck - 1e-12 * p.chamber_depth:
        pieces.append(graded_points(extra_below, p.y_neck, h_floor, h_floor, hc, p.growth))
        y_from = p.y_neck
    elif extra_below is not None and extra_below > p.y_neck + 1e-12 * p.chamber_depth:
        pieces.append(graded_points(p.y_neck, extra_below, h_floor, h_floor, hc, p.growth))
        y_from = extra_below
    else:
        y_from = p.y_neck
    pieces.append(graded_points(y_from, p.y_land, h_floor, hf, hc, p.growth))
    pieces.append(np.linspace(p.y_land, p.y_sleeve, p.cells_across_gap + 1))
    return join_points(*pieces)


def _rules(p: LandParams, x_min: float, x_max: float, extra: list | None = None):
    eps_x = 1e-9 * (x_max - x_min)
    eps_y = 1e-6 * p.h_fine
    ys = p.y_sleeve
    rules = [("inlet", lambda x, y: np.abs(x - x_min) < eps_x),
             ("outlet", lambda x, y: np.abs(x - x_max) < eps_x)]
    rules += extra or []
    rules += [("sleeve", lambda x, y: np.abs(y - ys) < eps_y),
              ("spool", lambda x, y: np.ones_like(x, dtype=bool))]
    return rules


def _wall_velocities(p: LandParams) -> dict:
    u = (float(p.spool_velocity), 0.0)
    return {"spool": u, "groove": u, "sleeve": (0.0, 0.0), "port": (0.0, 0.0)}


def _finish(points, triangles, p: LandParams, rules, scene: str, info=None) -> Domain:
    mesh = skfem_mesh(points, triangles)
    return make_domain(mesh, rules, axisymmetric=p.axisymmetric, width=p.planar_width,
                       length_scale=p.gap, wall_velocities=_wall_velocities(p), scene=scene,
                       params=p, info=info)


def plain_land(params: PlainLand | None = None, **overrides) -> Domain:
    """Mesh a plain spool land in its sleeve.

    Parameters
    ----------
    params : PlainLand, optional
        Validated dimensions (default :class:`PlainLand()`); keyword ``overrides`` replace
        single fields, e.g. ``plain_land(gap=5e-6, axisymmetric=True)``.

    Returns
    -------
    Domain
        Tags ``inlet`` (x = -chamber_length), ``outlet`` (x = land_length + chamber_length),
        ``sleeve`` (the bore) and ``spool`` (land, land faces, necks).
    """
    p = _params(PlainLand, params, overrides)
    L, Lc, hf, hc = p.land_length, p.chamber_length, p.h_fine, p.h_chamber
    xs = _axis_pieces([-Lc, 0.0, L, L + Lc],
                      [(None, hf, hc), (hf, hf, p.h_land), (hf, None, hc)], p.growth)
    ys = _y_axis(p)
    yl, ysl = p.y_land, p.y_sleeve

    def inside(x, y):
        return (y < ysl) & ((x < 0.0) | (x > L) | (y > yl))

    points, tris = tensor_union_mesh(xs, ys, inside)
    return _finish(points, tris, p, _rules(p, -Lc, L + Lc), "plain_land")


def grooved_land(params: GroovedLand | None = None, **overrides) -> Domain:
    """Mesh a spool land with rectangular balancing grooves (tag ``groove``).

    See :class:`GroovedLand`; other tags as in :func:`plain_land`.
    """
    p = _params(GroovedLand, params, overrides)
    L, Lc, hf, hc = p.land_length, p.chamber_length, p.h_fine, p.h_chamber
    edges = p.groove_edges()
    breaks = [-Lc, 0.0]
    sizes = [(None, hf, hc)]
    h_groove = max(hf, min(p.groove_width, p.groove_depth) / 4.0)
    for a, b in edges:
        breaks += [a, b]
        sizes += [(hf, hf, p.h_land), (hf, hf, h_groove)]
    breaks += [L, L + Lc]
    sizes += [(hf, hf, p.h_land), (hf, None, hc)]
    xs = _axis_pieces(breaks, sizes, p.growth)
    y_bottom = p.y_land - p.groove_depth
    ys = _y_axis(p, extra_below=y_bottom)
    yl, ysl = p.y_land, p.y_sleeve
    ga = np.array([a for a, _ in edges])
    gb = np.array([b for _, b in edges])

    def in_groove(x):
        return np.any((x[..., None] > ga) & (x[..., None] < gb), axis=-1)

    def inside(x, y):
        chamber = ((x < 0.0) | (x > L)) & (y > p.y_neck)
        gap = (y > yl)
        groove = in_groove(x) & (y > y_bottom)
        return (y < ysl) & (chamber | gap | groove)

    eps = 1e-6 * hf
    extra = [("groove", lambda x, y: (x > eps) & (x < L - eps) & (y < yl - eps))]
    points, tris = tensor_union_mesh(xs, ys, inside)
    return _finish(points, tris, p, _rules(p, -Lc, L + Lc, extra), "grooved_land",
                   info={"groove_edges": edges})


def metering_edge(params: MeteringEdge | None = None, **overrides) -> Domain:
    """Mesh a metering land edge under a sleeve port (tags ``port``, ``outlet_port``,
    ``outlet_drain`` in addition to those of :func:`plain_land`).

    See :class:`MeteringEdge`.
    """
    p = _params(MeteringEdge, params, overrides)
    L, Lc, hf, hc = p.land_length, p.chamber_length, p.h_fine, p.h_chamber
    xa, xb = -p.opening, p.port_width - p.opening
    h_open = max(hf, min(hc, p.opening / 4.0)) if p.opening > 0 else hf
    h_port = max(hf, min(p.port_width, p.port_depth) / 8.0)
    if p.opening > 0:
        breaks = [-Lc, xa, 0.0, xb, L, L + Lc]
        sizes = [(None, hf, hc), (hf, hf, h_open), (hf, hf, h_port), (hf, hf, p.h_land),
                 (hf, None, hc)]
    else:
        breaks = [-Lc, 0.0, xb, L, L + Lc]
        sizes = [(None, hf, hc), (hf, hf, h_port), (hf, hf, p.h_land), (hf, None, hc)]
    xs = _axis_pieces(breaks, sizes, p.growth)
    ys = join_points(_y_axis(p), graded_points(p.y_sleeve, p.y_port, hf, None, h_port,
                                               p.growth))
    yl, ysl, yp = p.y_land, p.y_sleeve, p.y_port

    def inside(x, y):
        below = (y < ysl) & ((x < 0.0) | (x > L) | (y > yl))
        port = (y > ysl) & (y < yp) & (x > xa) & (x < xb)
        return below | port

    eps_y = 1e-6 * hf
    eps_x = 1e-9 * (L + 2 * Lc)
    extra = [("outlet", lambda x, y: np.abs(y - yp) < eps_y),
             ("port", lambda x, y: (y > ysl + eps_y) & ((np.abs(x - xa) < eps_x)
                                                          | (np.abs(x - xb) < eps_x)))]
    points, tris = tensor_union_mesh(xs, ys, inside)
    domain = _finish(points, tris, p, _rules(p, -Lc, L + Lc, extra), "metering_edge")
    mid = domain.facet_midpoints("outlet")
    out = domain.boundaries["outlet"]
    domain.boundaries["outlet_port"] = out[np.abs(mid[:, 1] - yp) < eps_y]
    domain.boundaries["outlet_drain"] = out[np.abs(mid[:, 1] - yp) >= eps_y]
    return domain


def _params(cls, params, overrides):
    if params is None:
        return cls(**overrides)
    if not isinstance(params, cls):
        raise GeometryError(f"params must be a {cls.__name__}, got {type(params).__name__}")
    if overrides:
        from dataclasses import replace
        return replace(params, **overrides)
    return params


SCENES = {"plain_land": plain_land, "grooved_land": grooved_land,
          "metering_edge": metering_edge}
