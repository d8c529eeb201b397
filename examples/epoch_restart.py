"""A later service epoch of a time-resolved flow, restarted from the previous epoch's state.

    python examples/epoch_restart.py [--pressure 5e6] [--deposit 0.05]
                                     [--spinups 0.25 0.5 1.0] [--courant 4]

Scene: the bundled ``worn-land`` case (8 µm gap) at ``--pressure`` (Pa). The clean scene is
integrated in time from its Stokes flow (spin-up 2 land transits, window 2), as a run's
first epoch is. Then the scene narrowed by a deposit on the spool of ``--deposit`` times the
gap at the land's entrance, tapering to nothing at its exit (a service epoch's clearance),
is integrated twice over: from its Stokes flow with the same spin-up, and from the clean
scene's last snapshot (:func:`valvedep.flow.timeresolved.restart_state`) with each of the
``--spinups`` (transits), as a run's later epochs are (``numerics.unsteady_epoch_spinup``).
Prints one line per integration (steps, wall seconds, leakage, RMS/mean of the outlet flow
and the probe, period) and a JSON line; the table of docs/unsteady-flow.md ("A service
epoch restarted from the previous one") comes from it. About 10 min on 2 cores.
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from valvedep.cases.library import resolve_case
from valvedep.cases.scene import build_domain
from valvedep.flow import PressureDrive, fuel
from valvedep.flow.timeresolved import integrate_scene, restart_state
from valvedep.geometry.deposit import clearance_stations, narrowed


def _row(label: str, flow, reference: float | None = None) -> dict:
    r = flow.report
    q = flow.leakage_flow_rate()
    row = {"integration": label, "steps": r.steps, "seconds": round(r.seconds, 1),
           "leakage_m3_per_s": q, "rms_over_mean": r.rms_over_mean,
           "probe_rms_over_mean": r.probe_rms_over_mean, "period_s": r.period}
    against = "" if reference is None else f", {q / reference - 1:+.2%} against the Stokes start"
    print(f"{label:<34} {r.steps:>5} steps {r.seconds:7.1f} s  leakage {q:.5e} m3/s{against}; "
          f"outlet RMS/mean {r.rms_over_mean:.2e}, probe {r.probe_rms_over_mean:.2f}", flush=True)
    return row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pressure", type=float, default=5e6)
    ap.add_argument("--deposit", type=float, default=0.05,
                    help="deposit at the land's entrance, as a fraction of the gap")
    ap.add_argument("--spinups", type=float, nargs="+", default=[0.25, 0.5, 1.0])
    ap.add_argument("--courant", type=float, default=4.0)
    args = ap.parse_args(argv)
    case = resolve_case("worn-land")
    clean = build_domain(case)
    fl, drive = fuel(case.fuel.temperature), PressureDrive(args.pressure)
    st = clearance_stations(clean, case.geometry.gap)
    x = (st.centres - st.centres[0]) / np.ptp(st.centres)
    spool = args.deposit * st.gap * (1.0 - x)
    worn = narrowed(clean, st, spool, np.zeros_like(spool))
    kw = dict(courant=args.courant, window=2.0, max_steps=10_000)
    first = integrate_scene(clean, fl, drive, spinup=2.0, **kw)
    rows = [_row("clean, from Stokes, spin-up 2", first)]
    cold = integrate_scene(worn, fl, drive, spinup=2.0, **kw)
    rows.append(_row("narrowed, from Stokes, spin-up 2", cold))
    q_cold = cold.leakage_flow_rate()
    for spinup in args.spinups:
        warm = integrate_scene(worn, fl, drive, spinup=spinup, start=restart_state(first), **kw)
        rows.append(_row(f"narrowed, restarted, spin-up {spinup:g}", warm, q_cold))
    print(json.dumps({"example": "epoch_restart", "pressure_Pa": args.pressure,
                      "deposit_fraction": args.deposit, "courant": args.courant, "rows": rows}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
