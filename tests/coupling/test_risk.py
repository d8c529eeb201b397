"""Sticking risk: each mechanism against a hand calculation, and the index's properties."""

import math

import numpy as np
import pytest

from valvedep.coupling.risk import RiskInputs, assess, obliteration_profile

H = 3e-6
INP = RiskInputs(window=1e-3, horizon=1000 * 3600.0, critical_fraction=0.5, nominal_gap=H,
                 perimeter=0.0157, driving_force=100.0, surface_energy=0.077)
X = np.linspace(0, 1e-3, 11)


def test_obliteration_adds_spool_and_sleeve():
    x = np.concatenate([X, X])
    tag = np.repeat([0, 1], 11)
    thick = np.concatenate([np.full(11, 1e-12), np.full(11, 2e-12)])
    grid, f = obliteration_profile(x, tag, thick, np.full(22, H), H)
    np.testing.assert_allclose(f, 3e-12 / H, rtol=1e-12)


def test_obliteration_time_is_the_critical_fraction_over_the_rate():
    thick = np.full(11, 1e-12)           # in a 1 ms window
    r = assess(INP, X, np.zeros(11), thick, np.full(11, H), [], [], 0.0, 0.0, 0.0)
    t_expected = 0.5 / (1e-12 / H / 1e-3) / 3600.0
    assert r.obliteration_time_h == pytest.approx(t_expected, rel=1e-9)
    assert r.time_to_stick_h == pytest.approx(t_expected, rel=1e-9)
    assert r.r_obliteration == pytest.approx(min(1.0, 1000 / t_expected), rel=1e-9)
    assert math.isinf(r.silting_time_h) and r.r_silting == 0.0


def test_chamber_walls_do_not_count_as_clearance():
    r = assess(INP, X, np.zeros(11), np.full(11, 1e-9), np.full(11, 100e-6), [], [], 0, 0, 0)
    assert math.isinf(r.obliteration_time_h) and r.risk_index == 0.0


def test_silting_time_counts_a_row_across_the_perimeter():
    r = assess(INP, X, np.zeros(11), np.zeros(11), np.full(11, H), [], [], 10.0, 3.0, 2.4e-6)
    rate = 10.0 / 1e-3
    assert r.silting_time_h == pytest.approx(0.0157 / 2.4e-6 / rate / 3600, rel=1e-12)
    assert r.blocked_rate_per_s == pytest.approx(3000.0)


def test_force_grows_as_the_clearance_pinches_deposits():
    """Deposits of 2.5 µm in a 3 µm gap are pinched once 1/6 of the gap is filled."""
    thick = np.full(11, 1e-13)
    d = np.full(50, 2.5e-6)
    w = np.full(50, 1e6)
    r = assess(INP, X, np.zeros(11), thick, np.full(11, H), d, w, 0.0, 0.0, 0.0)
    fdot = 1e-13 / H / 1e-3
    t_pinch = (1 - 2.5 / 3) / fdot
    Pc = 1.5 * math.pi * 0.077 * 1.25e-6
    t_force = 100.0 / (50 * 1e6 * Pc) * 1e-3       # F(t) = N Pc t / T
    assert r.force_time_h * 3600 == pytest.approx(max(t_pinch, t_force), rel=1e-6)


def test_index_is_a_union_in_0_1_and_monotone():
    lo = assess(INP, X, np.zeros(11), np.full(11, 1e-16), np.full(11, H), [], [], 0, 0, 0)
    hi = assess(INP, X, np.zeros(11), np.full(11, 1e-14), np.full(11, H), [], [], 1e3, 0, 2.4e-6)
    assert 0 <= lo.risk_index <= hi.risk_index <= 1
    assert hi.risk_index == pytest.approx(1 - (1 - hi.r_obliteration) * (1 - hi.r_silting) * (1 - hi.r_force))
