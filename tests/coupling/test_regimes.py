"""Dimensionless numbers of the default scene against the reference page's estimates."""

import numpy as np
import pytest

from valvedep.cases.library import resolve_case
from valvedep.cases.schema import with_overrides
from valvedep.coupling.regimes import decide, gap_velocity
from valvedep.flow.fuel import fuel


def test_default_scene_numbers_match_the_orders_of_magnitude_of_physics_md():
    """h = 3 µm, L = 1 mm, Δp = 5 MPa, RP-3 at 120 °C: U ≈ 7.5 m/s, Re ≈ 32, and a 2 µm
    colloid has Stokes number τp U / h ≈ 1.2."""
    case = resolve_case("servo-land")
    f = fuel(case.fuel.temperature)
    U = gap_velocity(case, f.mu)
    assert U == pytest.approx(7.5, rel=0.03)
    reg = decide(case, f.rho, f.mu, 1120.0, np.array([2e-6]), np.array([1.0]), 1.0, 1e-3)
    assert reg.numbers["gap_reynolds"] == pytest.approx(32, rel=0.05)
    tau_p = 1120 * (2e-6) ** 2 / (18 * f.mu)
    assert tau_p * U / case.geometry.gap == pytest.approx(1.2, rel=0.1)
    assert reg.decisions["navier_stokes"][0] and reg.decisions["added_mass"][0]


def test_leaving_out_follows_the_numbers_and_forcing_wins():
    case = resolve_case("servo-land")
    f = fuel(case.fuel.temperature)
    slow = with_overrides(case, drive={"pressure_drop": "1 kPa"})
    reg = decide(slow, f.rho, f.mu, 1120.0, np.array([2e-6]), np.array([1.0]), 1.0, 1e-3)
    assert not reg.decisions["navier_stokes"][0]          # Re ≈ 0.006
    assert "Re_gap" in reg.decisions["navier_stokes"][1]
    forced = with_overrides(slow, physics={"navier_stokes": True, "particle_contacts": False})
    reg = decide(forced, f.rho, f.mu, 1120.0, np.array([2e-6]), np.array([1.0]), 1.0, 1e-3)
    assert reg.decisions["navier_stokes"] == (True, "forced in the case file")
    assert reg.decisions["particle_contacts"][0] is False


def test_collision_estimate_scales_with_the_square_of_concentration():
    case = resolve_case("servo-land")
    f = fuel(case.fuel.temperature)
    d = np.full(100, 2e-6)
    one = decide(case, f.rho, f.mu, 1120.0, d, np.full(100, 1e3), 1e-9, 1e-3).numbers["expected_collisions"]
    two = decide(case, f.rho, f.mu, 1120.0, d, np.full(100, 2e3), 1e-9, 1e-3).numbers["expected_collisions"]
    assert two == pytest.approx(4 * one, rel=1e-12)
