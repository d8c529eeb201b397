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

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

try:  # pragma: no cover - availability depends on the platform
    import pypardiso as _pypardiso
except Exception:  # ImportError, or MKL failing to load
    _pypardiso = None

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


def _pardiso_solver():
    """One PARDISO handle per process (creating one searches for the MKL library, ~1 s),
    in CNR mode (:data:`PARDISO_CNR_THREADS`)."""
    if not _PARDISO:
        solver = _pypardiso.PyPardisoSolver(mtype=11)
        # MKL fills iparm with its defaults on the first call (iparm(1) = 0), overwriting
        # iparm(34): make that call on a 2 x 2 system, then switch CNR on
        solver.solve(sp.csr_matrix(np.array([[2.0, 1.0], [1.0, 3.0]])), np.ones(2))
        solver.free_memory(everything=False)
        solver.set_iparm(34, PARDISO_CNR_THREADS)
        _PARDISO.append(solver)
    return _PARDISO[0]


def available_methods() -> tuple[str, ...]:
    """Methods usable here (``pardiso`` only when pypardiso imports)."""
    return tuple(m for m in METHODS if m != "pardiso" or _pypardiso is not None)


def default_method() -> str:
    """``pardiso`` when available, else ``spsolve`` (SuperLU, COLAMD)."""
    return "pardiso" if _pypardiso is not None else "spsolve"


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
        if _pypardiso is None:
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
