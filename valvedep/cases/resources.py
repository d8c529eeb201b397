"""What a run will need before it starts the long work: peak memory and wall time.

The estimate is made once the scene is meshed, the flow solved and batch 1's parcels sampled
(the regime decides whether parcels may go in batches), before any tracking:

peak memory
    the process's resident memory at that point (libraries, compiled kernels, mesh, flow),
    plus :data:`TRACKING_BYTES` that a tracking pass adds whatever its size, plus
    :data:`PARCEL_BYTES` for every parcel of the largest batch. Both are resident memory
    measured on the default case by ``benchmarks/batches.py --constants`` (the peak resident
    memory of a pass sampled every 5 ms: +150 MB at 5 000 parcels, +159 MB at 40 000, so
    about 150 MB and 260 B per parcel; :data:`PARCEL_BYTES` takes half as much again, for
    cases with more contacts per parcel). The tracker allocates about 13 kB per parcel of
    work arrays (tracemalloc's peak), most of which is never touched and so never resident.
wall time
    the first window: :data:`SECONDS_PER_PARCEL` per parcel and three transits (the default
    case, one thread, measured by the same script), scaled by ``numerics.transits``; with the
    service integration at most ``service.max_epochs − 1`` further epochs, each a flow solve
    (the first epoch's solve time, at least :data:`MIN_EPOCH_SOLVE` s; for a flow integrated
    in time, the first integration's seconds per step times the steps of a restarted one,
    whose spin-up is ``numerics.unsteady_epoch_spinup``) and a window of the parcels that fit
    into the clearance. Contacts, lift and the step make a case faster or
    slower than the default: the estimate is good to a factor of about two, and it is an
    upper bound on the number of epochs.

A run whose estimated peak exceeds the memory available (``numerics.max_memory``, or what the
system reports free plus what the process already holds) is refused before it writes
anything, with what to change.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

from ..errors import ValvedepError

#: Resident bytes a tracking pass adds per parcel, and whatever its size (benchmarks/batches.py).
PARCEL_BYTES = 400
TRACKING_BYTES = 150e6
#: Wall seconds per parcel of a three-transit window, one thread (benchmarks/batches.py).
SECONDS_PER_PARCEL = 2.0e-3
#: The service integration's flow solve per epoch is taken as at least this (s): a cached
#: first solve says nothing of a narrowed scene's.
MIN_EPOCH_SOLVE = 1.0


class ResourceError(ValvedepError):
    """The run would need more memory than it may use."""


@dataclass(frozen=True)
class Estimate:
    """Estimated peak resident memory (bytes) and wall time (s) of a run, what the memory
    limit is (bytes, None: unknown) and where it comes from."""

    peak_memory: float
    seconds: float
    first_window_seconds: float
    limit: float | None
    limit_source: str
    batches: int
    largest_batch: int
    workers: int

    def lines(self) -> list[str]:
        per = " per worker process" if self.workers > 1 else ""
        limit = "" if self.limit is None else f" of {_bytes(self.limit)} {self.limit_source}"
        return [f"estimate: peak memory {_bytes(self.peak_memory)}{per}{limit}; "
                f"{self.batches} batch(es) of at most {self.largest_batch} parcels",
                f"estimate: wall time of the first window about "
                f"{_seconds(self.first_window_seconds)} (good to a factor of about 2)"
                + (f"; at most {_seconds(self.seconds)} if the service integration needs every "
                   f"epoch it may take (most need a few)" if self.seconds > self.first_window_seconds else "")]

    def to_dict(self) -> dict:
        return {"estimated_peak_memory_bytes": float(self.peak_memory),
                "estimated_seconds": float(self.seconds),
                "estimated_first_window_seconds": float(self.first_window_seconds),
                "memory_limit_bytes": self.limit, "memory_limit_source": self.limit_source,
                "batch_count": self.batches, "largest_batch": self.largest_batch}


def resident_bytes() -> float:
    """The resident memory of this process now (bytes; 0 where it cannot be read)."""
    try:
        with open("/proc/self/statm") as f:
            return float(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError, AttributeError):
        return 0.0


def available_bytes() -> float | None:
    """Memory the system can give (MemAvailable, bytes), None where it cannot be read."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024.0
    except (OSError, ValueError, IndexError):
        pass
    try:
        return float(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (OSError, ValueError, AttributeError):
        return None


def estimate(case, plan, fitting_fraction: float, solve_seconds: float, workers: int = 1,
             epoch_solve_seconds: float | None = None) -> Estimate:
    """The :class:`Estimate` of ``case`` tracked by ``plan`` (a BatchPlan); ``fitting_fraction``
    of the parcels fit into the clearance (the service epochs track those), the first flow
    solve took ``solve_seconds`` and a later epoch's is expected to take
    ``epoch_solve_seconds`` (None: as long as the first)."""
    from .schema import AUTO
    now = resident_bytes()
    peak = now + TRACKING_BYTES + PARCEL_BYTES * plan.largest
    n = case.numerics.particles + sum(plan.debris)
    first = SECONDS_PER_PARCEL * n * case.numerics.transits / 3.0 / max(1, min(workers, plan.count))
    total = first
    if case.service.enabled:
        solve = solve_seconds if epoch_solve_seconds is None else epoch_solve_seconds
        epoch = max(solve, MIN_EPOCH_SOLVE) + fitting_fraction * first
        total += (case.service.max_epochs - 1) * epoch
    if case.numerics.max_memory != AUTO:
        limit, source = float(case.numerics.max_memory), "(numerics.max_memory)"
    else:
        free = available_bytes()
        limit, source = (None, "") if free is None else (now + free, "available")
    return Estimate(peak, total, first, limit, source, plan.count, plan.largest, workers)


def epoch_solve_seconds(case, flow) -> float | None:
    """The expected wall time of a later service epoch's flow when ``flow`` (the first
    epoch's) was integrated in time: its seconds per step (measured, also when it came from
    the cache) times the steps of an integration restarted with the spin-up
    ``numerics.unsteady_epoch_spinup``; None for a steady flow."""
    r = getattr(flow, "report", None)
    if not hasattr(r, "t_spinup") or r.steps <= 0 or flow.snapshots is None:
        return None
    n = case.numerics
    transit = r.t_spinup / n.unsteady_spinup         # s
    steps = (n.unsteady_epoch_spinup * transit + r.t_window) / r.dt
    return r.seconds / r.steps * steps


def check(est: Estimate, interacting: str = "") -> None:
    """Refuse (:class:`ResourceError`) a run whose estimated peak exceeds its limit, saying
    what to change: a smaller batch, or — when the parcels interact (``interacting``: why)
    and so go in one batch — fewer parcels."""
    if est.limit is None or est.peak_memory <= est.limit:
        return
    fit = max(1, int((est.limit - (est.peak_memory - PARCEL_BYTES * est.largest_batch)) // PARCEL_BYTES))
    if interacting:
        change = (f"fewer parcels (--particles at most about {fit}: the parcels interact, "
                  f"{interacting}, so they cannot go in batches)")
    else:
        change = f"a smaller numerics.batch_size (at most about {fit} parcels)"
    raise ResourceError(f"the run needs about {_bytes(est.peak_memory)} of memory at its peak, "
                        f"more than the {_bytes(est.limit)} {est.limit_source}: use {change}, "
                        f"or more memory (numerics.max_memory)")


def _bytes(b: float) -> str:
    for unit, scale in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6)):
        if b >= scale:
            return f"{b / scale:.3g} {unit}"
    return f"{b / 1e3:.3g} kB"


def _seconds(s: float) -> str:
    if s >= 3600:
        return f"{s / 3600:.3g} h"
    if s >= 60:
        return f"{s / 60:.3g} min"
    return f"{s:.2g} s" if math.isfinite(s) else "unknown"
