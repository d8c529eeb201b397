"""Taylor–Hood P2/P1 assembly and the Newton / Reynolds-continuation solve.

This module knows meshes, boundary facets and numbers, not scenes: :func:`solve_steady` is
used by :func:`valvedep.flow.solve` (clearance scenes, in units of the gap) and directly by
the verifications (channel, cylinder, manufactured solution).

Discrete problem, unknowns ``x = (u, p[, λ])``: find ``x`` with ``x = g`` on Dirichlet DOFs and

.. math::
    R(x) = K x + s\\,\\rho\\, C(u)\\,u - F = 0 \\quad\\text{on the free DOFs},\\qquad
    K = \\begin{pmatrix} \\mu A & B^T & \\phi \\\\ B & 0 & 0 \\\\ \\phi^T & 0 & 0\\end{pmatrix},

with ``A`` the (r-weighted) vector Laplacian, ``B`` the divergence, ``C(β)`` the convection
about ``β``, ``φ`` the inlet flux functional and ``λ`` its multiplier (the inlet pressure)
when a flow rate is imposed. Newton's step solves
``(K + sρ(C(u) + C_r(u))) δ = -R``; ``s`` is the Reynolds-continuation parameter (1 = the
requested Reynolds number).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
import scipy.sparse as sp
from skfem import Basis, ElementTriP1, ElementTriP2, ElementVector, FacetBasis, asm

from ..errors import SolverError
from .forms import forms
from .linsolve import solve_sparse

#: Default quadrature order (exact for the cubic-times-quadratic convection terms and
#: accurate for the r-weighted axisymmetric terms).
INTORDER = 6

#: Relative residual above which a nonlinear step is a Picard (Oseen) step rather than a
#: Newton step: Picard converges from farther away, Newton quadratically near the solution.
PICARD_SWITCH = 1.0

#: Halvings of the Newton step tried by the backtracking line search.
LINE_SEARCH_STEPS = 4

#: Most Reynolds-continuation steps before a Navier–Stokes solve is declared failed.
MAX_CONTINUATION_STEPS = 24


@dataclass
class SolveReport:
    """What the nonlinear solve did.

    Attributes
    ----------
    converged : bool
    iterations : int
        Total Newton iterations (over all continuation steps).
    residuals : list of float
        Relative residual ``‖R_free‖ / ‖F_free‖`` after each iteration of the final step.
    continuation : list of (float, int, float)
        ``(s, iterations, final relative residual)`` per continuation step; ``s = 1`` is the
        requested Reynolds number (``[]`` for a Stokes solve).
    seconds_assembly, seconds_solve : float
        Wall time in assembly and in the linear solver.
    linear_solver : str
    n_dofs : int
    """

    converged: bool = False
    iterations: int = 0
    residuals: list = field(default_factory=list)
    continuation: list = field(default_factory=list)
    seconds_assembly: float = 0.0
    seconds_solve: float = 0.0
    linear_solver: str = "auto"
    n_dofs: int = 0
    navier_stokes: bool = False

    def summary(self) -> str:
        steps = ", ".join(f"s={s:.3g}: {k} it" for s, k, _ in self.continuation)
        last = self.residuals[-1] if self.residuals else float("nan")
        return (f"{'Navier-Stokes' if self.navier_stokes else 'Stokes'}: {self.n_dofs} DOFs, "
                f"{self.iterations} iterations, final relative residual {last:.2e}"
                + (f" ({steps})" if steps else ""))


@dataclass
class TaylorHoodSpace:
    """P2 velocity and P1 pressure bases on one mesh, and the DOF bookkeeping."""

    mesh: object
    axisymmetric: bool = False
    intorder: int = INTORDER

    def __post_init__(self) -> None:
        self.basis_u = Basis(self.mesh, ElementVector(ElementTriP2()), intorder=self.intorder)
        self.basis_p = Basis(self.mesh, ElementTriP1(), intorder=self.intorder)
        self.n_u = self.basis_u.N
        self.n_p = self.basis_p.N
        comp = np.empty(self.n_u, dtype=np.int64)
        for k, idx in enumerate(self.basis_u.split_indices()):
            comp[idx] = k
        self.component = comp
        self.forms = forms(self.axisymmetric)

    # --- boundary pieces ------------------------------------------------------------
    def facet_basis(self, facets: np.ndarray, pressure: bool = False) -> FacetBasis:
        elem = ElementTriP1() if pressure else ElementVector(ElementTriP2())
        return FacetBasis(self.mesh, elem, facets=np.asarray(facets), intorder=self.intorder)

    def velocity_dofs(self, facets: np.ndarray) -> np.ndarray:
        """All velocity DOFs (both components) on ``facets``."""
        return np.asarray(self.basis_u.get_dofs(np.asarray(facets)).all(), dtype=np.int64)

    def flux_vector(self, facets: np.ndarray) -> np.ndarray:
        """φ with ``φ·u = ∫_Γ u·n (r) ds`` over ``facets``."""
        return asm(self.forms["flux"], self.facet_basis(facets))

    def flux(self, u: np.ndarray, facets: np.ndarray) -> float:
        """∫_Γ u·n (r) ds over ``facets`` (outward normal)."""
        return float(self.flux_vector(facets) @ u)

    def mean_pressure(self, p: np.ndarray, facets: np.ndarray) -> float:
        """(r-weighted) mean of ``p`` over ``facets``."""
        fb = self.facet_basis(facets, pressure=True)
        ax = self.axisymmetric

        @_functional
        def weighted(w):
            return w["p"] * (w.x[1] if ax else 1.0)

        @_functional
        def weight(w):
            return (w.x[1] if ax else 1.0) + 0.0 * w.x[0]

        return float(weighted.assemble(fb, p=fb.interpolate(p))
                     / weight.assemble(fb))


def _functional(fun):
    from skfem import Functional
    return Functional(fun)


@dataclass
class BoundaryData:
    """Boundary conditions of one solve.

    Attributes
    ----------
    dirichlet : list of (facets, value)
        ``value`` is a constant ``(u_x, u_y)`` or a callable ``g(x) -> (2, n)`` of the DOF
        locations ``x`` (2, n).
    pressure : list of (facets, float)
        Open boundaries with an imposed pressure ``p_b`` (pseudo-traction ``-p_b n``).
    traction : list of (facets, callable)
        Open boundaries with an imposed pseudo-traction vector ``g(x) -> (2, ...)``.
    flux : (facets, float) or None
        Impose ``∫_Γ u·n (r) ds = value`` on ``facets`` (an open boundary whose pressure is
        the constraint's multiplier); do not list these facets under ``pressure``.
    backflow : sequence of facets
        Open boundaries carrying the backflow stabilisation
        (:func:`valvedep.flow.forms.backflow_stabilization`) in Navier–Stokes solves.
    """

    dirichlet: Sequence = ()
    pressure: Sequence = ()
    traction: Sequence = ()
    flux: tuple | None = None
    backflow: Sequence = ()


def solve_steady(space: TaylorHoodSpace, bc: BoundaryData, *, mu: float, rho: float = 0.0,
                 navier_stokes: bool = False, body_force: Callable | None = None,
                 linear_solver: str = "auto", rtol: float = 1e-10, max_iter: int = 25,
                 initial: np.ndarray | None = None):
    """Solve steady Stokes or Navier–Stokes on ``space`` with boundary data ``bc``.

    Parameters
    ----------
    space : TaylorHoodSpace
    bc : BoundaryData
    mu : float
        Dynamic viscosity (in the units of the mesh).
    rho : float
        Density multiplying the convection (ignored for Stokes).
    navier_stokes : bool
        Include convection (Newton's method, Reynolds continuation on failure).
    body_force : callable ``f(x) -> (2, ...)``, optional
    linear_solver : str
        See :func:`valvedep.flow.linsolve.solve_sparse`.
    rtol : float
        Converged when ``‖R_free‖ ≤ rtol ‖F_free‖`` (``F`` the load incl. Dirichlet lifting).
    max_iter : int
        Newton iterations per continuation step.
    initial : array, optional
        Starting iterate (e.g. a previous solution).

    Returns
    -------
    u : (n_u,) float64 ; p : (n_p,) float64 ; extra : float (flux multiplier or nan) ;
    report : SolveReport

    Raises
    ------
    SolverError
        When Newton's method with continuation does not converge (message has the last
        residual) or the linear system is singular.
    """
    t0 = time.perf_counter()
    f = space.forms
    bu, bp = space.basis_u, space.basis_p
    nu, npr = space.n_u, space.n_p
    A = asm(f["viscous"], bu) * mu
    B = asm(f["divergence"], bu, bp)
    has_flux = bc.flux is not None
    n = nu + npr + (1 if has_flux else 0)
    blocks = [[A, B.T], [B, None]]
    if has_flux:
        phi = space.flux_vector(bc.flux[0])
        blocks = [[A, B.T, sp.csr_matrix(phi[:, None])], [B, None, None],
                  [sp.csr_matrix(phi[None, :]), None, None]]
    K = sp.bmat(blocks, format="csr")
    F = np.zeros(n)
    for facets, p_b in bc.pressure:
        F[:nu] += asm(f["pressure"], space.facet_basis(facets), p_b=float(p_b))
    for facets, g in bc.traction:
        fb = space.facet_basis(facets)
        F[:nu] += asm(f["traction"], fb, g=g(fb.global_coordinates()))
    if body_force is not None:
        F[:nu] += asm(f["force"], bu, f=body_force(bu.global_coordinates()))
    if has_flux:
        F[-1] = float(bc.flux[1])
    # Dirichlet data
    x = np.zeros(n) if initial is None else np.array(initial, dtype=float, copy=True)
    fixed = []
    for facets, value in bc.dirichlet:
        dofs = space.velocity_dofs(facets)
        if callable(value):
            vals = np.asarray(value(bu.doflocs[:, dofs]), dtype=float)
            x[dofs] = vals[space.component[dofs], np.arange(len(dofs))]
        else:
            x[dofs] = np.asarray(value, dtype=float)[space.component[dofs]]
        fixed.append(dofs)
    open_bc = bool(bc.pressure) or bool(bc.traction) or has_flux
    if not open_bc:  # pressure is fixed up to a constant: pin the first pressure DOF
        x[nu] = 0.0 if initial is None else x[nu]
        fixed.append(np.array([nu]))
    fixed = np.unique(np.concatenate(fixed)) if fixed else np.zeros(0, np.int64)
    free = np.setdiff1d(np.arange(n), fixed)
    report = SolveReport(linear_solver=linear_solver, n_dofs=n, navier_stokes=navier_stokes)
    F_free_norm = np.linalg.norm((F - K[:, fixed] @ x[fixed])[free])
    ref = F_free_norm if F_free_norm > 0 else 1.0
    report.seconds_assembly += time.perf_counter() - t0

    backflow_bases = [space.facet_basis(fc) for fc in bc.backflow if len(fc)]

    def residual_and_jacobian(x, s, jacobian=True, picard=False):
        ta = time.perf_counter()
        R = K @ x - F
        J = K
        if s > 0.0 and not jacobian:  # residual only: a linear form, no matrix
            wind = bu.interpolate(x[:nu])
            conv = asm(f["convection_residual"], bu, wind=wind)
            for fb in backflow_bases:
                conv += asm(f["backflow"], fb, wind=fb.interpolate(x[:nu])) @ x[:nu]
            R[:nu] += s * rho * conv
        elif s > 0.0:
            wind = bu.interpolate(x[:nu])
            C = asm(f["convection"], bu, wind=wind)
            Jc = (C if picard else C + asm(f["reaction"], bu, wind=wind)) if jacobian else None
            for fb in backflow_bases:
                fw = fb.interpolate(x[:nu])
                S = asm(f["backflow"], fb, wind=fw)
                C = C + S
                if jacobian:
                    Jc = Jc + S + (0 if picard else asm(f["backflow_jacobian"], fb, wind=fw))
            R[:nu] += s * rho * (C @ x[:nu])
            if jacobian:
                J = K + sp.bmat([[s * rho * Jc, None], [None, sp.csr_matrix(
                    (n - nu, n - nu))]], format="csr")
        report.seconds_assembly += time.perf_counter() - ta
        return R, J

    def newton(x, s):
        """Newton iterations at continuation parameter ``s``; returns (x, ok, its, res)."""
        history = []
        for it in range(1, max_iter + 1):
            # Picard (Oseen) steps only when very far (relative residual > PICARD_SWITCH)
            picard = bool(history) and history[-1] > PICARD_SWITCH
            R, J = residual_and_jacobian(x, s, picard=picard)
            Jff = J[free][:, free]
            ts = time.perf_counter()
            try:
                delta = solve_sparse(Jff, -R[free], linear_solver)
            except Exception as exc:  # singular matrix, MKL error
                raise SolverError(f"linear solve failed at Newton iteration {it} "
                                  f"(s = {s:.3g}): {exc}") from exc
            report.seconds_solve += time.perf_counter() - ts
            if not np.all(np.isfinite(delta)):
                return x, False, it, history, float("inf")
            if s == 0.0 and not navier_stokes:
                x = x.copy()
                x[free] += delta
                R, _ = residual_and_jacobian(x, s, jacobian=False)
                res = np.linalg.norm(R[free]) / ref
                history.append(res)
                return x, res <= max(rtol, 1e-8), it, history, res
            # backtracking line search on the residual norm (full step when it decreases)
            res_old = np.linalg.norm(R[free]) / ref
            alpha = 1.0
            for _ in range(LINE_SEARCH_STEPS + 1):
                x_try = x.copy()
                x_try[free] += alpha * delta
                R, _ = residual_and_jacobian(x_try, s, jacobian=False)
                res = np.linalg.norm(R[free]) / ref
                if np.isfinite(res) and res < (1.0 - 1e-4 * alpha) * res_old:
                    break
                alpha *= 0.5
            x = x_try
            history.append(res)
            if not np.isfinite(res) or res > 1e6:
                return x, False, it, history, res
            if res <= rtol:
                return x, True, it, history, res
            if it >= 6 and res > 0.9 * history[-2] and res > 1e3 * rtol:
                return x, False, it, history, res  # stagnating or diverging
        return x, False, max_iter, history, history[-1] if history else float("inf")

    # Stokes solve (s = 0) first: the start of every Navier–Stokes solve
    x, ok, its, hist, res = newton(x, 0.0)
    report.iterations += its
    report.residuals = hist
    if not ok:
        raise SolverError(f"Stokes solve did not reach the tolerance: relative residual "
                          f"{res:.3e} > {rtol:.1e} (singular or ill-posed system?)")
    if navier_stokes and rho > 0.0:
        x_stokes = x
        x1, ok, its, hist, res = newton(x_stokes, 1.0)
        report.iterations += its
        report.continuation.append((1.0, its, res))
        if ok:
            x = x1
        else:  # Reynolds continuation from Stokes
            s_done, ds, x = 0.0, 0.25, x_stokes
            while s_done < 1.0:
                if len(report.continuation) > MAX_CONTINUATION_STEPS:
                    raise SolverError(
                        f"Navier-Stokes Newton iteration did not converge within "
                        f"{MAX_CONTINUATION_STEPS} Reynolds-continuation steps: reached "
                        f"s = {s_done:.4g} of the target Reynolds number, last relative "
                        f"residual {res:.3e} (tolerance {rtol:.1e}); the steady laminar "
                        "problem may not have a solution at this Reynolds number (reduce the "
                        "pressure difference or flow rate, or use Stokes)", residual=float(res),
                        reached=float(s_done))
                s = min(1.0, s_done + ds)
                x1, ok, its, hist, res = newton(x, s)
                report.iterations += its
                report.continuation.append((s, its, res))
                if ok:
                    x, s_done, ds = x1, s, min(2.0 * ds, 0.5)
                else:
                    ds *= 0.5
                    if ds < 1.0 / 256:
                        raise SolverError(
                            f"Navier-Stokes Newton iteration did not converge even with "
                            f"Reynolds continuation: stuck at s = {s_done:.4g} of the target "
                            f"Reynolds number, last relative residual {res:.3e} "
                            f"(tolerance {rtol:.1e}); reduce the pressure difference or flow "
                            "rate, or use Stokes", residual=float(res), reached=float(s_done))
        report.residuals = hist
    report.converged = True
    extra = float(x[-1]) if has_flux else float("nan")
    return x[:nu].copy(), x[nu:nu + npr].copy(), extra, report
