"""Flow through the clearance scenes: FieldArrays contract, drives, moving spool, errors."""

import math

import numpy as np
import pytest

from valvedep.cases.verification.flow import annulus_flow_rate, leakage_study
from valvedep.errors import InputError, SolverError
from valvedep.fieldarrays import FieldArrays
from valvedep.flow import (BoundaryData, FlowRateDrive, PressureDrive, TaylorHoodSpace, fuel,
                           solve, solve_steady)
from valvedep.geometry import grooved_land, metering_edge, plain_land

FUEL = fuel(393.15)


@pytest.fixture(scope="module")
def planar_field():
    return solve(plain_land(), FUEL, PressureDrive(1e6), navier_stokes=True)


def test_field_arrays_contract(planar_field):
    f = planar_field
    a = f.arrays
    assert isinstance(a, FieldArrays)
    d = f.domain
    assert np.array_equal(a.vertices, d.vertices)
    # P2 nodes: vertices first, then edge midpoints; velocity matches evaluate() there
    nv = len(a.vertices)
    mids = 0.5 * (a.vertices[a.elements[:, 0]] + a.vertices[a.elements[:, 1]])
    vel, _ = f.evaluate(mids[:50] * (1 - 1e-12) + 1e-12 * a.vertices[a.elements[:50, 2]])
    assert np.allclose(vel, a.velocity[a.elem_p2[:50, 3]], rtol=1e-8, atol=1e-9)
    assert a.elem_p2[:, :3].max() < nv and a.elem_p2[:, 3:].min() >= nv
    # wall velocity zero on a fixed spool; density/viscosity of the fuel
    assert np.all(a.wall_velocity == 0) and a.density == FUEL.rho and a.viscosity == FUEL.mu
    assert set(a.tag_names) == {"spool", "sleeve"}


def test_gap_profile_is_poiseuille(planar_field):
    """Mid-land the gap flow is the lubrication parabola with the local pressure gradient."""
    f = planar_field
    p = f.domain.params
    h, x0 = p.gap, 0.5 * p.land_length
    ys = p.y_land + h * np.linspace(0.05, 0.95, 7)
    vel, _ = f.evaluate(np.column_stack([np.full(7, x0), ys]))
    _, p1 = f.evaluate([[x0 - 20e-6, p.y_land + h / 2]])
    _, p2 = f.evaluate([[x0 + 20e-6, p.y_land + h / 2]])
    G = (p1[0] - p2[0]) / 40e-6
    eta = ys - p.y_land
    exact = G / (2 * FUEL.mu) * eta * (h - eta)
    assert np.allclose(vel[:, 0], exact, rtol=1e-6)
    assert np.abs(vel[:, 1]).max() < 1e-6 * np.abs(vel[:, 0]).max()


def test_flow_rate_drive_matches_pressure_drive(planar_field):
    q = planar_field.leakage_flow_rate()
    f2 = solve(planar_field.domain, FUEL, FlowRateDrive(q), navier_stokes=True)
    assert f2.flow_rate("outlet") == pytest.approx(q, rel=1e-9)
    assert f2.info["inlet_pressure"] == pytest.approx(1e6, rel=1e-6)
    assert planar_field.flow_rate("inlet") == pytest.approx(-q, rel=1e-9)
    assert planar_field.pressure_drop() == pytest.approx(1e6, rel=1e-4)
    assert 0 < planar_field.gap_reynolds_number() < 20


def test_moving_spool_couette_poiseuille_in_gap():
    """A spool moving at U: mid-land the gap profile is Couette + the local Poiseuille part."""
    U = 0.2
    d = plain_land(spool_velocity=U)
    f = solve(d, FUEL, PressureDrive(1e5), navier_stokes=False)
    p = d.params
    h, x0 = p.gap, 0.5 * p.land_length
    eta = h * np.linspace(0.0, 1.0, 9)
    vel, _ = f.evaluate(np.column_stack([np.full(9, x0), p.y_land + eta * (1 - 1e-12)]))
    _, p1 = f.evaluate([[x0 - 20e-6, p.y_land + h / 2]])
    _, p2 = f.evaluate([[x0 + 20e-6, p.y_land + h / 2]])
    G = (p1[0] - p2[0]) / 40e-6
    exact = U * (1 - eta / h) + G / (2 * FUEL.mu) * eta * (h - eta)
    assert np.allclose(vel[:, 0], exact, rtol=1e-6, atol=1e-9 * U)
    names = np.array(f.arrays.tag_names)[f.arrays.wall_tags]
    assert np.all(f.arrays.wall_velocity[names == "spool", 0] == U)
    assert np.all(f.arrays.wall_velocity[names == "sleeve"] == 0.0)


def test_axisymmetric_annulus_leakage():
    r = leakage_study(gaps=(10e-6,), land_length=1e-3)[0]
    assert r["axisymmetric_rel_error"] < 0.02
    assert r["planar_rel_error"] < 0.02
    assert annulus_flow_rate(1.0, 1.001, 1.0, 1.0, 1.0) == pytest.approx(
        math.pi * 2 * 1.0005 * 1e-9 / 12, rel=1e-6)


def test_leakage_error_falls_with_land_over_gap():
    rows = leakage_study(gaps=(15e-6, 7.5e-6, 3.75e-6))
    for key in ("planar_rel_error", "axisymmetric_rel_error"):
        errs = [r[key] for r in rows]
        assert errs[0] > errs[1] > errs[2]
        assert errs[-1] < 0.01


@pytest.mark.parametrize("build, navier_stokes", [(grooved_land, True),
                                                   (metering_edge, False)])
def test_other_scenes_solve(build, navier_stokes):
    """Grooved land: Navier–Stokes. Metering edge: Stokes (at 0.2 MPa the orifice jet has
    Re ≈ 10³, beyond steady laminar flow; a Navier–Stokes solve there raises SolverError)."""
    f = solve(build(axisymmetric=True), FUEL, PressureDrive(2e5), navier_stokes=navier_stokes)
    a = f.arrays
    assert np.all(np.isfinite(a.velocity))
    q_in = -f.flow_rate("inlet")
    assert q_in > 0
    assert f.flow_rate("outlet") == pytest.approx(q_in, rel=1e-8)   # mass conservation


def test_evaluate_outside_raises(planar_field):
    with pytest.raises(InputError, match="outside"):
        planar_field.evaluate([[0.0, 1.0]])


def test_nonconvergence_raises_solver_error():
    from valvedep.geometry.cylinder import HEIGHT, cylinder_channel
    d = cylinder_channel(4)
    b = d.boundaries
    space = TaylorHoodSpace(d.mesh)
    bc = BoundaryData(dirichlet=[(b["wall"], (0, 0)), (b["cylinder"], (0, 0)),
                                 (b["inlet"], lambda X: np.array(
                                     [4 * 30.0 * X[1] * (HEIGHT - X[1]) / HEIGHT ** 2,
                                      0 * X[1]]))],
                      pressure=[(b["outlet"], 0.0)])
    with pytest.raises(SolverError, match="residual"):
        solve_steady(space, bc, mu=1e-6, rho=1.0, navier_stokes=True, max_iter=2)


def test_field_export(tmp_path, planar_field):
    import meshio
    for suffix in (".vtu", ".xdmf"):
        path = tmp_path / f"flow{suffix}"
        planar_field.write(path)
        m = meshio.read(path)
        assert m.point_data["velocity"].shape == (len(planar_field.arrays.velocity), 3)
