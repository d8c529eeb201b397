"""Assembly and linear-solve time of the Taylor–Hood systems against ``spsolve``, in one run.

    python benchmarks/flow.py [--quick]

For the default scenes (Stokes) and for a DOF sweep of the DFG cylinder channel up to about
150 k DOFs, the script assembles the condensed Stokes matrix, solves it with valvedep's
chosen solver (``auto``: PARDISO via pypardiso if installed, else SuperLU/MMD) and with
``scipy.sparse.linalg.spsolve`` at default settings, checks that the two solutions agree to
1e-8 (relative, max norm), and prints a table and a final JSON line with the speed ratio at
the largest size. Timings on a shared machine are noisy; the ratio is measured within one run.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
import scipy.sparse as sp
from skfem import asm

from valvedep.flow.fuel import fuel
from valvedep.flow.linsolve import default_method, solve_sparse
from valvedep.flow.taylor_hood import TaylorHoodSpace
from valvedep.geometry import grooved_land, metering_edge, plain_land
from valvedep.geometry.cylinder import HEIGHT, cylinder_channel


def stokes_system(space, dirichlet, pressure, mu):
    """Condensed Stokes matrix and right-hand side (free DOFs only)."""
    f = space.forms
    A = asm(f["viscous"], space.basis_u) * mu
    B = asm(f["divergence"], space.basis_u, space.basis_p)
    K = sp.bmat([[A, B.T], [B, None]], format="csr")
    n = K.shape[0]
    F = np.zeros(n)
    for facets, p_b in pressure:
        F[:space.n_u] += asm(f["pressure"], space.facet_basis(facets), p_b=p_b)
    x = np.zeros(n)
    fixed = []
    for facets, value in dirichlet:
        dofs = space.velocity_dofs(facets)
        if callable(value):
            vals = value(space.basis_u.doflocs[:, dofs])
            x[dofs] = vals[space.component[dofs], np.arange(len(dofs))]
        fixed.append(dofs)
    fixed = np.unique(np.concatenate(fixed))
    free = np.setdiff1d(np.arange(n), fixed)
    rhs = (F - K[:, fixed] @ x[fixed])[free]
    return K[free][:, free].tocsr(), rhs


def scene_case(build, **kw):
    d = build(**kw)
    space = TaylorHoodSpace(d.mesh.scaled(1.0 / d.length_scale), axisymmetric=d.axisymmetric)
    b = d.boundaries
    mu = fuel(393.15).mu
    scale = d.length_scale / mu
    return space, [(b[t], None) for t in d.tag_names], \
        [(b["inlet"], 1e6 * scale), (b["outlet"], 0.0)], 1.0


def cylinder_case(n_side):
    d = cylinder_channel(n_side)
    space = TaylorHoodSpace(d.mesh)
    b = d.boundaries

    def inflow(X):
        return np.array([1.2 * X[1] * (HEIGHT - X[1]) / HEIGHT ** 2, 0 * X[1]])

    return space, [(b["wall"], None), (b["cylinder"], None), (b["inlet"], inflow)], \
        [(b["outlet"], 0.0)], 1e-3


def measure(name, case, reference=True):
    t0 = time.perf_counter()
    space, dirichlet, pressure, mu = case()
    K, rhs = stokes_system(space, dirichlet, pressure, mu)
    t_asm = time.perf_counter() - t0
    t0 = time.perf_counter()
    x = solve_sparse(K, rhs, "auto")
    t_fast = time.perf_counter() - t0
    row = {"case": name, "dofs": int(K.shape[0]), "assembly_s": t_asm, "solve_s": t_fast,
           "method": default_method()}
    if reference:
        t0 = time.perf_counter()
        x_ref = solve_sparse(K, rhs, "spsolve")
        row["spsolve_s"] = time.perf_counter() - t0
        row["ratio"] = row["spsolve_s"] / t_fast
        row["max_rel_diff"] = float(np.abs(x - x_ref).max() / np.abs(x_ref).max())
    return row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small sweep only (for smoke tests)")
    args = ap.parse_args(argv)
    cases = [("plain_land", lambda: scene_case(plain_land)),
             ("plain_land r-z", lambda: scene_case(plain_land, axisymmetric=True)),
             ("grooved_land", lambda: scene_case(grooved_land)),
             ("metering_edge", lambda: scene_case(metering_edge))]
    sweep = (8, 16) if args.quick else (8, 16, 32, 50)
    cases += [(f"cylinder n_side={n}", (lambda n=n: cylinder_case(n))) for n in sweep]
    rows = []
    head = f"{'case':<22}{'dofs':>9}{'assembly s':>12}{'solve s':>10}{'spsolve s':>11}" \
           f"{'ratio':>8}{'max rel diff':>14}"
    print(head)
    print("-" * len(head))
    for name, case in cases:
        r = measure(name, case)
        rows.append(r)
        print(f"{r['case']:<22}{r['dofs']:>9}{r['assembly_s']:>12.3f}{r['solve_s']:>10.3f}"
              f"{r['spsolve_s']:>11.3f}{r['ratio']:>8.2f}{r['max_rel_diff']:>14.2e}", flush=True)
    largest = max(rows, key=lambda r: r["dofs"])
    ok = all(r["max_rel_diff"] <= 1e-8 for r in rows)
    print(f"solver: {largest['method']}; all solutions agree with spsolve to 1e-8: {ok}")
    print(json.dumps({"method": largest["method"], "dofs": largest["dofs"],
                      "ratio": largest["ratio"], "solve_s": largest["solve_s"],
                      "spsolve_s": largest["spsolve_s"], "agree_1e-8": ok,
                      "rows": rows}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
