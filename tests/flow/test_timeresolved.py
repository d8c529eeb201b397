"""The time-integrated flow (valvedep.flow.timeresolved): the steady Navier–Stokes flow is
a fixed point of the time integration and is judged steady; a flow that has not settled is
kept as looped snapshots whose tracker series reproduces them; the flow cache keeps them."""

import numpy as np
import pytest

from valvedep.flow import PressureDrive, fuel, solve
from valvedep.flow.timeresolved import integrate_scene
from valvedep.geometry import plain_land

SMALL = dict(gap=3e-6, land_length=2e-4, chamber_length=5e-5, chamber_depth=2e-5)


@pytest.fixture(scope="module")
def scene():
    dom = plain_land(**SMALL)
    fl, dr = fuel(393.15), PressureDrive(1e6)
    return dom, fl, dr, solve(dom, fl, dr, navier_stokes=True)


def test_steady_navier_stokes_is_a_fixed_point_and_judged_steady(scene):
    """Without the stabilisation (no grad-div, backflow term on the outlet only, as in the
    steady solve) the scheme's fixed point is the steady solution to round-off."""
    dom, fl, dr, ns = scene
    f = integrate_scene(dom, fl, dr, spinup=0.5, window=0.5, snapshots=4, start=ns,
                        grad_div=0.0, backflow=("outlet",))
    assert f.report.steady, f.report.reason
    assert f.snapshots is None and f.field_series() is None
    du = np.abs(f.velocity_coefficients - ns.velocity_coefficients).max()
    assert du <= 1e-10 * np.abs(ns.velocity_coefficients).max()
    assert f.leakage_flow_rate() == pytest.approx(ns.leakage_flow_rate(), rel=1e-10)


def test_the_stabilised_scheme_settles_near_the_steady_flow_with_less_divergence(scene):
    """With the run's stabilisation (grad-div 100 viscosities, the backflow term on the inlet
    too) the steady start settles to a nearby steady state: the grad-div term changes the
    discrete solution where ∇·u_h is largest (the land's entrance corners), so the state is
    not the steady solve's to round-off, but its pointwise divergence is smaller and the
    leakage within 0.5 % (measured: −0.32 %; docs/unsteady-flow.md)."""
    from skfem import asm
    dom, fl, dr, ns = scene
    f = integrate_scene(dom, fl, dr, spinup=2.0, window=0.5, snapshots=4, start=ns)
    r = f.report
    assert r.steady and r.grad_div == 100.0 and r.backflow == ("outlet", "inlet"), r.reason
    assert f.leakage_flow_rate() == pytest.approx(ns.leakage_flow_rate(), rel=5e-3)
    G = asm(ns.space.forms["grad_div"], ns.space.basis_u)
    div_l2 = [float(np.sqrt(u @ (G @ u))) for u in (ns.velocity_coefficients,
                                                     f.velocity_coefficients)]
    assert div_l2[1] < 0.5 * div_l2[0], div_l2


def test_a_flow_still_moving_is_kept_as_looped_snapshots(scene):
    """From the impulsive Stokes start the chamber's recirculation is still developing after
    a short spin-up: unsteady, with the window's mean as the flow and its snapshots as a
    series the tracker follows (the same field at the snapshot times)."""
    dom, fl, dr, ns = scene
    f = integrate_scene(dom, fl, dr, spinup=0.3, window=0.3, snapshots=5)
    r = f.report
    assert not r.steady and f.snapshots is not None
    s = f.snapshots
    assert len(s) >= 5 and s.times[0] == 0.0 and s.period > s.times[-1]
    np.testing.assert_allclose(f.velocity_coefficients, s.velocity.mean(axis=0), rtol=1e-12)
    series = f.field_series()
    k = 2
    np.testing.assert_allclose(series.velocity[k], f.nodal_velocity(s.velocity[k]), rtol=0,
                               atol=0)
    pts = dom.vertices[dom.triangles[[10, 400, 900]]].mean(axis=1)    # element centroids
    u_t = f.evaluate(pts, float(s.times[k]))[0]
    f_k = type(f)(domain=dom, fluid=fl, drive=dr, velocity_coefficients=s.velocity[k],
                  pressure_coefficients=s.pressure[k], space=f.space, report=ns.report)
    np.testing.assert_allclose(u_t, f_k.evaluate(pts)[0], rtol=1e-12)
    # the Stokes flow overestimates the leakage; the inertia of the integrated flow lowers it
    # towards the steady Navier–Stokes value
    stokes = solve(dom, fl, dr, navier_stokes=False)
    q = f.leakage_flow_rate()
    assert ns.leakage_flow_rate() * 0.99 < q < stokes.leakage_flow_rate()
    d = r.to_dict()
    assert d["steps"] == r.steps and d["window_s"] == pytest.approx(r.t_window)
    assert type(r).from_dict(d).to_dict() == d


def test_the_integration_is_reproducible_to_the_bit(scene):
    """Two integrations of the same scene give the same snapshots, bit for bit (PARDISO in
    its conditional-reproducibility mode where it is used; SuperLU is deterministic)."""
    dom, fl, dr, ns = scene
    a, b = (integrate_scene(dom, fl, dr, spinup=0.3, window=0.3, snapshots=5) for _ in range(2))
    np.testing.assert_array_equal(a.snapshots.velocity, b.snapshots.velocity)
    np.testing.assert_array_equal(a.snapshots.pressure, b.snapshots.pressure)


def test_an_integration_restarts_from_a_neighbouring_flows_last_state(scene):
    """restart_state is the last snapshot of an unsteady window (the settled state of a
    steady one, None for a flow not integrated in time), and integrate_scene starts from it
    (a start of another size is refused)."""
    from valvedep.errors import SolverError
    from valvedep.flow.timeresolved import restart_state
    dom, fl, dr, ns = scene
    f = integrate_scene(dom, fl, dr, spinup=0.3, window=0.3, snapshots=5)
    assert restart_state(ns) is None
    np.testing.assert_array_equal(restart_state(f), f.snapshots.velocity[-1])
    last = f.snapshots.velocity[-1]
    g = integrate_scene(dom, fl, dr, spinup=0.1, window=0.1, snapshots=3, start=last)
    # from the developed state the flow stays near the first window's end (measured: leakage
    # 8e-5 and field 0.10 away); from the Stokes start it is still in its transient (3e-3
    # and 0.41)
    assert g.leakage_flow_rate() == pytest.approx(f.leakage_flow_rate(), rel=1e-3)
    assert np.abs(g.velocity_coefficients - last).max() < 0.2 * np.abs(last).max()
    assert g.report.restarted and not f.report.restarted
    assert "from the previous state" in g.report.summary()
    assert "from the Stokes flow" in f.report.summary()
    with pytest.raises(SolverError, match="velocity coefficients"):
        integrate_scene(dom, fl, dr, spinup=0.1, window=0.1, start=np.zeros(7))


def test_skew_convection_agrees_where_the_mesh_resolves_the_flow(scene):
    """Temam's form differs from the steady solver's by ½(∇·u)u·v, which is small where the
    Taylor–Hood velocity is nearly divergence-free: on this short land the integrated flow
    stays at the steady Navier–Stokes leakage (on the worn land at 5 MPa it does not:
    docs/unsteady-flow.md)."""
    dom, fl, dr, ns = scene
    f = integrate_scene(dom, fl, dr, spinup=0.5, window=0.5, snapshots=4, start=ns,
                        convection="skew", grad_div=0.0, backflow=("outlet",))
    assert f.leakage_flow_rate() == pytest.approx(ns.leakage_flow_rate(), rel=1e-4)


def test_a_window_far_above_the_stokes_speeds_is_a_blow_up(scene, monkeypatch):
    """A blown-up state can stay finite (the worn land's reached 10⁴ times its speeds): the
    window is refused when it exceeds BLOWUP_SPEED times the Stokes flow's largest velocity."""
    from valvedep.errors import SolverError
    from valvedep.flow import stability, timeresolved
    real = stability.scene_stability

    def blown(*args, **kwargs):
        r = real(*args, **kwargs)
        r.snapshots.velocity[-1] *= 2.0 * timeresolved.BLOWUP_SPEED
        return r

    monkeypatch.setattr(stability, "scene_stability", blown)
    dom, fl, dr, ns = scene
    with pytest.raises(SolverError, match="blew up"):
        integrate_scene(dom, fl, dr, spinup=0.2, window=0.2, snapshots=3, start=ns)


def test_the_step_is_planned_on_at_most_the_bernoulli_speed():
    """A jet's Stokes flow runs far faster than inertia lets it (3,300 against 83 m/s on the
    metering edge at 2.5 MPa): the step's speed scale is capped at sqrt(2Δp/ρ); the step
    count, 10.5 L / (Courant · cell size) at the default schedule, is the same either way."""
    from types import SimpleNamespace

    from valvedep.flow.timeresolved import plan_integration
    fl = fuel(393.15)
    params = SimpleNamespace(land_length=1e-3, cells_across_gap=8)
    domain = SimpleNamespace(params=params, length_scale=3e-6, vertices=np.zeros((1, 2)))
    bernoulli = float(np.sqrt(2.0 * 2.5e6 / fl.rho))
    plans = {}
    for speed in (0.5 * bernoulli, 40.0 * bernoulli):
        stokes = SimpleNamespace(drive=PressureDrive(2.5e6), fluid=fl,
                                 nodal_velocity=lambda s=speed: np.array([[s, 0.0]]))
        plans[speed] = plan_integration(domain, stokes, courant=2.0, spinup=5.0, window=2.0)
    slow, fast = plans[0.5 * bernoulli], plans[40.0 * bernoulli]
    assert slow.dt == pytest.approx(2.0 * (3e-6 / 8) / (0.5 * bernoulli), rel=1e-12)
    assert fast.dt == pytest.approx(2.0 * (3e-6 / 8) / bernoulli, rel=1e-12)
    assert slow.steps == fast.steps == pytest.approx(10.5 * 1e-3 / (2.0 * 3e-6 / 8), abs=2)
