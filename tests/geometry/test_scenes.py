"""Scene geometry: dimensions, resolution, tags, wall segments, validation, export."""

import numpy as np
import pytest

from valvedep.errors import GeometryError, ValvedepError
from valvedep.geometry import (GroovedLand, MeteringEdge, PlainLand, grooved_land,
                               metering_edge, plain_land)
from valvedep.geometry.io import read_mesh, write_mesh

BUILDERS = [plain_land, grooved_land, metering_edge]


@pytest.mark.parametrize("build", BUILDERS)
@pytest.mark.parametrize("axisymmetric", [False, True])
def test_scene_tags_and_resolution(build, axisymmetric):
    d = build(axisymmetric=axisymmetric)
    p = d.params
    for tag in ("inlet", "outlet", "spool", "sleeve"):
        assert len(d.boundaries[tag]) > 0
    # at least 8 elements across the gap, at mid-land
    if build is grooved_land:   # between the first two grooves
        x_mid = 0.5 * (p.groove_edges()[0][1] + p.groove_edges()[1][0])
    else:
        x_mid = 0.5 * p.land_length
    assert d.cells_across(x_mid, p.y_land, p.y_sleeve) >= 8
    # graded: the smallest edge is the gap cell, near the land corner
    v, t = d.vertices, d.triangles
    area = 0.5 * np.abs(_cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]]))
    assert np.all(area > 0)
    assert np.isclose(area.sum(), _area(d), rtol=1e-12)
    if axisymmetric:
        assert v[:, 1].min() > 0
    # triangles are counter-clockwise
    cross = _cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])
    assert np.all(cross > 0)


def _area(d):
    p = d.params
    L, Lc, D, h = p.land_length, p.chamber_length, p.chamber_depth, p.gap
    area = 2 * Lc * (D + h) + L * h
    if isinstance(p, GroovedLand):
        area += p.groove_count * p.groove_width * p.groove_depth
    if isinstance(p, MeteringEdge):
        area += p.port_width * p.port_depth
    return area


def test_grooves_and_port_tags():
    g = grooved_land(groove_count=2)
    assert len(g.boundaries["groove"]) > 0 and "groove" in g.tag_names
    m = metering_edge(opening=80e-6)
    assert len(m.boundaries["port"]) > 0 and "port" in m.tag_names
    n_out = len(m.boundaries["outlet"])
    assert len(m.boundaries["outlet_port"]) + len(m.boundaries["outlet_drain"]) == n_out
    closed = metering_edge(opening=0.0)
    assert len(closed.boundaries["port"]) > 0


def test_wall_segments_fluid_on_left():
    d = plain_land(spool_velocity=0.3)
    seg = d.wall_segments
    assert seg.shape[1:] == (2, 2) and len(seg) == len(d.wall_tags) == len(d.wall_velocity)
    # a point just to the left of every segment's midpoint lies inside the fluid
    mid = seg.mean(axis=1)
    tang = seg[:, 1] - seg[:, 0]
    left = np.column_stack([-tang[:, 1], tang[:, 0]])
    probe = mid + 1e-3 * left
    p = d.params
    y = probe[:, 1]
    x = probe[:, 0]
    inside = (y < p.y_sleeve) & ((x < 0) | (x > p.land_length) | (y > p.y_land)) & \
        (y > p.y_neck) & (x > -p.chamber_length) & (x < p.land_length + p.chamber_length)
    assert inside.all()
    # spool moves, sleeve does not
    names = np.array(d.tag_names)[d.wall_tags]
    assert np.all(d.wall_velocity[names == "spool", 0] == 0.3)
    assert np.all(d.wall_velocity[names == "sleeve"] == 0.0)
    # total sleeve length = the whole bore
    sl = np.linalg.norm(tang[names == "sleeve"], axis=1).sum()
    assert np.isclose(sl, p.land_length + 2 * p.chamber_length, rtol=1e-12)


@pytest.mark.parametrize("kwargs, field", [
    (dict(gap=-1e-6), "gap"),
    (dict(gap=2e-4, chamber_depth=1e-4), "gap"),
    (dict(cells_across_gap=4), "cells_across_gap"),
    (dict(land_length=0.0), "land_length"),
    (dict(axisymmetric=True, spool_radius=5e-5), "chamber_depth"),
    (dict(growth=3.0), "growth"),
])
def test_bad_dimensions_name_field(kwargs, field):
    with pytest.raises(GeometryError) as err:
        PlainLand(**kwargs)
    assert field in str(err.value)
    assert isinstance(err.value, ValvedepError)


def test_bad_opening_and_grooves():
    with pytest.raises(GeometryError, match="opening"):
        MeteringEdge(opening=0.5e-3, port_width=0.4e-3)
    with pytest.raises(GeometryError, match="opening"):
        MeteringEdge(opening=-1e-6)
    with pytest.raises(GeometryError, match="groove_pitch"):
        GroovedLand(groove_count=5, groove_pitch=0.3e-3)


@pytest.mark.parametrize("suffix", [".vtu", ".xdmf"])
def test_mesh_export_roundtrip(tmp_path, suffix):
    d = plain_land()
    path = tmp_path / f"mesh{suffix}"
    write_mesh(d, path)
    m = read_mesh(path)
    assert len(m.points) == len(d.vertices)
    tri = [c for c in m.cells if c.type == "triangle"][0]
    assert len(tri.data) == d.n_elements


def _cross(a, b):
    return a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]


def test_grading_towards_land_corners():
    """Axial cells shrink to about the gap cell size h/n at the land edges and grow by at
    most e^(growth - 1) per cell."""
    d = plain_land()
    p = d.params
    xs = np.unique(np.round(d.vertices[:, 0], 12))
    land = xs[(xs >= 0) & (xs <= p.land_length)]
    dx = np.diff(land)
    g = p.growth
    first = (np.exp(g - 1) - 1) / (g - 1)          # first cell / h_fine (size-function grading)
    assert dx[0] <= 1.02 * first * p.h_fine and dx[-1] <= 1.02 * first * p.h_fine
    assert dx.max() > 10 * p.h_fine
    ratio = dx[1:] / dx[:-1]
    bound = np.exp(g - 1) * 1.02
    assert np.all(ratio <= bound) and np.all(ratio >= 1 / bound)
