"""The sparse direct solver of the Taylor–Hood systems, chosen deliberately.

Choice (measured in ``benchmarks/flow.py``, 2-core machine): Intel MKL PARDISO through
``pypardiso`` (parallel supernodal LU, METIS nested-dissection ordering, weighted matching
and scaling, which handle the zero pressure block) — a dependency on x86_64. At 149 k DOFs
it solves the DFG Stokes system 3.1–4.3x faster than ``scipy.sparse.linalg.spsolve``
(three runs on a loaded 2-core machine) with the same solution to 8e-14; below ~30 k DOFs its fixed per-call cost makes it no faster, which
does not matter there. Without pypardiso (other platforms) ``auto`` falls back to SciPy's
SuperLU with its default COLAMD ordering (``spsolve``): we measured SuperLU with the
``MMD_AT_PLUS_A`` ordering in symmetric mode, which is often advised for saddle-point
matrices, and it was 5–170x *slower* here, so the fallback stays the default.
"""

from __future__ import annotations

import copy
import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

_UNLOADED = object()
#: The pypardiso module once :func:`pardiso_module` imported it (None: not available here).
_pypardiso = _UNLOADED


def pardiso_module():
    """pypardiso, imported on first use, or None where it is not available.

    Importing it searches the Python prefix for the MKL library (1.5 s measured here): a
    run whose flow comes from the cache, and every worker process, need no linear solver
    and should not pay for it at start-up.
    """
    global _pypardiso
    if _pypardiso is _UNLOADED:
        try:  # pragma: no cover - availability depends on the platform
            import pypardiso as module
        except Exception:  # ImportError, or MKL failing to load
            module = None
        _pypardiso = module
    return _pypardiso

METHODS = ("auto", "pardiso", "superlu", "spsolve")

_PARDISO = []


#: PARDISO's conditional numerical reproducibility (CNR) mode, iparm(34) > 0: the parallel
#: factorisation with this fixed number of threads gives the same bits on every run. Without
#: it, 1–4 of 9 repeated solves of one 21 k- or 38 k-DOF Taylor–Hood system differed in the
#: last bits of some coefficients (and the body-forced flows of two-way runs with them); with
#: it, 0 of 9, for 0–12 % more solve time. (MKL's manual says CNR needs the serial METIS
#: ordering, iparm(2) = 2; the parallel one, iparm(2) = 3, that MKL picks here measured
#: reproducible too and is 35 % faster, and ``tests/flow/test_exact.py`` checks ten repeats.)
PARDISO_CNR_THREADS = 2


def new_pardiso_handle():
    """A PARDISO handle (general real matrix) in CNR mode (:data:`PARDISO_CNR_THREADS`).
    Creating one searches for the MKL library (~1 s): keep it."""
    solver = pardiso_module().PyPardisoSolver(mtype=11)
    # MKL fills iparm with its defaults on the first call (iparm(1) = 0), overwriting
    # iparm(34): make that call on a 2 x 2 system, then switch CNR on
    solver.solve(sp.csr_matrix(np.array([[2.0, 1.0], [1.0, 3.0]])), np.ones(2))
    solver.free_memory(everything=False)
    solver.set_iparm(34, PARDISO_CNR_THREADS)
    return solver


def _pardiso_solver():
    """One PARDISO handle per process (:func:`new_pardiso_handle`)."""
    if not _PARDISO:
        _PARDISO.append(new_pardiso_handle())
    return _PARDISO[0]


def norm2(v: np.ndarray) -> float:
    """Euclidean norm of a vector, summed by NumPy instead of BLAS.

    After a PARDISO call, MKL's OpenMP threads spin-wait for a while (Intel OpenMP's default
    block time) and the first BLAS call of NumPy's own library (OpenBLAS) then competes
    with them for the cores: measured on the default case's 21 k-vector on the 2-core
    machine, ``np.linalg.norm`` right after a factorisation took 13-38 ms, this function
    0.1 ms (``python benchmarks/flow.py``; the Newton iteration takes a few norms per step).
    """
    v = np.asarray(v, dtype=np.float64)
    return float(np.sqrt(np.sum(v * v)))


def dot(a: np.ndarray, b: np.ndarray) -> float:
    """``a · b`` summed by NumPy instead of BLAS (see :func:`norm2`)."""
    return float(np.sum(np.asarray(a, dtype=np.float64) * np.asarray(b, dtype=np.float64)))


def gmres(A, b: np.ndarray, x0: np.ndarray, precondition, rtol: float,
          max_iterations: int) -> tuple[np.ndarray, int, bool]:
    """Right-preconditioned GMRES, one cycle of at most ``max_iterations`` iterations, with
    the vector work summed by NumPy instead of BLAS (:func:`norm2`, :func:`dot`): the
    preconditioner here is a PARDISO solve, after which every BLAS call of NumPy's OpenBLAS
    competes with MKL's spinning threads for the cores (five 34 k-DOF unsteady steps took
    1.7-2.7x longer with SciPy's ``gmres``, whose Arnoldi loop is BLAS).

    Minimises the true residual ‖b − A x‖ over x0 + M K_k(A M, r0) (Saad & Schultz 1986;
    modified Gram–Schmidt, Givens rotations); stops when it is at most ``rtol ‖b‖``.
    Returns (x, iterations, converged).
    """
    r = b - A @ x0
    beta = norm2(r)
    target = rtol * norm2(b)
    if beta <= target:
        return x0, 0, True
    m = max(int(max_iterations), 1)
    V = np.empty((m + 1, len(b)))
    Z = np.empty((m, len(b)))
    Hm = np.zeros((m + 1, m))
    cs, sn = np.zeros(m), np.zeros(m)
    g = np.zeros(m + 1)
    g[0] = beta
    V[0] = r / beta
    k = 0
    while k < m:
        Z[k] = precondition(V[k])
        w = A @ Z[k]
        for i in range(k + 1):
            Hm[i, k] = dot(w, V[i])
            w -= Hm[i, k] * V[i]
        h_next = norm2(w)
        if h_next > 0.0:
            V[k + 1] = w / h_next
        Hm[k + 1, k] = h_next
        for i in range(k):                       # the earlier rotations on the new column
            a, c = Hm[i, k], Hm[i + 1, k]
            Hm[i, k], Hm[i + 1, k] = cs[i] * a + sn[i] * c, -sn[i] * a + cs[i] * c
        den = float(np.hypot(Hm[k, k], Hm[k + 1, k]))
        cs[k], sn[k] = (Hm[k, k] / den, Hm[k + 1, k] / den) if den > 0 else (1.0, 0.0)
        Hm[k, k], Hm[k + 1, k] = den, 0.0
        g[k + 1] = -sn[k] * g[k]
        g[k] = cs[k] * g[k]
        k += 1
        if abs(g[k]) <= target or h_next == 0.0:   # converged, or the space is invariant
            break
    y = np.zeros(k)
    for i in range(k - 1, -1, -1):               # back substitution (k is small)
        y[i] = (g[i] - sum(Hm[i, j] * y[j] for j in range(i + 1, k))) / Hm[i, i]
    x = x0.copy()
    for i in range(k):
        x += y[i] * Z[i]
    return x, k, bool(abs(g[k]) <= target)


def available_methods() -> tuple[str, ...]:
    """Methods usable here (``pardiso`` only when pypardiso imports)."""
    return tuple(m for m in METHODS if m != "pardiso" or pardiso_module() is not None)


def default_method() -> str:
    """``pardiso`` when available, else ``spsolve`` (SuperLU, COLAMD)."""
    return "pardiso" if pardiso_module() is not None else "spsolve"


def solve_sparse(A: sp.spmatrix, b: np.ndarray, method: str = "auto") -> np.ndarray:
    """Solve ``A x = b`` for a sparse square ``A`` (general, indefinite allowed).

    Parameters
    ----------
    A : (n, n) sparse matrix
    b : (n,) float64
    method : {"auto", "pardiso", "superlu", "spsolve"}
        ``auto`` is :func:`default_method`; ``spsolve`` is SciPy's default (the reference);
        ``superlu`` is SuperLU with the MMD(AᵀA + A) ordering (kept for comparison only).

    Returns
    -------
    x : (n,) float64
    """
    if method == "auto":
        method = default_method()
    if method not in METHODS:
        from ..errors import InputError
        raise InputError(f"linear solver {method!r} is unknown; allowed: {', '.join(METHODS)}")
    A = sp.csr_matrix(A)
    b = np.asarray(b, dtype=np.float64)
    if method == "pardiso":
        if pardiso_module() is None:
            from ..errors import InputError
            raise InputError("linear solver 'pardiso' needs pypardiso, which is not "
                             f"installed; available: {', '.join(available_methods())}")
        # MKL defaults for real nonsymmetric matrices (mtype 11): METIS nested dissection,
        # scaling and weighted matching (robust for the zero pressure block), pivot
        # perturbation 1e-13 followed by iterative refinement.
        solver = _pardiso_solver()
        try:
            x = solver.solve(A, b)
        finally:
            solver.free_memory(everything=False)
        return np.asarray(x, dtype=np.float64)
    if method == "superlu":
        lu = spla.splu(sp.csc_matrix(A), permc_spec="MMD_AT_PLUS_A",
                       options={"SymmetricMode": True})
        return lu.solve(b)
    return spla.spsolve(sp.csc_matrix(A), b)


class Factorization:
    """LU factorisations of a sequence of matrices that share one sparsity pattern.

    Newton's method factorises a new Jacobian at every step, always with the same pattern;
    the fill-reducing ordering and the symbolic factorisation (PARDISO's phase 11: METIS
    nested dissection, weighted matching and scaling) are done once, on the first matrix,
    and every later :meth:`factor` is the numerical factorisation only (phase 22). Without
    pypardiso, or with ``method`` ``"spsolve"`` / ``"superlu"``, each :meth:`factor` is a
    SciPy ``splu`` (SuperLU with COLAMD, resp. MMD(AᵀA + A)): SciPy keeps no symbolic
    analysis between factorisations.

    Parameters
    ----------
    indptr, indices : the CSR pattern (sorted indices) of every matrix to be factorised.
    method : {"auto", "pardiso", "superlu", "spsolve"}
    refinement : int, optional
        PARDISO's iterative refinement steps per solve (iparm(8); None: MKL's default, two).
        A caller that wraps the solves in its own Krylov iteration sets 0: each refinement
        step costs a forward and backward substitution.

    Attributes
    ----------
    seconds_analysis, seconds_factor, seconds_solve : float
        Wall time spent in the three phases.
    n_factor, n_solve : int
    """

    def __init__(self, indptr: np.ndarray, indices: np.ndarray, method: str = "auto",
                 refinement: int | None = None):
        if method == "auto":
            method = default_method()
        if method not in METHODS:
            from ..errors import InputError
            raise InputError(f"linear solver {method!r} is unknown; allowed: {', '.join(METHODS)}")
        if method == "pardiso" and pardiso_module() is None:
            from ..errors import InputError
            raise InputError("linear solver 'pardiso' needs pypardiso, which is not "
                             f"installed; available: {', '.join(available_methods())}")
        self.method = method
        self.refinement = refinement
        self.n = len(indptr) - 1
        self.indptr = np.asarray(indptr, dtype=np.int32)
        self.indices = np.asarray(indices, dtype=np.int32)
        self._ia = self.indptr + 1          # PARDISO's one-based CSR
        self._ja = self.indices + 1
        self._solver = None
        self._lu = None
        self._analysed = False
        self.seconds_analysis = self.seconds_factor = self.seconds_solve = 0.0
        self.n_factor = self.n_solve = 0

    def matrix(self, data: np.ndarray) -> sp.csr_matrix:
        """The CSR matrix of ``data`` on the pattern."""
        return sp.csr_matrix((data, self.indices, self.indptr), shape=(self.n, self.n))

    def _pardiso(self, phase: int, data: np.ndarray, b: np.ndarray) -> np.ndarray:
        import ctypes
        s = self._solver
        x = np.zeros_like(b)
        err = ctypes.c_int32(0)
        i32 = ctypes.POINTER(ctypes.c_int32)
        f64 = ctypes.POINTER(ctypes.c_double)
        s._mkl_pardiso(s.pt.ctypes.data_as(ctypes.POINTER(s._pt_type[0])),
                       ctypes.byref(ctypes.c_int32(1)), ctypes.byref(ctypes.c_int32(1)),
                       ctypes.byref(ctypes.c_int32(s.mtype)), ctypes.byref(ctypes.c_int32(phase)),
                       ctypes.byref(ctypes.c_int32(self.n)), data.ctypes.data_as(f64),
                       self._ia.ctypes.data_as(i32), self._ja.ctypes.data_as(i32),
                       s.perm.ctypes.data_as(i32), ctypes.byref(ctypes.c_int32(1)),
                       s.iparm.ctypes.data_as(i32), ctypes.byref(ctypes.c_int32(0)),
                       b.ctypes.data_as(f64), x.ctypes.data_as(f64), ctypes.byref(err))
        if err.value != 0:
            raise RuntimeError(f"PARDISO phase {phase} failed with error {err.value}")
        return x

    def factor(self, data: np.ndarray) -> None:
        """Factorise the matrix with values ``data`` (on the pattern)."""
        data = np.ascontiguousarray(data, dtype=np.float64)
        if self.method == "pardiso":
            if self._solver is None:
                base = _pardiso_solver()
                self._solver = copy.copy(base)          # the loaded MKL, its own handle
                self._solver.pt = np.zeros_like(base.pt)
                self._solver.iparm = base.iparm.copy()
                self._solver.set_iparm(12, 0)           # CSR, not transposed
                if self.refinement is not None:
                    self._solver.set_iparm(8, int(self.refinement))
            dummy = np.zeros(self.n)
            if not self._analysed:
                t0 = time.perf_counter()
                self._pardiso(11, data, dummy)
                self._analysed = True
                self.seconds_analysis += time.perf_counter() - t0
            t0 = time.perf_counter()
            self._pardiso(22, data, dummy)
            self._data = data
        else:
            t0 = time.perf_counter()
            A = sp.csc_matrix(self.matrix(data))
            if self.method == "superlu":
                self._lu = spla.splu(A, permc_spec="MMD_AT_PLUS_A",
                                     options={"SymmetricMode": True})
            else:
                self._lu = spla.splu(A)
        self.seconds_factor += time.perf_counter() - t0
        self.n_factor += 1

    def solve(self, b: np.ndarray) -> np.ndarray:
        """``A⁻¹ b`` with the last factorised ``A``."""
        t0 = time.perf_counter()
        b = np.ascontiguousarray(b, dtype=np.float64)
        if self.method == "pardiso":
            x = self._pardiso(33, self._data, b)
        else:
            x = self._lu.solve(b)
        self.seconds_solve += time.perf_counter() - t0
        self.n_solve += 1
        return np.asarray(x, dtype=np.float64)

    def release(self) -> None:
        """Free PARDISO's internal memory (also done when the object is collected)."""
        if self._solver is not None and self._analysed:
            try:
                self._pardiso(-1, np.zeros(len(self.indices)), np.zeros(self.n))
            except Exception:  # pragma: no cover - MKL already unloaded at exit
                pass
            self._analysed = False
        self._lu = None

    def __del__(self):  # pragma: no cover - timing of collection
        self.release()
