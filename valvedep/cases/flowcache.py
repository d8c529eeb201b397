"""The flow of a case's scene, solved once per flow state and kept in an on-disk cache.

An entry is ``flow-KEY.npz`` in ``$VALVEDEP_CACHE`` (default ``~/.cache/valvedep``), keyed by
:func:`flow_key`: the geometry, drive and fuel state, the solver choice, the valvedep version
and the mesh itself. A flow with a particle body force (two-way coupling) is never cached.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import sys
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from .. import __version__
from .schema import Case

FIELD_CACHE_ENV = "VALVEDEP_CACHE"
#: Changes whenever the solver's path to a flow changes (its start, its iteration), so that
#: a flow cached by another path — converged to the same tolerance, but not to the same bits
#: — is solved again and a run's results do not depend on what a cache holds. 2: the
#: mesh-sequenced start of the Navier–Stokes solve.
SOLVER_REVISION = 2
#: The same for a time-integrated flow. 2: PARDISO by its phases, two GMRES iterations on old
#: factors before a new factorisation.
TIME_RESOLVED_REVISION = 2


def fluid_of(case: Case):
    from ..flow.fuel import fuel
    return fuel(case.fuel.temperature)


def drive_of(case: Case):
    from ..flow.solver import FlowRateDrive, PressureDrive
    d = case.drive
    return FlowRateDrive(d.flow_rate) if d.flow_rate is not None else PressureDrive(d.pressure_drop)


def _cache_dir() -> Path:
    return Path(os.environ.get(FIELD_CACHE_ENV, Path.home() / ".cache" / "valvedep"))


def flow_key(case: Case, gap: float, navier_stokes: bool, domain, time_resolved: bool = False,
             start: np.ndarray | None = None) -> str:
    """Cache key of a flow: the drive and fuel state, the solver choice and its revision
    (:data:`SOLVER_REVISION`, :data:`TIME_RESOLVED_REVISION`), the settings of a
    time-integrated flow and the state it started from (``start``: a later epoch's), and
    the mesh itself (its vertices and triangles, so a changed mesher never reuses a stale
    field)."""
    doc = {"geometry": asdict(case.geometry), "gap": gap, "drive": asdict(case.drive),
           "fuel": asdict(case.fuel), "cells": case.numerics.cells_across_gap,
           "ns": navier_stokes, "version": __version__, "solver": SOLVER_REVISION}
    if time_resolved:
        doc["time_resolved"] = dict(_integration_settings(case, start is not None),
                                    revision=TIME_RESOLVED_REVISION)
    h = hashlib.sha256(json.dumps(doc, sort_keys=True, default=str).encode())
    if start is not None:
        h.update(np.ascontiguousarray(start, dtype=np.float64).tobytes())
    h.update(np.ascontiguousarray(domain.vertices).tobytes())
    h.update(np.ascontiguousarray(domain.triangles).tobytes())
    if domain.mesh.doflocs.shape[1] > len(domain.vertices):   # curved (P2) geometry
        h.update(np.ascontiguousarray(domain.mesh.doflocs).tobytes())
    return h.hexdigest()[:20]


def _integration_settings(case: Case, restart: bool = False) -> dict:
    """The keyword arguments of :func:`valvedep.flow.timeresolved.integrate_scene` a case
    sets (``restart``: for an integration from a neighbouring flow's last state, whose
    spin-up is ``numerics.unsteady_epoch_spinup``)."""
    from ..flow.timeresolved import BACKFLOW
    n = case.numerics
    return {"courant": n.unsteady_courant,
            "spinup": n.unsteady_epoch_spinup if restart else n.unsteady_spinup,
            "window": n.unsteady_window, "snapshots": n.unsteady_snapshots,
            "grad_div": n.unsteady_grad_div,
            "backflow": BACKFLOW if n.unsteady_inlet_backflow else ("outlet",)}


def plan_time_resolved(case: Case, domain, fluid):
    """(the :class:`~valvedep.flow.timeresolved.IntegrationPlan` a time-resolved flow of the
    scene would follow, the Stokes flow it is planned from): what a dry run reports instead
    of integrating."""
    from ..flow.solver import solve
    from ..flow.timeresolved import plan_integration
    stokes = solve(domain, fluid, drive_of(case), navier_stokes=False)
    s = _integration_settings(case)
    return plan_integration(domain, stokes, courant=s["courant"], spinup=s["spinup"],
                            window=s["window"], snapshots=s["snapshots"]), stokes


def solve_flow(case: Case, domain, fluid, navier_stokes: bool, gap: float, use_cache: bool = True,
               body_force=None, warm=None, time_resolved: str | None = None, progress=None):
    """The flow of the scene, from the on-disk cache when the same state was solved before
    (a flow with a particle body force is never cached); ``warm``: a neighbouring flow to
    start Newton from (:func:`valvedep.flow.solver.solve`). ``time_resolved``: integrate the
    flow in time instead (:func:`valvedep.flow.timeresolved.integrate_scene`), for this
    reason, telling ``progress`` (callable(float)) the fraction done; from ``warm``'s last
    state when it was integrated in time on the same space (a later service epoch:
    :func:`~valvedep.flow.timeresolved.restart_state`), else from the Stokes flow."""
    from ..flow.field import FlowField
    from ..flow.solver import solve
    from ..flow.taylor_hood import TaylorHoodSpace
    drive = drive_of(case)
    if body_force is not None:
        return solve(domain, fluid, drive, navier_stokes=navier_stokes, body_force=body_force), False
    space = functools.cache(lambda: TaylorHoodSpace(        # built when it is needed
        domain.mesh.scaled(1.0 / domain.length_scale), axisymmetric=domain.axisymmetric))
    start = None
    if time_resolved is not None and warm is not None:
        from ..flow.timeresolved import restart_state
        start = restart_state(warm)
        if start is not None and start.shape != (space().basis_u.N,):
            start = None                   # another mesh: from the Stokes flow
    key = flow_key(case, gap, navier_stokes, domain, time_resolved is not None, start)
    path = _cache_dir() / f"flow-{key}.npz"
    if use_cache and path.is_file():
        entry = _read_cached_flow(path, space().basis_u.N)
        if entry is not None:
            u, p, report, snapshots = entry
            return FlowField(domain=domain, fluid=fluid, drive=drive, velocity_coefficients=u,
                             pressure_coefficients=p, space=space(), report=report,
                             info={"cached": True}, snapshots=snapshots), True
    if time_resolved is not None:
        from ..flow.timeresolved import integrate_scene
        flow = integrate_scene(domain, fluid, drive, why=time_resolved, start=start,
                               max_steps=case.numerics.unsteady_max_steps, progress=progress,
                               **_integration_settings(case, start is not None))
    else:
        flow = solve(domain, fluid, drive, navier_stokes=navier_stokes, warm=warm)
    if use_cache:
        _store(path, flow)
    return flow, False


def _store(path: Path, flow) -> None:
    """Write a flow-cache entry (atomically; a failure only costs the next run a solve)."""
    from .results import clean_stale_temps, replacing
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        clean_stale_temps(path.parent)       # entries of killed writers
        r = flow.report
        arrays = {}
        if hasattr(r, "to_dict"):            # a time-integrated flow (TimeResolvedReport)
            report = {"time_resolved": r.to_dict()}
            s = flow.snapshots
            if s is not None:
                arrays = {"snap_times": s.times, "snap_u": s.velocity, "snap_p": s.pressure,
                          "snap_period": np.float64(s.period)}
        else:
            report = {"converged": bool(r.converged), "iterations": int(r.iterations),
                      "navier_stokes": bool(r.navier_stokes), "n_dofs": int(r.n_dofs)}
        with replacing(path) as tmp:
            np.savez(tmp, u=flow.velocity_coefficients, p=flow.pressure_coefficients,
                     report=json.dumps(report), **arrays)
    except OSError:
        pass  # caching is an optimisation only


def _read_cached_flow(path: Path, n_u: int):
    """``(u, p, report, snapshots)`` of a flow-cache entry (snapshots: a time-resolved
    flow's SnapshotStore, else None), or None when it cannot be used.

    An entry whose velocity has another length than ``n_u`` (another space) is a silent miss;
    an unreadable one (truncated, garbage, an incomplete archive from before entries were
    written atomically) is a miss with a one-line notice on stderr, and is then rewritten.
    """
    import zipfile
    import zlib
    try:
        with np.load(path, allow_pickle=False) as data:
            u, p = np.asarray(data["u"]), np.asarray(data["p"])
            doc = json.loads(str(data["report"]))
            snapshots = None
            if "time_resolved" in doc:
                from ..flow.timeresolved import TimeResolvedReport
                report = TimeResolvedReport.from_dict(doc["time_resolved"])
                if "snap_times" in data:
                    from ..flow.unsteady import SnapshotStore
                    snapshots = SnapshotStore(np.asarray(data["snap_times"]),
                                              np.asarray(data["snap_u"]),
                                              np.asarray(data["snap_p"]),
                                              float(data["snap_period"]))
            else:
                report = _Report(**doc)
    except (OSError, EOFError, ValueError, KeyError, TypeError, zipfile.BadZipFile,
            zlib.error) as exc:
        why = " ".join(str(exc).split())[:120] or type(exc).__name__
        print(f"valvedep: notice: the flow cache entry {path} is unreadable ({why}); solving "
              f"the flow again", file=sys.stderr, flush=True)
        return None
    if u.shape != (n_u,):
        return None
    return u, p, report, snapshots


@dataclass
class _Report:
    """The part of a solver report that survives the cache."""

    converged: bool
    iterations: int
    navier_stokes: bool
    n_dofs: int
    residuals: list = field(default_factory=list)
