"""The unsteady solver's linear algebra: PARDISO against SuperLU, in one process.

    python benchmarks/transient_solver.py [--rounds 3] [--steps 20]

For each scene — ``worn-land`` at 5 MPa, ``servo-land`` at 5 MPa and ``metering-edge`` at
0.1 MPa from their Stokes flows (the flow moving), and ``servo-land`` from its steady
Navier–Stokes flow (a flow at rest) — one :class:`~valvedep.flow.unsteady.TransientSolver`
per variant (set up once) integrates ``--steps`` steps at Courant number 2 (the
time-resolved run's default step). The variants (:data:`VARIANTS`): PARDISO by its phases
with at most two GMRES iterations on old factors and a backoff after a failure (the
default where pypardiso is installed), PARDISO with a factorisation every step, and
SuperLU with the lagged factorisation of up to 12 iterations (the fallback). They run
alternately, ``--rounds`` times, the order reversed every round; the machine is shared,
so each ratio is paired within a round (median of the pairs). Per scene: DOFs, seconds
per step (median), factorisations and GMRES iterations per run, and the largest
difference of the final velocities from the SuperLU run's (relative). Prints a table and
a JSON line (``superlu_over_pardiso``: the fallback's time per step over the default's,
per scene).
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np

from valvedep.cases.library import resolve_case
from valvedep.cases.scene import build_domain
from valvedep.flow import PressureDrive, fuel, linsolve, solve
from valvedep.flow.solver import scene_problem
from valvedep.flow.unsteady import TransientSolver

#: (case, pressure drop, start): "stokes" a flow moving fast, "steady" one at rest
SCENES = (("worn-land", 5e6, "stokes"), ("servo-land", 5e6, "stokes"),
          ("servo-land", 5e6, "steady"), ("metering-edge", 1e5, "stokes"))
#: (label, linear_solver, lagged_iterations)
VARIANTS = (("pardiso", "pardiso", None), ("pardiso-every-step", "pardiso", 0),
            ("superlu", "superlu", 12))
METHODS = tuple(v[0] for v in VARIANTS)


def _scene(name: str, pressure: float, start: str = "stokes"):
    case = resolve_case(name)
    domain, fl, drive = build_domain(case), fuel(case.fuel.temperature), PressureDrive(pressure)
    stokes = solve(domain, fl, drive, navier_stokes=start == "steady")
    space, bc, rho_hat = scene_problem(domain, fl, drive)
    u = stokes.nodal_velocity()
    cells = max(1, int(getattr(domain.params, "cells_across_gap", 8)))
    dt_hat = 2.0 * (1.0 / cells) / float(np.hypot(u[:, 0], u[:, 1]).max())  # gap units
    return space, bc, rho_hat, stokes.velocity_coefficients, dt_hat


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--steps", type=int, default=20)
    args = ap.parse_args(argv)
    if linsolve.pardiso_module() is None:
        print("pypardiso is not installed: nothing to compare")
        return 0
    rows, out = [], {}
    for case_name, pressure, start in SCENES:
        name = case_name + ("" if start == "stokes" else f" ({start})")
        space, bc, rho_hat, u0, dt = _scene(case_name, pressure, start)
        solvers = {label: TransientSolver(space, bc, mu=1.0, rho=rho_hat, linear_solver=m,
                                          lagged_iterations=lag)
                   for label, m, lag in VARIANTS}
        times = {m: [] for m in METHODS}
        finals, counts = {}, {}
        for r in range(args.rounds):
            for m in (METHODS if r % 2 == 0 else METHODS[::-1]):
                s = solvers[m]
                s.linear.reset()                # each run factorises afresh
                t0 = time.perf_counter()
                res = s.run(u0, dt=dt, t_end=args.steps * dt)
                times[m].append((time.perf_counter() - t0) / args.steps)
                finals[m] = res.u
                counts[m] = (s.linear.factorisations, s.linear.iterations)
        ratio = statistics.median(b / a for a, b in zip(times["pardiso"], times["superlu"]))
        ref = finals["superlu"]
        diff = {m: float(np.abs(finals[m] - ref).max() / np.abs(ref).max()) for m in METHODS}
        n = solvers["pardiso"].n
        for m in METHODS:
            rows.append((name, n, m, statistics.median(times[m]), *counts[m], diff[m]))
        out[name] = {"n_dofs": int(n), "superlu_over_pardiso": ratio,
                     "final_difference": max(diff.values()),
                     **{f"{m}_s_per_step": statistics.median(times[m]) for m in METHODS}}
    print(f"{'scene':<24}{'DOFs':>8}  {'variant':<20}{'s/step':>9}{'factorisations':>16}"
          f"{'GMRES its':>11}{'difference':>12}")
    for name, n, m, t, f, it, d in rows:
        print(f"{name:<24}{n:>8}  {m:<20}{t:>9.3f}{f:>16}{it:>11}{d:>12.1e}")
    print(json.dumps({"benchmark": "transient_solver", "steps": args.steps,
                      "rounds": args.rounds, "scenes": out}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
