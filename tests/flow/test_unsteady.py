"""Unsteady Navier–Stokes (semi-implicit BDF2): assembly, time order, steady fixed point,
snapshot interpolation, the stability verdict."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
import scipy.sparse as sp
from skfem import MeshTri, asm

from valvedep.cases.verification.flow import schaefer_turek_level
from valvedep.cases.verification.unsteady import temporal_convergence_study
from valvedep.errors import InputError
from valvedep.flow.stability import assess_stability, mean_period, rms_over_mean
from valvedep.flow.taylor_hood import BoundaryData, TaylorHoodSpace, solve_steady
from valvedep.flow.unsteady import (BackflowAssembler, ConvectionAssembler, SnapshotStore,
                                    TransientSolver)
from valvedep.geometry.cylinder import HEIGHT, cylinder_channel


@pytest.mark.parametrize("axisymmetric", [False, True])
def test_convection_assembler_matches_scikit_fem(axisymmetric):
    d = cylinder_channel(4)
    space = TaylorHoodSpace(d.mesh, axisymmetric=axisymmetric)
    u = np.random.default_rng(3).standard_normal(space.n_u)
    ref = asm(space.forms["convection"], space.basis_u, wind=space.basis_u.interpolate(u))
    ca = ConvectionAssembler(space)
    C = sp.coo_matrix((ca.values(u), (ca.rows, ca.cols)), shape=ref.shape).tocsr()
    assert abs(C - ref).max() <= 1e-13 * abs(ref).max()


@pytest.mark.parametrize("axisymmetric", [False, True])
def test_backflow_assembler_matches_scikit_fem(axisymmetric):
    d = cylinder_channel(4)
    space = TaylorHoodSpace(d.mesh, axisymmetric=axisymmetric)
    # a random wind enters and leaves through the outlet: both signs of (beta.n)
    u = np.random.default_rng(5).standard_normal(space.n_u)
    facets = d.boundaries["outlet"]
    fb = space.facet_basis(facets)
    ref = asm(space.forms["backflow"], fb, wind=fb.interpolate(u))
    ba = BackflowAssembler(space, facets)
    S = sp.coo_matrix((ba.values(u), (ba.rows, ba.cols)), shape=ref.shape).tocsr()
    assert abs(ref).max() > 0
    assert abs(S - ref).max() <= 1e-13 * abs(ref).max()


@pytest.mark.parametrize("axisymmetric", [False, True])
def test_skew_convection_is_skew_symmetric_on_interior_dofs(axisymmetric):
    """Temam's form: vᵀC(β)u = −uᵀC(β)v for u, v vanishing on the boundary, any β (also
    not divergence-free); the plain form is not. Straight-sided elements: on curved ones
    (MeshTri2) the r-weighted integrand is of degree 7 and the order-6 rule leaves ~1e-6."""
    mesh = MeshTri.init_sqsymmetric().refined(3)
    space = TaylorHoodSpace(mesh, axisymmetric=axisymmetric)
    beta = np.random.default_rng(5).standard_normal(space.n_u)
    edge = space.velocity_dofs(mesh.boundary_facets())
    inner = np.setdiff1d(np.arange(space.n_u), edge)
    defects = {}
    for skew in (True, False):
        ca = ConvectionAssembler(space, skew=skew)
        C = sp.coo_matrix((ca.values(beta), (ca.rows, ca.cols)),
                          shape=(space.n_u, space.n_u)).tocsr()[inner][:, inner]
        defects[skew] = abs(C + C.T).max() / abs(C).max()
    assert defects[True] <= 1e-13, defects
    assert defects[False] >= 1e-2, defects


def _closed_box_energy(form, seed, dt, steps=12):
    """G-norm |uⁿ⁺¹|² + |2uⁿ⁺¹ − uⁿ|² (mass matrix) of BDF2 steps in a closed box (every wall
    still), from a random field of speed ~10 at Re ~ 10⁶: the free decay."""
    d = cylinder_channel(4)
    space = TaylorHoodSpace(d.mesh)
    walls = np.concatenate(list(d.boundaries.values()))
    solver = TransientSolver(space, BoundaryData(dirichlet=[(walls, (0.0, 0.0))]), mu=1e-6,
                             rho=1.0, convection=form)
    u0 = 10.0 * np.random.default_rng(seed).standard_normal(space.n_u)
    u0[solver.fixed[solver.fixed < space.n_u]] = 0.0
    us = []
    solver.run(u0, dt=dt, t_end=steps * dt, callback=lambda s: us.append(s.u.copy()) and False)
    M = solver.M
    return np.array([a @ (M @ a) + (2 * a - b) @ (M @ (2 * a - b)) for b, a in zip(us, us[1:])])


@settings(max_examples=6, deadline=None, derandomize=True)
@given(seed=st.integers(0, 10_000), dt=st.sampled_from([1e-3, 0.05, 0.5, 5.0]))
def test_skew_bdf2_never_gains_kinetic_energy(seed, dt):
    """BDF2's G-stability with energy-neutral convection: the G-norm never grows, at any
    step size and Reynolds number."""
    g = _closed_box_energy("skew", seed, dt)
    assert np.all(np.diff(g) <= 1e-12 * g[:-1]), np.diff(g) / g[:-1]


def test_plain_convection_gains_energy_where_the_mesh_is_coarse():
    """The same decay with the steady solver's form: the spurious ½(∇·u)|u|² feeds energy
    in (this is what blew the worn land's jet up at 5 MPa)."""
    g = _closed_box_energy("convective", 0, 0.5)
    assert np.max(np.diff(g) / g[:-1]) > 1.0


def test_bdf2_is_second_order_in_time():
    """Manufactured nonlinear solution u = cos(2πt) U(x): error at t = 1 falls like Δt²."""
    r = temporal_convergence_study(dts=(0.1, 0.05, 0.025), n=12)
    errs = [lv["velocity_L2"] for lv in r["levels"]]
    assert 1.8 <= r["rate"] <= 2.2, r
    for a, b in zip(errs, errs[1:]):
        assert 3.2 <= a / b <= 4.8, errs


def _cylinder_problem(n_side, U_m):
    d = cylinder_channel(n_side)
    b = d.boundaries
    space = TaylorHoodSpace(d.mesh)

    def inflow(X):
        return np.array([4 * U_m * X[1] * (HEIGHT - X[1]) / HEIGHT ** 2, 0 * X[1]])

    bc = BoundaryData(dirichlet=[(b["wall"], (0.0, 0.0)), (b["cylinder"], (0.0, 0.0)),
                                 (b["inlet"], inflow)],
                      pressure=[(b["outlet"], 0.0)], backflow=[b["outlet"]])
    return d, space, bc


def test_steady_state_is_a_fixed_point_and_wall_force_is_the_drag():
    """DFG 2D-1 (Re = 20): the steady Navier–Stokes solution does not move under BDF2, and
    the step's wall reaction gives the drag of the steady volume formula."""
    d, space, bc = _cylinder_problem(8, 0.3)
    u_s, p_s, _, _ = solve_steady(space, bc, mu=1e-3, rho=1.0, navier_stokes=True)
    cyl = space.velocity_dofs(d.boundaries["cylinder"])
    cx = cyl[space.component[cyl] == 0]
    coef = 2.0 / (1.0 * 0.2 ** 2 * 0.1)
    solver = TransientSolver(space, bc, mu=1e-3, rho=1.0, convection="convective")
    r = solver.run(u_s, u_previous=u_s, dt=0.05, t_end=0.2,
                   monitors={"cd": lambda s: -coef * s.reaction[cx].sum()})
    assert np.abs(r.u - u_s).max() <= 1e-8 * np.abs(u_s).max()
    assert np.abs(r.p - p_s).max() <= 1e-7 * np.abs(p_s).max()
    cd_steady = schaefer_turek_level(8)["cd"]
    assert r.monitors["cd"][-1] == pytest.approx(cd_steady, rel=1e-8)


def test_snapshot_store_interpolates_linearly_and_wraps_periods():
    t = np.array([0.0, 0.5, 1.5, 2.0])
    a, b = np.array([1.0, -2.0, 3.0]), np.array([0.5, 0.25, -1.0])
    vel = t[:, None] * a + b                      # exactly linear in time
    s = SnapshotStore(t, vel, 2 * vel)
    for tq in (0.0, 0.2, 0.5, 1.1, 2.0):
        np.testing.assert_allclose(s.velocity_at(tq), tq * a + b, rtol=0, atol=1e-14)
        np.testing.assert_allclose(s.pressure_at(tq), 2 * (tq * a + b), rtol=0, atol=1e-14)
    with pytest.raises(InputError):
        s.velocity_at(2.5)
    # a periodic signal sampled over one period: t and t + period give the same field
    tp = np.linspace(0.0, 1.0, 11)
    vp = np.sin(2 * np.pi * tp)[:, None] * a
    sp_ = SnapshotStore(tp, vp, vp, period=1.0)
    np.testing.assert_allclose(sp_.velocity_at(3.25), sp_.velocity_at(0.25), atol=1e-14)
    np.testing.assert_allclose(sp_.velocity_at(0.3), np.sin(0.6 * np.pi) * a, atol=1e-14)


def test_signal_helpers():
    t = np.linspace(0.0, 10.0, 2001)
    period, n = mean_period(t, 3.0 + np.sin(2 * np.pi * t / 0.7 + 0.3))
    assert period == pytest.approx(0.7, rel=1e-4) and n >= 13
    assert rms_over_mean(2.0 + 0.1 * np.sin(2 * np.pi * t)) == pytest.approx(
        0.1 / np.sqrt(2) / 2.0, rel=1e-3)


def test_low_reynolds_cylinder_wake_is_stable():
    """DFG 2D-1 at Re = 20 (below the onset of shedding, Re ≈ 47 unconfined): a perturbed
    steady state returns to steady."""
    d, space, bc = _cylinder_problem(4, 0.3)
    u_s, _, _, _ = solve_steady(space, bc, mu=1e-3, rho=1.0, navier_stokes=True)
    r = assess_stability(space, bc, u_s, mu=1e-3, rho=1.0, dt=0.1, t_end=3.0,
                         outlet_facets=d.boundaries["outlet"], probe=(0.5, 0.2),
                         perturbation=1e-2, seed=1, snapshot_every=3)
    assert r.stable, r.summary()
    assert r.growth_rate < 0 and r.rms_over_mean < 1e-3 and r.period is None
    assert len(r.snapshots) > 0 and r.snapshots.times[0] >= r.window_start


@pytest.mark.parametrize("axisymmetric", [False, True])
def test_grad_div_form_integrates_the_squared_divergence(axisymmetric):
    """g(u, u) = ∫(∇·u)² [r] dA exactly for a quadratic field P2 holds exactly: planar
    u = (x², xy) on [0, 1]² (∇·u = 3x, ∫ = 3); axisymmetric u = (0, r²) on z ∈ [0, 1],
    r ∈ [1, 2] (∇·u = ∂_r u_r + u_r/r = 3r, ∫ 9r² r dr = 9 (2⁴ − 1)/4)."""
    mesh = MeshTri.init_sqsymmetric().refined(2)
    if axisymmetric:
        mesh = mesh.translated((0.0, 1.0))
    space = TaylorHoodSpace(mesh, axisymmetric=axisymmetric)
    G = asm(space.forms["grad_div"], space.basis_u)
    X, comp = space.basis_u.doflocs, space.component
    if axisymmetric:
        u = np.where(comp == 1, X[1] ** 2, 0.0)
        exact = 9.0 * (2.0 ** 4 - 1.0) / 4.0
    else:
        u = np.where(comp == 0, X[0] ** 2, X[0] * X[1])
        exact = 3.0
    assert u @ (G @ u) == pytest.approx(exact, rel=1e-12)
    assert abs(G - G.T).max() <= 1e-14 * abs(G).max()
