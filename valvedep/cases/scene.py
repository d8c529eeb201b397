"""From a case's ``[geometry]`` to the scene builders of :mod:`valvedep.geometry`."""

from __future__ import annotations

from ..errors import CaseError, GeometryError


def scene_params(case, gap: float | None = None):
    """The validated scene parameter dataclass of ``case`` (optionally with another ``gap``).

    Raises :class:`CaseError` naming ``geometry.<field>`` when the dimensions are impossible.
    """
    from ..geometry import scenes
    g = case.geometry
    common = dict(gap=gap or g.gap, land_length=g.land_length, chamber_length=g.chamber_length,
                  chamber_depth=g.chamber_depth, axisymmetric=g.axisymmetric,
                  spool_radius=g.spool_radius, spool_velocity=case.drive.spool_velocity,
                  cells_across_gap=case.numerics.cells_across_gap)
    try:
        if g.scene == "plain_land":
            return scenes.PlainLand(**common)
        if g.scene == "grooved_land":
            return scenes.GroovedLand(**common, groove_count=g.groove_count,
                                      groove_width=g.groove_width, groove_depth=g.groove_depth,
                                      groove_pitch=g.groove_pitch)
        return scenes.MeteringEdge(**common, opening=g.opening, port_width=g.port_width,
                                   port_depth=g.port_depth)
    except GeometryError as exc:
        text = str(exc)
        prefix = "drive." if text.startswith("spool_velocity") else \
            "numerics." if text.startswith("cells_across_gap") else "geometry."
        raise CaseError(prefix + text) from None


def build_domain(case, gap: float | None = None):
    """Mesh the scene of ``case``."""
    from ..geometry import scenes
    return scenes.SCENES[case.geometry.scene](scene_params(case, gap))
