"""A run whose steady Navier–Stokes solve fails falls back to the time-integrated flow and
tracks through its snapshots (physics.unsteady_flow = "auto"), or stops (off)."""

import numpy as np
import pytest

from valvedep.cases.progress import Progress
from valvedep.cases.runner import run_case
from valvedep.errors import SolverError
from valvedep.flow import solver as flow_solver

from tinycase import tiny

pytestmark = pytest.mark.usefixtures("private_cache")

SHORT = {"unsteady_spinup": 0.3, "unsteady_window": 0.3, "unsteady_snapshots": 4,
         "particles": 120}


@pytest.fixture
def newton_fails(monkeypatch):
    """The steady Navier–Stokes solve raises as at a fold; Stokes solves still work."""
    real = flow_solver.solve

    def failing(domain, fluid, drive, *, navier_stokes=True, **kw):
        if navier_stokes:
            raise SolverError("Navier-Stokes did not converge: stuck at s = 0.211 of the target "
                              "Reynolds number", residual=4.3e-7, reached=0.211)
        return real(domain, fluid, drive, navier_stokes=False, **kw)

    monkeypatch.setattr(flow_solver, "solve", failing)


def test_failed_steady_solve_falls_back_to_the_time_resolved_flow(newton_fails, capsys):
    s = run_case(tiny(physics={"navier_stokes": True}, numerics=SHORT), write=False,
                 progress=Progress())
    tr = s["flow_time_resolved"]
    assert tr is not None and "stuck at s = 0.211" in tr["why"] and "Re_gap" in tr["why"]
    assert tr["steps"] > 0 and tr["window_s"] > 0
    err = capsys.readouterr().err
    assert "integrating the flow in time instead" in err and "flow: time-integrated" in err
    assert "integrating the flow in time 100 %" in err          # progress on a long solve
    assert ("looped over the window" in err) == (not tr["steady"])
    n = s["injected"]
    assert n == (s["deposited"] + s["escaped"] + s["blocked"] + s["agglomerated"]
                 + s["active"] + s["error"])
    assert s["error"] == 0


def test_off_stops_with_the_solver_error(newton_fails):
    with pytest.raises(SolverError, match="stuck at s = 0.211"):
        run_case(tiny(physics={"navier_stokes": True, "unsteady_flow": "off"}, numerics=SHORT),
                 write=False)


def test_a_dry_run_plans_the_time_integration_and_does_not_run_it(newton_fails, monkeypatch,
                                                                   capsys):
    from valvedep.flow import timeresolved

    def must_not_run(*args, **kw):
        raise AssertionError("a dry run integrated the flow in time")

    monkeypatch.setattr(timeresolved, "integrate_scene", must_not_run)
    s = run_case(tiny(physics={"navier_stokes": True}, numerics=SHORT), write=False,
                 dry_run=True, progress=Progress())
    plan = s["time_integration"]
    assert s["dry_run"] and plan["steps"] > 0 and plan["end_s"] == pytest.approx(
        plan["steps"] * plan["dt_s"], rel=1e-9)
    err = capsys.readouterr().err
    assert f"a run would integrate the flow in time: {plan['steps']} steps" in err
    assert "goes on with the Stokes flow" in err


def test_an_integration_over_the_step_budget_is_refused_before_it_starts(newton_fails):
    budget = r"would take \d+ steps .* numerics.unsteady_max_steps = 3;"
    with pytest.raises(SolverError, match=budget):
        run_case(tiny(physics={"navier_stokes": True},
                      numerics=dict(SHORT, unsteady_max_steps=3)), write=False)


def test_later_service_epochs_restart_from_the_last_state_without_a_steady_attempt(
        newton_fails, monkeypatch, capsys):
    """A service epoch after an unsteady one integrates again, from the previous epoch's
    last snapshot with the shorter numerics.unsteady_epoch_spinup, and does not try the
    steady solve that failed on a clearance at most 5 % wider."""
    from valvedep.flow import solver, timeresolved
    calls = []
    real_integrate, real_solve = timeresolved.integrate_scene, solver.solve

    def integrate(domain, fluid, drive, **kw):
        start = kw.get("start")
        calls.append(("integrate", None if start is None else np.array(start), kw["spinup"]))
        flow = real_integrate(domain, fluid, drive, **kw)
        calls[-1] += (flow,)
        return flow

    def steady(domain, fluid, drive, *, navier_stokes=True, **kw):
        if navier_stokes:
            calls.append(("steady",))
        return real_solve(domain, fluid, drive, navier_stokes=navier_stokes, **kw)

    monkeypatch.setattr(timeresolved, "integrate_scene", integrate)
    monkeypatch.setattr(solver, "solve", steady)
    service = {"enabled": True, "max_epochs": 3, "bootstrap": 10, "stations": 20,
               "entrance_cake": "off"}
    numerics = dict(SHORT, unsteady_epoch_spinup=0.2, unsteady_courant=6.0, particles=60)
    # a higher concentration grows a deposit within the horizon: later epochs are solved
    s = run_case(tiny(physics={"navier_stokes": True}, numerics=numerics, service=service,
                      colloid={"concentration": "50 mg/L"}), write=False, progress=Progress())
    kinds = [c[0] for c in calls]
    assert kinds[:2] == ["steady", "integrate"] and s["service"]["epochs"] >= 2
    later = calls[2:]
    assert later and all(c[0] == "integrate" for c in later), kinds
    first = calls[1]
    assert first[1] is None and first[2] == pytest.approx(0.3)      # the Stokes start
    assert not first[3].report.restarted
    for before, c in zip(calls[1:], later):
        flow = before[3]
        assert c[2] == pytest.approx(0.2) and c[3].report.restarted
        last = flow.snapshots.velocity[-1] if flow.snapshots is not None else \
            flow.velocity_coefficients
        np.testing.assert_array_equal(c[1], last)
    err = capsys.readouterr().err
    assert "integrating the flow in time (service epoch 1) 100 %" in err


def test_the_estimate_counts_a_restarted_integration_per_later_epoch():
    """A later epoch of a time-integrated flow costs the first integration's seconds per step
    times the steps of a restart (spin-up numerics.unsteady_epoch_spinup transits and the
    window): 1000 steps in 100 s over 2 + 2 transits give 75 s for a 1-transit spin-up."""
    from types import SimpleNamespace

    from valvedep.cases.resources import epoch_solve_seconds
    from valvedep.flow.timeresolved import TimeResolvedReport
    case = tiny(numerics={"unsteady_spinup": 2.0, "unsteady_window": 2.0,
                          "unsteady_epoch_spinup": 1.0})
    transit = 1e-5
    r = TimeResolvedReport(steady=False, rms_over_mean=0.0, probe_rms_over_mean=0.0,
                           growth_rate=0.0, period=None, dt=4 * transit / 1000,
                           t_spinup=2 * transit, t_window=2 * transit, steps=1000, seconds=100.0,
                           n_dofs=1, reason="")
    unsteady = SimpleNamespace(report=r, snapshots=object())
    assert epoch_solve_seconds(case, unsteady) == pytest.approx(75.0, rel=1e-9)
    # a settled or steady flow is solved as the first one was: no per-epoch integration
    assert epoch_solve_seconds(case, SimpleNamespace(report=r, snapshots=None)) is None
    assert epoch_solve_seconds(case, SimpleNamespace(report=object(), snapshots=None)) is None
