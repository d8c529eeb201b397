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
