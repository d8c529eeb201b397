"""Unsteady incompressible Navier–Stokes on the Taylor–Hood P2/P1 space: semi-implicit BDF2.

Strong problem (planar; axisymmetric forms carry the weight ``r`` as in
:mod:`valvedep.flow.forms`):

.. math:: \\rho\\,(\\partial_t u + (u\\cdot\\nabla) u) - \\mu \\Delta u + \\nabla p = f,
          \\qquad \\nabla\\cdot u = 0 .

Time scheme: the second-order backward difference formula (BDF2) with the advecting
velocity extrapolated to the new time level, ``u* = 2 uⁿ − uⁿ⁻¹`` (the "BDF2-EXT" or
linearly implicit BDF2 scheme; Karniadakis, Israeli & Orszag, J. Comput. Phys. 97, 1991;
analysed for Navier–Stokes by Baker, Dougalis & Karakashian, Math. Comp. 39, 1982). Each
step solves one linear Oseen saddle-point system

.. math:: \\frac{3\\rho}{2\\Delta t} M u^{n+1} + \\mu A u^{n+1} + \\rho C(u^*) u^{n+1}
          + B^T p^{n+1} = F^{n+1} + \\frac{\\rho}{\\Delta t} M (2u^n - \\tfrac12 u^{n-1}),
          \\qquad B u^{n+1} = 0,

second order in ``Δt`` (the extrapolation error is O(Δt²)), with no Newton iteration. The
first step (and the first after a change of ``Δt``) is backward Euler, whose O(Δt²) local
error keeps the global order two. The mass, viscous and divergence blocks are assembled
once; the convection matrix ``C(u*)`` is assembled every step by a vectorised element loop
(:class:`ConvectionAssembler`) into a sparsity pattern fixed at the start, and the restriction
to the free DOFs reuses precomputed index maps. Open boundaries carry the same backflow
stabilisation as the steady solver (about ``u*``).

Units: those of the mesh. :func:`integrate` works on any :class:`TaylorHoodSpace`;
:mod:`valvedep.flow.stability` applies it to clearance scenes (in units of the gap).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
import scipy.sparse as sp
from skfem import BilinearForm, asm
from skfem.helpers import dot

from ..errors import InputError, SolverError
from .taylor_hood import BoundaryData, TaylorHoodSpace


@BilinearForm
def mass(u, v, w):
    """m(u, v) = ∫_Ω u·v dA."""
    return dot(u, v)


@BilinearForm
def mass_axisymmetric(u, v, w):
    """m(u, v) = ∫_Ω u·v r dA."""
    return dot(u, v) * w.x[1]


def _components(cell_basis) -> list:
    """The local indices of the basis functions of each velocity component (of the cell
    basis, where none vanishes: on a facet the functions of the opposite nodes do)."""
    n_loc = len(cell_basis.basis)
    val = np.array([np.asarray(cell_basis.basis[k][0])[:, :1] for k in range(n_loc)])
    comp = np.argmax(np.abs(val).reshape(n_loc, 2, -1).max(axis=2), axis=1)
    return [np.flatnonzero(comp == c) for c in (0, 1)]


def _scalar_basis(basis, loc: list, gradients: bool = False):
    """(values (k, c, E, q)[, gradients (k, c, d, E, q)], ``loc``) of a vector P2 basis (cell
    or facet) whose component ``c`` is carried by the local functions ``loc[c]``
    (:func:`_components`), checked to be a scalar basis times the unit vectors."""
    n_loc = len(basis.basis)
    val = np.array([np.asarray(basis.basis[k][0]) for k in range(n_loc)])
    if len(loc[0]) != len(loc[1]) or not np.allclose(val[loc[0], 0], val[loc[1], 1]) \
            or np.any(val[loc[0], 1]) or np.any(val[loc[1], 0]):
        raise SolverError("velocity basis is not a scalar basis times unit vectors")
    if not gradients:
        return val, loc
    return val, np.array([basis.basis[k][0].grad for k in range(n_loc)]), loc


def _block_pattern(element_dofs: np.ndarray, loc: list) -> tuple[np.ndarray, np.ndarray]:
    """Global (rows, cols) of the element matrices of a scalar form applied to each velocity
    component: for component c, the (s, s, E) block of the DOFs ``element_dofs[loc[c]]``."""
    ns = len(loc[0])
    rows, cols = [], []
    for c in (0, 1):
        d = element_dofs[loc[c]]                          # (s, E)
        rows.append(np.broadcast_to(d[:, None, :], (ns, ns, d.shape[1])).ravel())
        cols.append(np.broadcast_to(d[None, :, :], (ns, ns, d.shape[1])).ravel())
    return np.concatenate(rows).astype(np.int64), np.concatenate(cols).astype(np.int64)


class BackflowAssembler:
    """Assemble the backflow term ``S(β)_{ij} = −∫_Γ (β·n)₋ φ_j·φ_i (r) ds`` of open
    boundaries (:func:`valvedep.flow.forms.backflow_stabilization`) into a fixed pattern,
    from facet basis values precomputed once (as :class:`ConvectionAssembler`: the same
    scalar matrix in both velocity components).
    """

    def __init__(self, space: TaylorHoodSpace, facets: np.ndarray) -> None:
        fb = space.facet_basis(facets)
        val, loc = _scalar_basis(fb, _components(space.basis_u))
        self._val = val                                   # (k, c, F, q)
        self._phi = np.ascontiguousarray(val[loc[0], 0])  # (s, F, q)
        weight = fb.dx * (np.asarray(fb.global_coordinates())[1] if space.axisymmetric else 1.0)
        self._phi_w = self._phi * weight[None]
        self._normal = np.asarray(fb.normals)             # (2, F, q)
        self._dofs = fb.element_dofs                      # (k, F)
        self.rows, self.cols = _block_pattern(fb.element_dofs, loc)

    def values(self, u: np.ndarray) -> np.ndarray:
        """Entries of ``S(u)`` in the order of :attr:`rows`, :attr:`cols`."""
        beta = np.einsum("ke,kceq->ceq", u[self._dofs], self._val, optimize=True)
        inflow = -np.minimum(np.einsum("ceq,ceq->eq", beta, self._normal), 0.0)
        local = np.einsum("ieq,jeq->ije", self._phi_w, self._phi * inflow[None], optimize=True)
        return np.concatenate([local.ravel(), local.ravel()])


class ConvectionAssembler:
    """Assemble ``C(β)_{ij} = ∫_Ω ((β·∇)φ_j)·φ_i (r) dA`` into a fixed sparsity pattern;
    with ``skew`` (Temam's form) ``+ ½ ∫_Ω (∇·β) φ_j·φ_i (r) dA``.

    The added term vanishes for a divergence-free β, so both forms are consistent with the
    same equations and natural boundary conditions; but the Taylor–Hood velocity is only
    weakly divergence-free, and where the mesh does not resolve the flow (a jet entering a
    coarse chamber) the plain form's ``uᵀC(β)u`` feeds spurious kinetic energy in. With the
    skew form ``uᵀC(β)u = ½∫_Γ (β·n)|u|² (r) ds`` (exactly on straight-sided elements; to
    quadrature accuracy on curved axisymmetric ones): nothing inside the domain, and
    on open boundaries the backflow term bounds it (``_skew_check`` in the tests).

    The vector P2 basis is a scalar P2 basis times the unit vectors, so ``C`` is the same
    scalar matrix in both velocity components; the element matrices are one ``einsum`` over
    precomputed basis values, gradients and quadrature weights of ``space.basis_u``.

    Attributes
    ----------
    rows, cols : (nnz_coo,) int64
        Global row and column of every element-matrix entry (the COO pattern).
    """

    def __init__(self, space: TaylorHoodSpace, skew: bool = False) -> None:
        bu = space.basis_u
        self.skew = bool(skew)
        val, grd, loc = _scalar_basis(bu, _components(bu), gradients=True)
        self._val = val                                   # for interpolating the wind
        self._phi = np.ascontiguousarray(val[loc[0], 0])  # (s, E, q)
        self._dphi = np.ascontiguousarray(grd[loc[0], 0])  # (s, d, E, q)
        weight = bu.dx * (np.asarray(bu.global_coordinates())[1] if space.axisymmetric else 1.0)
        self._phi_w = self._phi * weight[None]
        # ∇·φ_k of every vector basis function at the quadrature points, (k, E, q); the
        # axisymmetric divergence adds φ_r / r (the weight r is in _phi_w)
        self._div = grd[:, 0, 0] + grd[:, 1, 1]
        if space.axisymmetric:
            self._div = self._div + val[:, 1] / np.asarray(bu.global_coordinates())[1][None]
        self._dofs = bu.element_dofs                     # (k, E)
        self.rows, self.cols = _block_pattern(bu.element_dofs, loc)

    def wind(self, u: np.ndarray) -> np.ndarray:
        """The velocity ``u`` at the quadrature points, (2, E, q)."""
        return np.einsum("ke,kceq->ceq", u[self._dofs], self._val, optimize=True)

    def values(self, u: np.ndarray) -> np.ndarray:
        """Entries of ``C(u)`` in the order of :attr:`rows`, :attr:`cols`."""
        beta = self.wind(u)
        adv = np.einsum("ceq,jceq->jeq", beta, self._dphi, optimize=True)  # β·∇φ_j
        if self.skew:
            div = np.einsum("ke,keq->eq", u[self._dofs], self._div, optimize=True)
            adv = adv + (0.5 * div)[None] * self._phi
        local = np.einsum("ieq,jeq->ije", self._phi_w, adv, optimize=True)
        return np.concatenate([local.ravel(), local.ravel()])


class _Pattern:
    """One sparsity pattern for every matrix of the step, and its free/fixed restrictions."""

    def __init__(self, n: int, mats: list, extra_rc: tuple, free: np.ndarray,
                 fixed: np.ndarray) -> None:
        keys = [np.asarray(extra_rc[0]) * n + np.asarray(extra_rc[1])]
        for m in mats:
            c = m.tocoo()
            keys.append(c.row.astype(np.int64) * n + c.col)
        self.keys = np.unique(np.concatenate(keys))
        rows, cols = np.divmod(self.keys, n)
        self.n = int(n)
        self.nnz = len(self.keys)
        # data = position + 1 so that no entry is an explicit zero that slicing might drop
        P = sp.csr_matrix((np.arange(1, self.nnz + 1, dtype=float), (rows, cols)),
                          shape=(n, n))
        P.sort_indices()
        self._ff = P[free][:, free]
        self._fx = P[free][:, fixed]
        self.ff_index = self._ff.data.astype(np.int64) - 1
        self.fx_index = self._fx.data.astype(np.int64) - 1
        self.full_index = P.data.astype(np.int64) - 1
        self._full = P

    def positions(self, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        """Position in the pattern of each (row, col)."""
        return np.searchsorted(self.keys, np.asarray(rows, np.int64) * self.n + cols)

    def data(self, mat) -> np.ndarray:
        """``mat``'s entries laid out on the pattern."""
        c = sp.coo_matrix(mat)
        return np.bincount(self.positions(c.row, c.col), weights=c.data, minlength=self.nnz)

    def restricted(self, data: np.ndarray):
        """(J_ff, J_f,fixed) as CSR matrices for the pattern data ``data``."""
        ff = sp.csr_matrix((data[self.ff_index], self._ff.indices, self._ff.indptr),
                           shape=self._ff.shape)
        fx = sp.csr_matrix((data[self.fx_index], self._fx.indices, self._fx.indptr),
                           shape=self._fx.shape)
        return ff, fx

    def full(self, data: np.ndarray):
        """The full (n, n) CSR matrix of ``data``."""
        P = self._full
        return sp.csr_matrix((data[self.full_index], P.indices, P.indptr), shape=P.shape)


class LaggedFactorization:
    """Solve the step's Oseen systems with a factorisation kept over several steps.

    The system matrix changes from step to step only through the convection about the
    extrapolated velocity, so the LU factors of an earlier step's matrix are an excellent
    preconditioner: each solve is right-preconditioned GMRES
    (:func:`~valvedep.flow.linsolve.gmres`) from the previous solution to a relative residual
    of ``rtol``; when it needs more than ``max_iterations`` iterations the current matrix is
    factorised afresh (and solved directly, with one step of iterative refinement); after
    a failed GMRES the next ``min(2^k, backoff)`` solves (k failures in a row) are direct
    without trying it (``backoff`` 0: always try). With ``max_iterations = 0`` every step
    is factorised.

    Factorisation (``linear_solver="auto"``): PARDISO where pypardiso is installed, called
    by its phases (:class:`~valvedep.flow.linsolve.Factorization`: the analysis once for
    the step's fixed pattern, a numerical factorisation when needed, solves without MKL's
    own refinement), with ``max_iterations`` 2 and ``backoff`` 16: its factorisation of
    these systems is about 5 times faster than SuperLU's and fills half as much, so more
    than two preconditioned iterations cost more than factorising again; a flow near a
    steady state keeps its factors (its GMRES converges at once), a flow moving fast
    factorises every step. Elsewhere SuperLU (``scipy.sparse.linalg.splu``, COLAMD) with
    ``max_iterations`` 12 and no backoff (``python benchmarks/transient_solver.py``
    measures both).
    """

    def __init__(self, linear_solver: str = "auto", max_iterations: int | None = None,
                 rtol: float = 1e-10, backoff: int | None = None) -> None:
        self.linear_solver = linear_solver
        pardiso = self.method() == "pardiso"
        if max_iterations is None:
            max_iterations = 2 if pardiso else 12
        if backoff is None:
            backoff = 16 if pardiso else 0
        self.max_iterations, self.backoff = int(max_iterations), int(backoff)
        self.rtol = float(rtol)
        self._pardiso = None
        self.reset()

    def _factor(self, A) -> None:
        from . import linsolve
        method = self.method()
        if method == "pardiso":
            A = sp.csr_matrix(A)
            if self._pardiso is None or self._pardiso.n != A.shape[0]:
                # the pattern is the step's, fixed: PARDISO's analysis once, then phase 22
                self._pardiso = linsolve.Factorization(A.indptr, A.indices, "pardiso",
                                                       refinement=0)
            self._pardiso.factor(A.data)
            self._solve = self._pardiso.solve
        else:
            import scipy.sparse.linalg as spla
            lu = spla.splu(sp.csc_matrix(A))
            self._solve = lu.solve
        self.factorisations += 1

    def method(self) -> str:
        """The factorisation used: ``"pardiso"`` or ``"superlu"``."""
        from . import linsolve
        if self.linear_solver in ("auto", "pardiso") and linsolve.pardiso_module() is not None:
            return "pardiso"
        return "superlu"

    def reset(self) -> None:
        """Forget the factors, the last solution and the counts (a new integration)."""
        self.factorisations = self.iterations = 0
        self._solve, self._x = None, None
        self._fails = self._skip = 0

    def solve(self, A, b: np.ndarray) -> np.ndarray:
        """``A⁻¹ b`` (to ``rtol`` when iterating)."""
        from .linsolve import gmres
        if self._skip > 0:
            self._skip -= 1                   # GMRES failed just before: factorise directly
        elif self._solve is not None and self.max_iterations > 0 and self._x is not None \
                and len(self._x) == len(b):
            x, count, converged = gmres(A, b, self._x, self._solve, self.rtol,
                                        self.max_iterations)
            self.iterations += count
            if converged and np.all(np.isfinite(x)):
                self._x, self._fails = x, 0
                return x
            self._fails += 1
            self._skip = min(2 ** self._fails, self.backoff) if self.backoff else 0
        self._factor(A)
        x = self._solve(b)
        # one step of iterative refinement keeps the direct solve at the GMRES tolerance
        x = x + self._solve(b - A @ x)
        self._x = x
        return x


@dataclass
class SnapshotStore:
    """Velocity and pressure coefficients at stored times, interpolated linearly in time.

    Attributes
    ----------
    times : (n,) float64
        Increasing snapshot times (units of the solve).
    velocity : (n, n_u) float64
        P2 velocity coefficients (numbering of ``space.basis_u``).
    pressure : (n, n_p) float64
        P1 pressure coefficients.
    period : float or None
        When set, :meth:`velocity_at` wraps ``t`` into
        ``[times[-1] - period, times[-1]]`` (a periodic flow stored over at least a period).
    """

    times: np.ndarray = field(default_factory=lambda: np.zeros(0))
    velocity: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    pressure: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    period: float | None = None

    @classmethod
    def from_lists(cls, times, velocity, pressure, period=None) -> "SnapshotStore":
        if not times:
            return cls(period=period)
        return cls(np.asarray(times, float), np.array(velocity), np.array(pressure), period)

    def __len__(self) -> int:
        return len(self.times)

    def _weights(self, t: float) -> tuple[int, float]:
        ts = self.times
        if len(ts) == 0:
            raise InputError("the snapshot store is empty")
        if self.period is not None:
            if self.period <= 0 or ts[-1] - ts[0] < self.period * (1 - 1e-9):
                raise InputError(f"snapshots span {ts[-1] - ts[0]:.4g}, less than the period "
                                 f"{self.period:.4g}: cannot wrap in time")
            t = ts[-1] - np.mod(ts[-1] - t, self.period)
        if not ts[0] - 1e-12 * abs(ts[0]) <= t <= ts[-1] + 1e-12 * abs(ts[-1]):
            raise InputError(f"t = {t:.6g} is outside the stored snapshots "
                             f"[{ts[0]:.6g}, {ts[-1]:.6g}]")
        if len(ts) == 1:
            return 0, 0.0
        i = int(np.clip(np.searchsorted(ts, t, side="right") - 1, 0, len(ts) - 2))
        return i, float((t - ts[i]) / (ts[i + 1] - ts[i]))

    def velocity_at(self, t: float) -> np.ndarray:
        """Velocity coefficients at time ``t``: linear interpolation between the two
        snapshots around ``t`` (exact at snapshot times)."""
        i, s = self._weights(t)
        if s == 0.0:
            return self.velocity[i].copy()
        return (1.0 - s) * self.velocity[i] + s * self.velocity[i + 1]

    def pressure_at(self, t: float) -> np.ndarray:
        """Pressure coefficients at time ``t`` (linear in time, as :meth:`velocity_at`)."""
        i, s = self._weights(t)
        if s == 0.0:
            return self.pressure[i].copy()
        return (1.0 - s) * self.pressure[i] + s * self.pressure[i + 1]


@dataclass
class StepState:
    """What a monitor sees after a step.

    Attributes
    ----------
    t : float ; u : (n_u,) ; p : (n_p,) ; extra : float (flux multiplier or nan)
    reaction : (n_u,) float64
        Momentum residual of the discrete equations, ``J x − b`` in the velocity rows:
        zero on free DOFs, minus the force the fluid exerts on the walls at Dirichlet DOFs
        (the consistent, "volume" form of the wall force, time derivative included).
    """

    t: float
    u: np.ndarray
    p: np.ndarray
    extra: float
    reaction: np.ndarray


@dataclass
class TransientResult:
    """A time integration.

    Attributes
    ----------
    times : (n_steps,) float64
        Time after each step.
    monitors : dict of name -> (n_steps, ...) float64
    snapshots : SnapshotStore
    u, p : final coefficients ; u_previous : coefficients one step earlier ; extra : float
    steps : int ; seconds, seconds_assembly, seconds_solve : float ; n_dofs : int
    """

    times: np.ndarray
    monitors: dict
    snapshots: SnapshotStore
    u: np.ndarray
    p: np.ndarray
    u_previous: np.ndarray
    extra: float
    steps: int
    seconds: float
    seconds_assembly: float
    seconds_solve: float
    n_dofs: int
    dt: float


def _dirichlet_values(space: TaylorHoodSpace, dirichlet) -> tuple[np.ndarray, np.ndarray]:
    """DOFs and values of the Dirichlet data (same conventions as ``solve_steady``)."""
    bu = space.basis_u
    dofs_all, vals_all = [], []
    for facets, value in dirichlet:
        dofs = space.velocity_dofs(facets)
        if callable(value):
            vals = np.asarray(value(bu.doflocs[:, dofs]), dtype=float)
            vals = vals[space.component[dofs], np.arange(len(dofs))]
        else:
            vals = np.asarray(value, dtype=float)[space.component[dofs]]
        dofs_all.append(dofs)
        vals_all.append(vals)
    if not dofs_all:
        return np.zeros(0, np.int64), np.zeros(0)
    return np.concatenate(dofs_all), np.concatenate(vals_all)


class TransientSolver:
    """The semi-implicit BDF2 integrator of one problem (space, boundary facets, μ, ρ).

    Parameters
    ----------
    space : TaylorHoodSpace
    bc : BoundaryData or callable ``t -> BoundaryData``
        Boundary data; a callable gives time-dependent values on the same facets (its
        value at ``t0`` fixes the facets).
    mu, rho : float
        Viscosity and density in the units of the mesh (``rho > 0``).
    body_force : callable ``f(x, t) -> (2, ...)``, optional
    linear_solver : str
        See :func:`valvedep.flow.linsolve.solve_sparse`.
    t0 : float
        Time at which ``bc`` is first evaluated.
    lagged_iterations : int, optional
        GMRES iterations preconditioned by an earlier step's factorisation before the
        matrix is factorised again (:class:`LaggedFactorization`; 0: factorise every step;
        None: the factorisation's default, 2 with PARDISO and 12 with SuperLU).
    convection : {"convective", "skew"}
        Form of the convection term (:class:`ConvectionAssembler`). ``"convective"``
        (default) is the steady solver's form, so a steady solution is a fixed point of the
        scheme to round-off; ``"skew"`` is energy-stable at any step but, on the meshes
        measured, less accurate: it misses DFG 2D-2 (docs/unsteady-flow.md).
    grad_div : float
        Grad-div penalty ``γ μ ∫(∇·u)(∇·v)`` added to the viscous block, ``γ`` in
        viscosities (0: none). It vanishes on divergence-free fields and damps the pointwise
        divergence of the Taylor–Hood velocity, which the convective form turns into
        spurious energy (Olshanskii & Reusken 2004; docs/unsteady-flow.md).
    """

    CONVECTION_FORMS = ("skew", "convective")

    def __init__(self, space: TaylorHoodSpace, bc, *, mu: float, rho: float,
                 body_force: Callable | None = None, linear_solver: str = "auto",
                 t0: float = 0.0, lagged_iterations: int | None = None,
                 convection: str = "convective", grad_div: float = 0.0) -> None:
        if convection not in self.CONVECTION_FORMS:
            raise InputError(f"convection must be one of {self.CONVECTION_FORMS}, "
                             f"got {convection!r}")
        if not (np.isfinite(grad_div) and grad_div >= 0):
            raise InputError(f"grad_div must be finite and >= 0, got {grad_div!r}")
        if not (np.isfinite(rho) and rho > 0 and np.isfinite(mu) and mu > 0):
            raise InputError(f"unsteady flow needs rho > 0 and mu > 0, got rho={rho!r}, "
                             f"mu={mu!r}")
        t_build = time.perf_counter()
        self.space, self.mu, self.rho = space, float(mu), float(rho)
        self.bc_of = bc if callable(bc) else (lambda t, _bc=bc: _bc)
        self.time_dependent = callable(bc) or body_force is not None
        self.body_force = body_force
        self.linear_solver = linear_solver
        self.linear = LaggedFactorization(linear_solver, max_iterations=lagged_iterations)
        b0 = self.bc_of(t0)
        f, bu, bp = space.forms, space.basis_u, space.basis_p
        nu, npr = space.n_u, space.n_p
        self.has_flux = b0.flux is not None
        n = nu + npr + (1 if self.has_flux else 0)
        self.n = int(n)
        A = asm(f["viscous"], bu) * self.mu
        if grad_div:
            A = A + asm(f["grad_div"], bu) * (float(grad_div) * self.mu)
        B = asm(f["divergence"], bu, bp)
        blocks = [[A, B.T], [B, None]]
        if self.has_flux:
            phi = space.flux_vector(b0.flux[0])
            blocks = [[A, B.T, sp.csr_matrix(phi[:, None])], [B, None, None],
                      [sp.csr_matrix(phi[None, :]), None, None]]
        K = sp.bmat(blocks, format="csr")
        M = asm(mass_axisymmetric if space.axisymmetric else mass, bu)
        self.M = M
        Mfull = sp.bmat([[M, None], [None, sp.csr_matrix((n - nu, n - nu))]], format="csr")
        self.conv = ConvectionAssembler(space, skew=convection == "skew")
        dofs, _ = _dirichlet_values(space, b0.dirichlet)
        fixed = [dofs]
        open_bc = bool(b0.pressure) or bool(b0.traction) or self.has_flux
        self.pin_pressure = not open_bc
        if self.pin_pressure:
            fixed.append(np.array([nu]))
        self.fixed = np.unique(np.concatenate(fixed)).astype(np.int64)
        self.free = np.setdiff1d(np.arange(n), self.fixed)
        # the convection and the backflow terms, all about the step's wind: one assembly
        self.wind_terms = [self.conv] + [BackflowAssembler(space, fc) for fc in b0.backflow
                                         if len(fc)]
        wind_rc = (np.concatenate([a.rows for a in self.wind_terms]),
                   np.concatenate([a.cols for a in self.wind_terms]))
        self.pattern = _Pattern(n, [K, Mfull], wind_rc, self.free, self.fixed)
        self.K_data = self.pattern.data(K)
        self.M_data = self.pattern.data(Mfull)
        self.wind_pos = self.pattern.positions(*wind_rc)
        self._F_static = None
        self._F_static = None if self.time_dependent else self._load(t0)
        self.seconds_setup = time.perf_counter() - t_build

    def _load(self, t: float) -> np.ndarray:
        """Load vector F(t): boundary pressures, tractions, body force, imposed flux."""
        if self._F_static is not None:
            return self._F_static
        space, f, bu = self.space, self.space.forms, self.space.basis_u
        b = self.bc_of(t)
        F = np.zeros(self.n)
        for facets, p_b in b.pressure:
            F[:space.n_u] += asm(f["pressure"], space.facet_basis(facets), p_b=float(p_b))
        for facets, g in b.traction:
            fb = space.facet_basis(facets)
            F[:space.n_u] += asm(f["traction"], fb, g=g(fb.global_coordinates()))
        if self.body_force is not None:
            F[:space.n_u] += asm(f["force"], bu, f=self.body_force(bu.global_coordinates(), t))
        if self.has_flux:
            F[-1] = float(b.flux[1])
        return F

    def _fixed_values(self, t: float) -> np.ndarray:
        dofs, vals = _dirichlet_values(self.space, self.bc_of(t).dirichlet)
        x = np.zeros(self.n)
        x[dofs] = vals
        return x[self.fixed]

    def _convection_data(self, wind: np.ndarray) -> np.ndarray:
        """The convection and backflow matrices about ``wind``, on the pattern."""
        values = np.concatenate([a.values(wind) for a in self.wind_terms])
        return np.bincount(self.wind_pos, weights=values, minlength=self.pattern.nnz)

    def step(self, u_n: np.ndarray, u_nm1: np.ndarray | None, t_new: float, dt: float,
             timing: dict) -> tuple[np.ndarray, np.ndarray]:
        """One step to ``t_new``: BDF2 when ``u_nm1`` is given, else backward Euler.

        Returns the new unknown vector ``x`` (velocity, pressure[, multiplier]) and the
        momentum residual ``(J x − b)[:n_u]``.
        """
        ta = time.perf_counter()
        nu, rho = self.space.n_u, self.rho
        if u_nm1 is None:
            a0, wind, hist = rho / dt, u_n, (rho / dt) * u_n
        else:
            a0, wind = 1.5 * rho / dt, 2.0 * u_n - u_nm1
            hist = (rho / dt) * (2.0 * u_n - 0.5 * u_nm1)
        data = self.K_data + a0 * self.M_data + rho * self._convection_data(wind)
        Jff, Jfx = self.pattern.restricted(data)
        rhs = self._load(t_new).copy()
        rhs[:nu] += self.M @ hist
        x_fixed = self._fixed_values(t_new)
        b = rhs[self.free] - Jfx @ x_fixed
        timing["assembly"] += time.perf_counter() - ta
        ts = time.perf_counter()
        try:
            sol = self.linear.solve(Jff, b)
        except Exception as exc:  # singular matrix, MKL error
            raise SolverError(f"linear solve failed at t = {t_new:.6g}: {exc}") from exc
        timing["solve"] += time.perf_counter() - ts
        if not np.all(np.isfinite(sol)):
            raise SolverError(f"the time integration blew up at t = {t_new:.6g} "
                              f"(dt = {dt:.3g}): non-finite solution")
        x = np.zeros(self.n)
        x[self.free] = sol
        x[self.fixed] = x_fixed
        reaction = (self.pattern.full(data) @ x - rhs)[:nu]
        return x, reaction

    def run(self, u0: np.ndarray, *, dt: float, t_end: float, t0: float = 0.0,
            u_previous: np.ndarray | None = None, monitors: dict | None = None,
            snapshot_every: int = 0, snapshot_start: float | None = None,
            callback: Callable | None = None) -> TransientResult:
        """Integrate from ``u0`` at ``t0`` to ``t_end`` with step ``dt``.

        Parameters
        ----------
        u0 : (n_u,) float64
            Initial velocity, e.g. a steady solution; need not be discretely divergence
            free (the first step projects it).
        dt, t_end, t0 : float
            ``round((t_end − t0) / dt)`` steps of equal length.
        u_previous : (n_u,) float64, optional
            Velocity at ``t0 − dt``: continue with BDF2 (else the first step is backward
            Euler).
        monitors : dict of name -> callable(StepState) -> float or array, optional
            Evaluated after every step.
        snapshot_every : int
            Store (t, u, p) every so many steps (0: none) from ``snapshot_start`` on.
        callback : callable(StepState) -> bool, optional
            Called after every step; returning True stops the integration.

        Returns
        -------
        TransientResult
        """
        if not (np.isfinite(dt) and dt > 0 and np.isfinite(t_end) and t_end > t0):
            raise InputError(f"need dt > 0 and t_end > t0, got dt={dt!r}, t0={t0!r}, "
                             f"t_end={t_end!r}")
        t_start = time.perf_counter()
        nu, npr = self.space.n_u, self.space.n_p
        n_steps = max(1, int(round((t_end - t0) / dt)))
        dt = (t_end - t0) / n_steps
        monitors = monitors or {}
        timing = {"assembly": 0.0, "solve": 0.0}
        u_n = np.array(u0, dtype=float, copy=True)
        u_nm1 = None if u_previous is None else np.array(u_previous, dtype=float)
        times, values = [], {k: [] for k in monitors}
        snaps_t, snaps_u, snaps_p = [], [], []
        first = t0 if snapshot_start is None else snapshot_start
        x = np.zeros(self.n)
        for k in range(1, n_steps + 1):
            t = t0 + k * dt
            x, reaction = self.step(u_n, u_nm1, t, dt, timing)
            u_nm1, u_n = u_n, x[:nu].copy()
            state = StepState(t, u_n, x[nu:nu + npr], float(x[-1]) if self.has_flux
                              else float("nan"), reaction)
            times.append(t)
            for name, fun in monitors.items():
                values[name].append(np.asarray(fun(state), dtype=float))
            if snapshot_every and k % snapshot_every == 0 and t >= first - 1e-12 * abs(t):
                snaps_t.append(t)
                snaps_u.append(u_n.copy())
                snaps_p.append(x[nu:nu + npr].copy())
            if callback is not None and callback(state):
                break
        return TransientResult(
            times=np.array(times), monitors={k: np.array(v) for k, v in values.items()},
            snapshots=SnapshotStore.from_lists(snaps_t, snaps_u, snaps_p), u=u_n,
            p=x[nu:nu + npr].copy(), u_previous=u_nm1,
            extra=float(x[-1]) if self.has_flux else float("nan"), steps=len(times),
            seconds=time.perf_counter() - t_start, seconds_assembly=timing["assembly"],
            seconds_solve=timing["solve"], n_dofs=self.n, dt=dt)


def integrate(space: TaylorHoodSpace, bc, u0: np.ndarray, *, mu: float, rho: float,
              dt: float, t_end: float, t0: float = 0.0, body_force: Callable | None = None,
              linear_solver: str = "auto", **run_options) -> TransientResult:
    """Integrate the unsteady Navier–Stokes equations from ``u0`` (one call).

    A :class:`TransientSolver` built for ``space``/``bc`` and run once; see
    :meth:`TransientSolver.run` for ``run_options`` (monitors, snapshots, ``u_previous``).
    """
    solver = TransientSolver(space, bc, mu=mu, rho=rho, body_force=body_force,
                             linear_solver=linear_solver, t0=t0)
    return solver.run(u0, dt=dt, t_end=t_end, t0=t0, **run_options)
