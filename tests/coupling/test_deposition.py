"""Deposition maps conserve what they are given and convert volume to thickness exactly."""

import numpy as np
import pytest

from valvedep import InputError
from valvedep.coupling.deposition import DepositionMap, wall_arc_coordinates

# a 1 mm land: spool wall y = 0 in two segments, sleeve wall y = 3 µm in one
SEGS = np.array([[[0.0, 0.0], [4e-4, 0.0]], [[4e-4, 0.0], [1e-3, 0.0]],
                 [[1e-3, 3e-6], [0.0, 3e-6]]])
TAGS = np.array([0, 0, 1])


def test_arc_coordinates_lay_each_tags_segments_end_to_end():
    s0, L, total = wall_arc_coordinates(SEGS, TAGS, 2)
    np.testing.assert_allclose(s0, [0.0, 4e-4, 0.0])
    np.testing.assert_allclose(total, [1e-3, 1e-3])


def test_deposits_are_conserved_and_binned(rng):
    m = DepositionMap.empty(SEGS, TAGS, ("spool", "sleeve"), t_end=1e-3, bin_length=1e-4,
                            gap_at=lambda p: np.full(len(p), 3e-6))
    n = 5000
    tag = rng.integers(0, 2, n)
    s = rng.uniform(0, 1e-3, n)
    d = 10 ** rng.uniform(-7, -4.5, n)
    w = rng.uniform(1, 100, n)
    t = rng.uniform(0, 1e-3, n)
    m.add(tag, s, d, w, t)
    assert m.count.sum() == n
    assert m.number.sum() == pytest.approx(w.sum(), rel=1e-12)
    assert m.volume.sum() == pytest.approx(np.sum(w * np.pi / 6 * d**3), rel=1e-12)
    spool = m.tag_slice("spool")
    assert m.count[spool].sum() == np.count_nonzero(tag == 0)
    first_bin = np.count_nonzero((tag == 0) & (s < 1e-4))
    assert m.count[spool][0].sum() == first_bin
    assert m.mass.sum() == pytest.approx(1120 * m.volume.sum())
    np.testing.assert_allclose(m.bin_gap, 3e-6)


def test_thickness_of_a_uniform_layer_planar_and_axisymmetric():
    for axi, area in ((False, 1e-3 * 0.0157), (True, 2 * np.pi * 2e-3 * 1e-3)):
        segs = SEGS + np.array([0.0, 2e-3])       # walls at r = 2 mm and 2.003 mm
        m = DepositionMap.empty(segs, TAGS, ("spool", "sleeve"), t_end=1.0, bin_length=1e-4,
                                axisymmetric=axi, span=0.0157)
        assert m.bin_area[m.tag_slice("spool")].sum() == pytest.approx(area, rel=1e-12)
        d = 1e-6
        s = np.linspace(0.5e-5, 1e-3 - 0.5e-5, 100)
        layer = 1e-7                               # target thickness, m
        per_bin_volume = layer * 0.5 * m.bin_area[m.tag_slice("spool")]
        w = np.repeat(per_bin_volume / 10, 10) / (np.pi / 6 * d**3)   # 10 deposits per bin
        m.add(np.zeros(100, int), s, np.full(100, d), w, np.full(100, 0.5))
        np.testing.assert_allclose(m.thickness(0.5)[m.tag_slice("spool")], layer, rtol=1e-12)


def test_bad_map_arguments():
    with pytest.raises(InputError):
        DepositionMap.empty(SEGS, TAGS, ("spool", "sleeve"), t_end=1.0, bin_length=0.0)
    m = DepositionMap.empty(SEGS, TAGS, ("spool", "sleeve"), t_end=1.0, bin_length=1e-4)
    with pytest.raises(InputError):
        m.thickness(0.0)
