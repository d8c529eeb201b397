"""The sparse direct solver of the Taylor–Hood systems, chosen deliberately.

Choice (measured in ``benchmarks/flow.py``): Intel MKL PARDISO through ``pypardiso``
(parallel supernodal LU with nested-dissection ordering) when it is installed — it is a
dependency on x86_64 — and otherwise SciPy's SuperLU with the minimum-degree ordering of
``AᵀA + A``-pattern ``MMD_AT_PLUS_A``, which suits the structurally symmetric saddle-point
matrix far better than ``spsolve``'s default COLAMD column ordering. Both results are checked
against ``spsolve`` to 1e-8 in the benchmark and the tests.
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


def available_methods() -> tuple[str, ...]:
    """Methods usable here (``pardiso`` only when pypardiso imports)."""
    return tuple(m for m in METHODS if m != "pardiso" or _pypardiso is not None)


def default_method() -> str:
    """``pardiso`` when available, else ``superlu``."""
    return "pardiso" if _pypardiso is not None else "superlu"


def solve_sparse(A: sp.spmatrix, b: np.ndarray, method: str = "auto") -> np.ndarray:
    """Solve ``A x = b`` for a sparse square ``A`` (general, indefinite allowed).

    Parameters
    ----------
    A : (n, n) sparse matrix
    b : (n,) float64
    method : {"auto", "pardiso", "superlu", "spsolve"}
        ``auto`` is :func:`default_method`; ``spsolve`` is SciPy's default (the reference).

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
        solver = _pypardiso.PyPardisoSolver(mtype=11)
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
