"""Stiff and extreme scenes, each small: finite fields, closed mass balance, sane trends."""

import math
import re

import h5py
import numpy as np
import pytest

from valvedep.cases.runner import run_case
from valvedep.particles.adhesion.criterion import assess_impact, make_body
from valvedep.particles.tracker import state as st

from tinycase import tiny

def scene(**sections):
    """The tiny scene with 120 parcels, seed 3, and ``sections`` merged in."""
    numerics = {"particles": 120, "seed": 3, **sections.pop("numerics", {})}
    return tiny("extreme", numerics=numerics, **sections)


pytestmark = pytest.mark.usefixtures("private_cache")


def check_sane(s):
    counts = [s[k] for k in ("deposited", "agglomerated", "blocked", "escaped", "active", "error")]
    assert sum(counts) == s["injected"] and s["error"] == 0
    parts = sum(s[f"{k}_mass_kg"] for k in ("deposited", "escaped", "blocked", "active"))
    assert parts == pytest.approx(s["injected_mass_kg"], rel=1e-12)
    for key in ("leakage_m3_per_s", "deposited_mass_kg", "deposition_rate_kg_per_h"):
        assert math.isfinite(s[key]), key


EXTREMES = {
    "tiny-and-huge-particles": dict(colloid={"d_min": "0.1 um", "d_max": "35 um"}),
    "fuel-at-minus-40C": dict(fuel={"temperature": "-40 C"}),
    "fuel-at-200C": dict(fuel={"temperature": "200 C"}),
    "low-pressure-1kPa": dict(drive={"pressure_drop": "1 kPa"}),
    "clearance-1um": dict(geometry={"gap": "1 um"}, colloid={"d_max": "30 um"}),
    "clearance-30um": dict(geometry={"gap": "30 um", "chamber_depth": "60 um"}),
    "clearance-50um": dict(geometry={"gap": "50 um", "chamber_depth": "0.1 mm"}),
    "spool-moving-no-pressure": dict(drive={"pressure_drop": 0.0, "spool_velocity": "0.5 m/s"}),
}


@pytest.mark.parametrize("name", EXTREMES)
def test_extreme_scene_is_sane(name):
    check_sane(run_case(scene(**EXTREMES[name]), write=False))


def test_particles_up_to_60um_larger_than_the_gap_all_stop_at_the_entrance(tmp_path):
    """Colloids of 0.1-60 µm into a 3 µm gap: about half the parcels are larger than the gap.
    None of those can pass the clearance: none ESCAPED, and every one that reached a fate ends
    DEPOSITED or BLOCKED upstream of the land or on its face (x <= 0), none inside the land.
    (They deposit rather than block: each adheres at its first contact with the entrance,
    before it wedges.) A large parcel on a slow path near the chamber corner may not have
    reached the entrance by the end of the simulated time: at most 2 % stay ACTIVE."""
    gap = 3e-6
    s = run_case(scene(geometry={"chamber_depth": "0.1 mm"},
                       colloid={"d_min": "0.1 um", "d_max": "60 um"}), out_dir=tmp_path)
    check_sane(s)
    with h5py.File(tmp_path / "results.h5") as f:
        p = f["particles"]
        d, status, x = p["diameter"][:], p["status"][:], p["fate_pos"][:, 0]
    big = d > gap
    stopped = np.isin(status, [st.DEPOSITED, st.BLOCKED])
    assert big.sum() >= 0.3 * len(d)                      # the scene does test large particles
    active = status == st.ACTIVE
    assert not np.any(status[big] == st.ESCAPED)          # no large parcel passes
    assert np.all(stopped[big & ~active]), np.unique(status[big])
    assert np.sum(big & active) <= 0.02 * big.sum()       # still on their way at t_end
    assert np.all(x[big & ~active] <= 1e-12), x[big & ~active].max()   # the land starts at x = 0
    assert np.any(status[~big] == st.ESCAPED)             # while small ones pass


def test_leakage_rises_with_clearance_and_temperature():
    """Leakage ∝ h³/μ: a wider gap and hotter (thinner) fuel both leak more."""
    q = {h: run_case(scene(geometry={"gap": f"{h} um"}, numerics={"particles": 20}),
                     write=False)["leakage_m3_per_s"] for h in (2, 3, 4)}
    assert q[2] < q[3] < q[4]
    assert q[4] / q[2] == pytest.approx(8.0, rel=0.1)
    cold = run_case(scene(fuel={"temperature": "20 C"}, numerics={"particles": 20}), write=False)
    hot = run_case(scene(fuel={"temperature": "150 C"}, numerics={"particles": 20}), write=False)
    assert hot["leakage_m3_per_s"] > cold["leakage_m3_per_s"]


@pytest.mark.parametrize("angle", [0.0, 45.0, 89.0, 89.9])
def test_grazing_impacts_follow_the_normal_velocity(angle):
    """At 89.9° the normal velocity is V cos θ ≈ 1.7e-3 V: the impact adheres; head-on at
    5 m/s a 20 µm gum sphere in air rebounds (critical 1.7 m/s, set by its surface energy
    below the drop tests' sizes); the outcome follows V_n against the critical velocity and
    results stay finite."""
    a = assess_impact(make_body("colloid", 20e-6), make_body("steel440c", None), angle, velocity=5.0)
    assert math.isfinite(a["W1"]) and math.isfinite(a["W2"])
    assert a["normal_velocity"] == pytest.approx(5.0 * math.cos(math.radians(angle)))
    assert a["outcome"] == ("adhere" if a["normal_velocity"] < a["critical_velocity"] else "rebound")
    assert (a["outcome"] == "adhere") == (angle >= 89.0)


def test_impacts_exactly_at_the_sticking_and_yield_velocities():
    p, t = make_body("colloid", 20e-6), make_body("steel440c", None)
    base = assess_impact(p, t)
    at_vs = assess_impact(p, t, velocity=base["V_s"])
    at_vy = assess_impact(p, t, velocity=base["V_y"])
    assert base["condition"] == 2
    assert at_vs["mode"] == "plastic"         # V_n ≥ V_s is plastic in condition 2
    assert at_vy["mode"] == "elastic" and at_vy["outcome"] == "adhere"   # V_y < V_s: sticks


def test_35_MPa_fails_in_one_line_naming_the_target_and_the_reached_reynolds_number():
    """Δp = 35 MPa over a 0.3 mm land: steady Newton with Reynolds continuation does not reach
    the target. The run raises a SolverError naming the target gap Reynolds number (the
    lubrication estimate ρ U h / μ with U = h²Δp/(12 μ L), about 750) and the fraction of it
    the continuation reached (strictly between 0 and 1), as one line; the time integration
    the run falls back on (physics.unsteady_flow = "auto") would take more steps than
    numerics.unsteady_max_steps allows, and the same line says how many.

    This asserts what the code does today; a solver that converges at 35 MPa makes this test
    fail, and then it should become a test of the converged run."""
    from valvedep import SolverError
    from valvedep.flow.fuel import fuel
    with pytest.raises(SolverError) as err:
        run_case(scene(drive={"pressure_drop": "35 MPa"}, physics={"navier_stokes": True},
                       numerics={"particles": 50}), write=False)
    exc, message = err.value, str(err.value)
    f = fuel(393.15)
    h, L, dp = 3e-6, 0.3e-3, 35e6
    re_target = f.rho * (h * h * dp / (12 * f.mu * L)) * h / f.mu
    target = float(re.search(r"target Reynolds number of the land's exit jet, Re_gap = ([0-9.e+]+)",
                             message)[1])
    assert target == pytest.approx(re_target, rel=0.01)
    assert exc.reached is not None and 0.0 < exc.reached < 1.0
    reached = float(re.search(r"reached about Re_gap = ([0-9.e+]+)", message)[1])
    assert reached == pytest.approx(exc.reached * target, rel=5e-3)
    steps = int(re.search(r"would take (\d+) steps", message)[1])
    assert steps > 2000 and "numerics.unsteady_max_steps = 2000" in message
    assert "\n" not in message


@pytest.mark.slow
def test_35_MPa_runs_with_a_time_integrated_flow_at_courant_4(capsys):
    """The same scene run as the bundled worn land is (Courant 4, spin-up and window of 2
    transits: 1200 steps, about 2 min): a time-integrated flow, a closed mass balance, a
    leakage below the Stokes flow's (inertia only adds losses) and the heating and Barus
    estimates in the output (docs/unsteady-flow.md, "35 MPa over a 0.3 mm land")."""
    from valvedep.cases.flowcache import fluid_of
    from valvedep.cases.progress import Progress
    from valvedep.cases.scene import build_domain
    from valvedep.flow import PressureDrive, solve
    case = scene(drive={"pressure_drop": "35 MPa"}, physics={"navier_stokes": True},
                 numerics={"particles": 50, "unsteady_courant": 4.0, "unsteady_spinup": 2.0,
                           "unsteady_window": 2.0})
    s = run_case(case, write=False, progress=Progress())
    check_sane(s)
    err = capsys.readouterr().err
    assert "viscous heating ΔT ≈ Δp/(ρ c_p) = 19.9 K" in err and "Barus" in err
    tr = s["flow_time_resolved"]
    assert tr["steps"] == 1200 and "Re_gap = 756" in tr["why"]
    stokes = solve(build_domain(case), fluid_of(case), PressureDrive(35e6), navier_stokes=False)
    assert 0.2 * stokes.leakage_flow_rate() < s["leakage_m3_per_s"] < stokes.leakage_flow_rate()
