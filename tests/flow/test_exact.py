"""Exact solutions: P2/P1 must reproduce them to round-off."""

import numpy as np
import pytest

from valvedep.cases.verification.flow import channel_study, convergence_study
from valvedep.flow.linsolve import available_methods, solve_sparse


def test_poiseuille_exact():
    r = channel_study(U_bottom=0.0)
    assert r["max_rel_error"] <= 1e-10
    assert r["flow_rate_rel_error"] <= 1e-10
    assert r["pressure_rel_error"] <= 1e-10


def test_couette_poiseuille_exact():
    r = channel_study(U_bottom=1.7)
    assert r["max_rel_error"] <= 1e-10
    assert r["flow_rate_rel_error"] <= 1e-10


def test_manufactured_rates():
    r = convergence_study(levels=(4, 8, 16))
    assert r["rate_velocity_L2"] == pytest.approx(3.0, abs=0.2)
    assert r["rate_velocity_H1"] == pytest.approx(2.0, abs=0.2)
    assert r["rate_pressure_L2"] == pytest.approx(2.0, abs=0.25)


@pytest.mark.parametrize("method", available_methods())
def test_linear_solvers_agree(method):
    r = channel_study(U_bottom=0.5, linear_solver=method, navier_stokes=False)
    assert r["max_rel_error"] <= 1e-10


def test_unknown_linear_solver():
    from valvedep.errors import InputError
    import scipy.sparse as sp
    with pytest.raises(InputError, match="linear solver"):
        solve_sparse(sp.eye(3, format="csr"), np.ones(3), method="magic")


def test_fallback_without_pypardiso(monkeypatch):
    """CI on a platform without pypardiso: ``auto`` falls back to SciPy and still works."""
    from valvedep.flow import linsolve
    monkeypatch.setattr(linsolve, "_pypardiso", None)
    assert linsolve.default_method() == "spsolve"
    assert "pardiso" not in linsolve.available_methods()
    r = channel_study(U_bottom=0.5)
    assert r["max_rel_error"] <= 1e-10
    from valvedep.errors import InputError
    import scipy.sparse as sp
    with pytest.raises(InputError, match="pypardiso"):
        solve_sparse(sp.eye(3, format="csr"), np.ones(3), method="pardiso")


@pytest.mark.skipif("pardiso" not in available_methods(), reason="needs pypardiso (MKL)")
def test_pardiso_solves_are_bit_reproducible(monkeypatch):
    """PARDISO in CNR mode: ten solves of one Taylor–Hood system (a 3 µm land, 21 k DOFs)
    give the same bits. Without iparm(34) some of them differed in the last bits (1–3 of 7
    repeats here), and with them the body-forced flows of two-way runs."""
    from valvedep.flow import taylor_hood
    from valvedep.flow.fuel import fuel
    from valvedep.flow.solver import PressureDrive, solve
    from valvedep.geometry.scenes import plain_land
    systems = []

    def capture(A, b, method="auto"):
        systems.append((A, b))
        return solve_sparse(A, b, method)
    monkeypatch.setattr(taylor_hood, "solve_sparse", capture)
    solve(plain_land(land_length=1e-3), fuel(393.15), PressureDrive(5e6), navier_stokes=False)
    A, b = systems[-1]
    assert A.shape[0] > 20_000
    first = solve_sparse(A, b, "pardiso")
    for _ in range(9):
        np.testing.assert_array_equal(solve_sparse(A, b, "pardiso"), first)
