"""``run_case``: one valve case end to end, as named steps that hand each other dataclasses.

The first epoch (:func:`run_epoch`, at the clean clearance) is, in order:

1. :func:`scene` — the mesh of the scene (``geometry``), the fuel state (``flow.fuel``), the
   fluid volume and the colloid concentration;
2. :func:`solve` — the flow (``flow.solve``, Navier–Stokes or Stokes by
   :func:`~valvedep.coupling.regimes.solver_decision`, cached on disk: :mod:`.flowcache`);
3. :func:`~valvedep.cases.sources.inject` — the parcels, where and when they enter, and the
   simulated time (:mod:`.sources`);
4. :func:`regime` — the dimensionless numbers and what they leave out
   (:mod:`valvedep.coupling.regimes`; it needs the sampled parcels, so it follows the sources);
5. :func:`~valvedep.cases.passes.tracking_passes` — one tracking pass, or the two-way fixed
   point of passes and flow solves (:mod:`.passes`, :mod:`valvedep.coupling.loop`);
6. :func:`deposition` — the deposition map and deposit thickness (``coupling.deposition``);
7. :func:`summary` — the JSON summary; and, for the figure, trajectories of a few parcels.

Then (``service.enabled``) the service integration (:mod:`.service`) grows the deposit in
the clearance over service hours: epochs of steps 1–5 (:func:`track_epoch`) on the clearance
narrowed by the deposit, until the horizon, a leakage loss or a closed gap. :func:`run_case`
writes the results (:mod:`.results`).
"""

from __future__ import annotations

import math
import time
from contextlib import contextmanager
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from ..errors import SolverError
from .flowcache import solve_flow
from .passes import contact_readings, gap_function
from .progress import Progress
from .scene import build_domain, estimate_case, nominal_gap
from .schema import Case, with_overrides


# --- the run -----------------------------------------------------------------------------
def run_case(case: Case, out_dir=None, particles: int | None = None, seed: int | None = None,
             progress: Progress | None = None, use_cache: bool = True, write: bool = True,
             resume: bool = False, dry_run: bool = False, workers: int = 1,
             scheduler: str | None = None) -> dict:
    """Run ``case`` and (``write``) store its results in ``out_dir``; returns the summary.

    With ``write``, the loop state is checkpointed in ``out_dir`` every
    ``numerics.checkpoint_interval`` seconds; ``resume`` continues from that checkpoint.
    Before tracking, the run prints its resource estimate (:mod:`.resources`) and refuses
    to go on when it would not fit in memory; ``dry_run`` stops there and returns the
    estimate and the regime. ``workers`` processes or the Dask ``scheduler`` track the
    batches (:mod:`.batches`, :mod:`.executors`).
    """
    if particles is not None or seed is not None:
        case = with_overrides(case, numerics={k: v for k, v in
                                              (("particles", particles), ("seed", seed)) if v is not None})
    progress = progress or Progress(enabled=False)
    out = Path(out_dir) if out_dir is not None else Path(case.output.dir) / case.name
    if case.physics.circumferential_sections > 1:
        from .sections import run_sections
        summary = run_sections(case, out, progress, use_cache, write, resume, dry_run, workers,
                               scheduler)
        progress.close()
        return summary
    try:
        final = run_single(case, out, progress, use_cache, write, resume, dry_run, workers,
                           scheduler)
    except _DryRun as stop:
        return stop.summary
    progress.close()
    return final.summary


def run_single(case: Case, out: Path, progress: Progress, use_cache: bool, write: bool,
               resume: bool, dry_run: bool = False, workers: int = 1,
               scheduler: str | None = None) -> "EpochResult":
    """The run of one section (``run_case`` without sections): the first epoch, the service
    integration, the result files in ``out`` (``write``); returns the final epoch."""
    timings = {}
    if not dry_run:
        from ..particles.tracker import warmup
        warmup.start()        # a fresh install: compile the tracker while the flow is solved
    check = _ResourceCheck(case, timings, progress, dry_run, workers)
    pool = None
    if workers != 1 or scheduler:
        from .executors import executor
        pool = executor(workers, scheduler)
    try:
        return _run(case, out, progress, timings, use_cache, write, resume, check, pool)
    finally:
        if pool is not None:
            pool.close()


def _run(case: Case, out: Path, progress: Progress, timings: dict, use_cache: bool, write: bool,
         resume: bool, check, pool) -> "EpochResult":
    ckpt, stored = _prepare(case, out, write, resume, progress)
    t_start = time.perf_counter()
    from .passes import PassCheckpoints
    gap = nominal_gap(case)
    final = run_epoch(case, gap, 0, progress, timings, use_cache,
                      PassCheckpoints(ckpt, resume, stored, 0, gap), before_tracking=check,
                      executor=pool)
    if case.service.enabled:
        from .service import run_service
        with _timed(timings, "service"):
            final = run_service(case, final, progress, timings, use_cache, executor=pool)
    final.summary["seconds"] = time.perf_counter() - t_start
    final.summary["timings"] = {k: round(v, 3) for k, v in timings.items()}
    final.summary["resources"] = check.estimate.to_dict()
    if write:
        _write(out, case, final, timings, progress)
        if ckpt is not None:
            ckpt.remove()
    return final


def dry_run_summary(run) -> dict:
    """The summary of ``run()``, a run with ``dry_run`` on, which stops at its estimate."""
    try:
        run()
    except _DryRun as stop:
        return stop.summary
    raise RuntimeError("a dry run went past its resource estimate")   # pragma: no cover


class _DryRun(Exception):
    """Raised by the resource check of a dry run: its summary, and nothing tracked."""

    def __init__(self, summary: dict):
        super().__init__("dry run")
        self.summary = summary


class _ResourceCheck:
    """``before_tracking`` of the first epoch: print the estimate, refuse what does not fit,
    stop a dry run."""

    def __init__(self, case: Case, timings: dict, progress: Progress, dry_run: bool, workers: int):
        self.case, self.timings, self.progress = case, timings, progress
        self.dry_run, self.workers, self.estimate = dry_run, workers, None
        self.planned_flow = None      # a dry run's plan of a time integration (IntegrationPlan)
        self.epoch_solve_seconds = None   # a later epoch's time integration (resources)

    def fits(self, plan, interacting: str = "") -> None:
        """Refuse a plan whose largest batch would not fit, before it is sampled."""
        from . import resources
        resources.check(resources.estimate(self.case, plan, 0.0, 0.0, self.workers), interacting)

    def __call__(self, sc, plan, reg, fitting_fraction: float) -> None:
        from . import resources
        est = resources.estimate(self.case, plan, fitting_fraction, self.timings.get("flow", 0.0),
                                 self.workers, self.epoch_solve_seconds)
        self.estimate = est
        for line in est.lines():
            self.progress.stage(line)
        if self.dry_run:
            raise _DryRun({"case": self.case.name, "dry_run": True, **est.to_dict(),
                           "batches": batches_summary(plan),
                           "regime": {"numbers": reg.numbers, "decisions": reg.decisions_dict()},
                           "time_integration": None if self.planned_flow is None else
                           {"steps": self.planned_flow.steps, "dt_s": self.planned_flow.dt,
                            "end_s": self.planned_flow.t_end}})
        resources.check(est)


def _prepare(case: Case, out: Path, write: bool, resume: bool, progress: Progress):
    """Clean the output folder of an interrupted write; the checkpointer (None) and, when
    resuming, the (epoch, pass) of its stored checkpoint (None)."""
    if not write:
        return None, None
    from .checkpoint import Checkpointer
    from .results import clean_stale_temps
    removed = clean_stale_temps(out)
    if removed:
        progress.stage(f"removed {len(removed)} temporary file(s) of an interrupted write "
                       f"in {out}: {', '.join(p.name for p in removed)}")
    if case.numerics.checkpoint_interval < 0:
        return None, None
    ckpt = Checkpointer(out, case, case.numerics.checkpoint_interval)
    stored = None
    if resume:
        stored = ckpt.stored_pass()
        progress.stage("resuming from " + (f"the checkpoint of epoch {stored[0]}, pass {stored[1] + 1}"
                                           if stored else "scratch: no checkpoint of this case found"))
    return ckpt, stored


def _write(out: Path, case: Case, final: "EpochResult", timings: dict, progress: Progress) -> None:
    """The result files and ``summary.json``."""
    from .results import write_json_atomic, write_results
    t0 = time.perf_counter()
    progress.stage("writing results")
    write_results(out, case, final)
    timings["output"] = time.perf_counter() - t0
    final.summary["timings"]["output"] = round(timings["output"], 3)
    final.summary["out_dir"] = str(out)
    write_json_atomic(out / "summary.json", final.summary)


@contextmanager
def _timed(timings: dict, key: str):
    """Add the wall time of the block to ``timings[key]`` (s)."""
    t0 = time.perf_counter()
    yield
    timings[key] = timings.get(key, 0.0) + time.perf_counter() - t0


# --- one epoch -----------------------------------------------------------------------------
@dataclass(frozen=True)
class EpochResult:
    """One epoch: its summary (the JSON document) and what the result files are made of."""

    summary: dict
    gap: float                      # m
    domain: object                  # Domain
    flow: object                    # FlowField the parcels were tracked in
    arrays: object                  # FieldArrays of that flow
    result: object                  # TrackResult
    map: object                     # DepositionMap
    thickness: np.ndarray           # (n_bins,) m
    regime: object                  # Regime
    materials: tuple[str, ...]
    trajectories: tuple | None      # (paths (frames + 1, n, 2) m, diameters (n,) m) or None
    tracked: object = None          # Tracked: the steps that made it
    service: object = None          # ServiceResult, when the deposit grew over service hours


def run_epoch(case: Case, gap: float, epoch: int, progress: Progress, timings: dict,
              use_cache: bool, checkpoints, before_tracking=None, executor=None) -> EpochResult:
    """One epoch at clearance ``gap`` (m), the steps of the module docstring in order
    (``before_tracking`` and ``executor``: :func:`track_epoch`)."""
    from .passes import trajectory_paths
    t = track_epoch(case, gap, epoch, progress, timings, use_cache, checkpoints,
                    before_tracking=before_tracking, executor=executor)
    sc, fl, src, reg, setup, passes = t
    traj = None
    if case.output.figures:
        pick = _pick_for_figure(src.parcels.diameter)
        traj = (trajectory_paths(setup, passes, src, pick), src.parcels.diameter[pick])
    out = dict(t.outcome.summary, batches=batches_summary(t.plan))
    return EpochResult(out, gap, sc.domain, passes.flow, passes.flow.arrays, passes.result,
                       t.outcome.map, t.outcome.map.thickness(case.output.packing_fraction), reg,
                       src.parcels.materials, traj, t)


def batches_summary(plan) -> dict:
    """The ``batches`` section of the summary: how the window's parcels were tracked."""
    return {"count": plan.count, "largest": plan.largest,
            "stored_parcels": "all" if not plan.batched else
            f"batch 1 of {plan.count} ({plan.colloid[0] + plan.debris[0]} parcels)"}


@dataclass(frozen=True)
class Tracked:
    """Steps 1–5 of an epoch: scene, flow, sources, regime, tracking set-up and passes (of
    batch 0, when the parcels were tracked in batches), and what the whole window gave: the
    merged :class:`~valvedep.cases.batches.BatchOutcome`, the clearance stations its capture
    was read on (None without the service integration) and the batch plan."""

    scene: "Scene"
    flow: "SolvedFlow"
    sources: object                 # Sources (batch 0's)
    regime: object                  # Regime
    setup: object                   # TrackingSetup
    passes: object                  # Passes (batch 0's)
    outcome: object = None          # BatchOutcome of the window
    stations: object = None         # Stations
    plan: object = None             # BatchPlan

    @property
    def capture(self):
        """The window's capture in the clearance (service integration), or None."""
        return self.outcome.capture

    def __iter__(self):
        return iter((self.scene, self.flow, self.sources, self.regime, self.setup, self.passes))


def track_epoch(case: Case, gap: float, epoch: int, progress: Progress, timings: dict,
                use_cache: bool, checkpoints, domain=None, quiet: bool = False,
                select=None, warm=None, stations=None, before_tracking=None,
                executor=None) -> Tracked:
    """Steps 1–5 at clearance ``gap`` (m), in ``domain`` when given (a scene narrowed by a
    deposit); ``quiet`` leaves out the regime lines (printed once per run); ``select``
    (``ParcelMix -> indices``) tracks only some of the parcels sampled; ``warm`` a
    neighbouring flow the solve starts from; ``stations`` the clearance stations the capture
    is read on (default: the scene's, with the service integration on).

    The parcels go in batches (:mod:`.batches`) when they do not interact;
    ``before_tracking`` (the resource check) is asked ``fits(plan)`` before batch 1 is
    sampled and called ``(scene, plan, regime, fitting_fraction)`` once the batches are
    known; ``executor`` (:mod:`.executors`) tracks batches 2… elsewhere.
    """
    from .batches import interaction, plan_batches
    with _timed(timings, "mesh"):
        sc = scene(case, gap, epoch, progress, domain)
    with _timed(timings, "flow"):
        fl = solve(case, sc, progress, use_cache, warm,
                   dry_run=bool(getattr(before_tracking, "dry_run", False)))
    if fl.planned is not None:
        before_tracking.planned_flow = fl.planned
    if before_tracking is not None:
        from .resources import epoch_solve_seconds
        before_tracking.epoch_solve_seconds = epoch_solve_seconds(case, fl.field)
    plan = plan_batches(case)
    if before_tracking is not None:
        before_tracking.fits(plan)         # before a batch too large for memory is sampled
    with _timed(timings, "injection"):
        progress.stage("injecting particles")
        src, ids = _batch_sources(case, sc, fl, plan, epoch, 0, select)
        reg = regime(case, sc, src, None if quiet else progress)
        why = interaction(reg.decisions)
        if plan.batched and why:
            progress.stage(f"the parcels interact ({why}): all {case.numerics.particles} are "
                           f"tracked together, not in batches of {case.numerics.batch_size}")
            plan = plan_batches(case, together=True)
            if before_tracking is not None:
                before_tracking.fits(plan, why)
            src, ids = _batch_sources(case, sc, fl, plan, epoch, 0, select)
    if stations is None and case.service.enabled:
        from ..geometry.deposit import clearance_stations
        stations = clearance_stations(sc.domain, gap, n=case.service.stations)
    if before_tracking is not None:
        fits = src.parcels.diameter <= (stations.gap.max() if stations is not None else np.inf)
        before_tracking(sc, plan, reg, float(np.mean(fits)) if len(fits) else 0.0)
    job = BatchJob(case, sc, fl, reg, plan, epoch, select, stations)
    label = lambda b: f" (batch {b + 1} of {plan.count})" if plan.batched else ""  # noqa: E731
    with _timed(timings, "tracking"):
        stored = checkpoints.stored_batches(plan.count) if plan.batched else None
        if plan.batched:
            progress.stage(f"tracking {case.numerics.particles} parcels in {plan.count} batches "
                           f"of at most {plan.largest}")
        if stored is not None:
            progress.stage(f"resuming after batch {stored[0]} of {plan.count}: batch 1 is tracked "
                           f"again for its sample of parcels, batches 2..{stored[0]} are not")
        first = job.track(0, src, ids, progress, checkpoints, label(0))
        merged = first[3]
        if plan.batched:
            from .batches import WindowTotal
            done, total = stored if stored is not None else (1, WindowTotal(first[3]))
            total = _other_batches(job, total, done, progress, checkpoints, label, executor)
            merged = total.outcome(case, reg.decisions)
    src, setup, passes = first[:3]
    return Tracked(sc, fl, src, reg, setup, passes, merged, stations, plan)


def _batch_sources(case: Case, sc, fl, plan, epoch: int, b: int, select):
    """Batch ``b``'s parcels for the whole window (the regime reads these), or those of them
    ``select`` picks, and their ids in the batch."""
    from .sources import inject
    src = inject(case, sc, fl.field, plan.rng(case.numerics.seed, epoch, b), plan.colloid[b],
                 plan.debris[b])
    if select is None:
        return src, np.arange(len(src.pos))
    ids = np.asarray(select(src.parcels), np.int64)
    return src.subset(ids), ids


def _other_batches(job, total, start: int, progress, checkpoints, label, executor):
    """``total`` (a WindowTotal of batches 0..start-1) with batches ``start``… added in order,
    tracked here one after another or on ``executor``; after each, the sum so far is kept in
    the checkpoint. A batch's outcome is dropped once added (memory flat in the batches)."""
    count = job.plan.count
    todo = range(start, count)
    if executor is None:
        for b in todo:
            src, ids = _batch_sources(job.case, job.scene, job.flow, job.plan, job.epoch, b, job.select)
            total.add(job.track(b, src, ids, progress, checkpoints, label(b))[3])
            checkpoints.store_batches(count, b + 1, total)
        return total
    progress.stage(f"batches {start + 1}..{count} on {executor.describe()}")
    shared = executor.share(job)            # the job (and its flow) once per worker
    futures = [executor.submit(batch_outcome, shared, b) for b in todo]
    for k, b in enumerate(todo):
        total.add(futures[k].result())
        futures[k] = None                   # its outcome is in the total now
        checkpoints.store_batches(count, b + 1, total)
        progress.fraction("batches", (k + 1) / len(todo))
    progress.close()
    return total


def batch_outcome(job: "BatchJob", b: int):
    """Batch ``b`` of ``job`` (module-level, for worker processes)."""
    return job.outcome(b)


@dataclass(frozen=True)
class BatchJob:
    """What tracking one batch of an epoch's window needs (it pickles: a Dask worker gets it
    once, with the solved flow, and is then sent batch indices)."""

    case: Case
    scene: "Scene"
    flow: "SolvedFlow"
    regime: object
    plan: object                    # BatchPlan
    epoch: int
    select: object                  # ParcelMix -> indices, or None
    stations: object                # Stations, or None

    def track(self, b: int, src, ids, progress, checkpoints, label: str = ""):
        """(sources, setup, passes, outcome) of batch ``b`` whose parcels are ``src``, their
        ids in the batch ``ids``."""
        from dataclasses import replace as dc_replace
        from .batches import BatchOutcome, scaled
        from .passes import tracking_passes, tracking_setup
        case, sc, fl, reg = self.case, self.scene, self.flow, self.regime
        src = scaled(src, self.plan.shares(b))
        setup = tracking_setup(case, sc, fl.field, src, reg)
        passes = tracking_passes(setup, fl.field, src, reg.decisions.two_way.on,
                                 lambda force: solve_flow(case, sc.domain, sc.fluid, fl.navier_stokes,
                                                          sc.gap, body_force=force)[0],
                                 progress, dc_replace(checkpoints, first=b) if b else checkpoints,
                                 label)
        dep = deposition(case, sc, src, passes)
        part = summary(case, sc, fl, src, reg, passes)
        res = passes.result
        colloid = deposited_colloid_mass(res)
        capture = None
        if self.stations is not None:
            from .service import read_window
            tracked_ids = ids[passes.result.source_index]   # in the tracker's order
            capture = read_window(Tracked(sc, fl, src, reg, setup, passes), self.stations,
                                  self.plan.offset(b) + tracked_ids)
        return src, setup, passes, BatchOutcome(part, colloid, dep.map, capture)

    def outcome(self, b: int):
        """Batch ``b``'s outcome alone (what a worker returns), without progress or
        checkpoints."""
        from .passes import PassCheckpoints
        src, ids = _batch_sources(self.case, self.scene, self.flow, self.plan, self.epoch, b,
                                  self.select)
        return self.track(b, src, ids, Progress(enabled=False),
                          PassCheckpoints(None, False, None, self.epoch, self.scene.gap))[3]


@dataclass(frozen=True)
class Scene:
    """The scene of an epoch: its mesh at ``gap`` (m), the fuel state, the fluid volume (m³)
    and the colloid concentration (kg/m³); ``label`` tags its progress lines."""

    gap: float
    epoch: int
    domain: object                  # Domain
    fluid: object                   # Fuel state (rho, mu)
    volume: float
    concentration: float
    label: str


def scene(case: Case, gap: float, epoch: int, progress: Progress, domain=None) -> Scene:
    """Step 1: mesh the scene at ``gap`` (or take ``domain``, a scene narrowed by a deposit)
    and the fuel state and concentration."""
    from ..coupling.measures import total_volume
    from .flowcache import fluid_of
    from .sources import colloid_concentration
    label = f" (service epoch {epoch})" if epoch else ""
    progress.stage("building the scene" + label)
    domain = build_domain(case, gap) if domain is None else domain
    volume = total_volume(domain.vertices, domain.triangles, domain.axisymmetric, domain.width)
    return Scene(gap, epoch, domain, fluid_of(case), volume, colloid_concentration(case), label)


@dataclass(frozen=True)
class SolvedFlow:
    """The flow of the scene, whether it came from the cache, and which equations it solves."""

    field: object                   # FlowField
    cached: bool
    navier_stokes: bool
    #: a dry run's plan of the time integration it did not run (its field is the Stokes flow)
    planned: object = None          # IntegrationPlan or None


def _time_resolved(case: Case, sc: Scene, progress: Progress, use_cache: bool, why: str,
                   ns: bool, warm):
    """(the time-integrated flow of the scene, whether it was cached), for the reason ``why``
    (from ``warm``'s last state where :func:`~.flowcache.solve_flow` can restart from it)."""
    progress.stage(f"{why}; integrating the flow in time instead (physics.unsteady_flow = "
                   f"\"auto\"; numerics.unsteady_*), which takes minutes")
    flow, cached = solve_flow(
        case, sc.domain, sc.fluid, ns, sc.gap, use_cache, warm=warm, time_resolved=why,
        progress=lambda f: progress.fraction("integrating the flow in time", f))
    progress.stage("flow: " + flow.report.summary() + (
        "; tracking through its snapshots, looped over the window" if flow.snapshots is not None
        else "; tracking through the settled flow"))
    return flow, cached


def _planned_flow(case: Case, sc: Scene, progress: Progress, why: str, ns: bool) -> SolvedFlow:
    """A dry run's flow where a run would integrate in time: the plan, and the Stokes flow."""
    from .flowcache import plan_time_resolved
    plan, stokes = plan_time_resolved(case, sc.domain, sc.fluid)
    limit = case.numerics.unsteady_max_steps
    verdict = (f"more than numerics.unsteady_max_steps = {limit}, so a run would refuse it"
               if plan.steps > limit else plan.wall_time())
    progress.stage(f"{why}; a run would integrate the flow in time: {plan.describe()}, "
                   f"{verdict}; this dry run goes on with the Stokes flow")
    return SolvedFlow(stokes, False, ns, planned=plan)


def solve(case: Case, sc: Scene, progress: Progress, use_cache: bool, warm=None,
          dry_run: bool = False) -> SolvedFlow:
    """Step 2: the flow, Navier–Stokes or Stokes by the gap Reynolds number (or as forced);
    ``warm``, a neighbouring flow Newton starts from. Where the steady solve fails, or
    ``warm`` was unsteady (a later service epoch of a time-resolved flow), the flow is
    integrated in time (from ``warm``'s last state when there is one). A ``dry_run`` plans
    a time integration instead of running it, and goes on with the Stokes flow."""
    from ..coupling.regimes import solver_decision
    at_gap = estimate_case(case, sc.gap)   # the dimensions the estimates read
    ns = solver_decision(at_gap, sc.fluid.rho, sc.fluid.mu).on
    progress.stage(f"solving the flow ({'Navier-Stokes' if ns else 'Stokes'}, "
                   f"{sc.domain.n_elements} elements){sc.label}")
    unsteady_warm = getattr(warm, "snapshots", None) is not None
    if ns and unsteady_warm and case.physics.unsteady_flow != "off":
        # the neighbouring flow had no steady state: neither has this one, within the ≤ 5 %
        # gap change of a service epoch; integrate again from its last state
        why = "the previous service epoch's flow was unsteady"
        flow, cached = _time_resolved(case, sc, progress, use_cache, why, ns, warm)
    else:
        try:
            flow, cached = solve_flow(case, sc.domain, sc.fluid, ns, sc.gap, use_cache, warm=warm)
        except SolverError as exc:
            failed = f"{exc} [{_failed_reynolds(case, at_gap, sc.fluid, exc.reached)}]"
            if not ns or case.physics.unsteady_flow == "off":
                raise SolverError(failed, residual=exc.residual, reached=exc.reached) from None
            why = f"the steady Navier-Stokes solve failed: {failed}"
            if dry_run:
                return _planned_flow(case, sc, progress, why, ns)
            try:
                flow, cached = _time_resolved(case, sc, progress, use_cache, why, ns, warm)
            except SolverError as unsteady:
                raise SolverError(f"{failed}; {unsteady}", residual=exc.residual,
                                  reached=exc.reached) from None
    if case.drive.pressure_drop is not None:   # (a flow-rate drive has no Δp to estimate from)
        from ..flow.heating import describe as describe_corrections, leakage_corrections
        corrections = leakage_corrections(case.drive.pressure_drop, case.fuel.temperature,
                                          sc.fluid.rho)
        if abs(corrections["combined_factor"] - 1.0) > 0.01 or corrections["significant"]:
            progress.stage(describe_corrections(corrections))
    return SolvedFlow(flow, cached, ns)


def regime(case: Case, sc: Scene, src, progress: Progress | None):
    """Step 4: the numbers of the scene for the sampled parcels, and the decisions (printed
    unless ``progress`` is None)."""
    from ..coupling.regimes import estimate_regime
    p = src.parcels
    reg = estimate_regime(estimate_case(case, sc.gap), sc.fluid.rho, sc.fluid.mu,
                          float(p.density[0]), p.diameter, p.number, src.fluid_volume,
                          sc.concentration)
    for line in reg.lines() if progress is not None else ():
        progress.stage(line)
    return reg


@dataclass(frozen=True)
class Deposition:
    """The deposition map of the colloid, its thickness per bin (m) and which parcels it holds
    (bool (n,): deposited colloid with a wall coordinate)."""

    map: object                     # DepositionMap
    thickness: np.ndarray
    mapped: np.ndarray


def deposition(case: Case, sc: Scene, src, passes) -> Deposition:
    """Step 6: bin the deposited colloid along the walls and take the deposit thickness."""
    from ..coupling.deposition import DepositionMap
    from ..particles.tracker import state as st
    ps, res, tracker = passes.result.particles, passes.result, passes.tracker
    fa = passes.flow.arrays
    dmap = DepositionMap.empty(tracker.wall_segments, tracker.wall_tags, fa.tag_names,
                               t_end=src.t_end,
                               bin_length=max(sc.gap, estimate_case(case, sc.gap).geometry.land_length / 100.0),
                               axisymmetric=fa.axisymmetric, span=sc.domain.width,
                               gap_at=gap_function(tracker), density=float(src.parcels.density[0]))
    mapped = (ps.status == st.DEPOSITED) & (ps.material == 0) & (res.deposit_tag >= 0)
    dmap.add(res.deposit_tag[mapped], res.deposit_s[mapped], ps.diameter[mapped],
             res.weight[mapped], ps.fate_time[mapped])
    return Deposition(dmap, dmap.thickness(case.output.packing_fraction), mapped)


def deposited_colloid_mass(res) -> float:
    """Real mass of the colloid (material 0) a tracking result deposited, kg."""
    from ..particles.tracker import state as st
    ps = res.particles
    return float((res.weight * ps.mass)[(ps.status == st.DEPOSITED) & (ps.material == 0)].sum())


def summary(case: Case, sc: Scene, fl: SolvedFlow, src, reg, passes) -> dict:
    """Step 8: the run summary (``summary.json``; every quantity SI), with the results at
    the ends of the colloid band (:func:`~valvedep.cases.band.chemistry_band`)."""
    from ..particles.tracker import state as st
    from .band import chemistry_band
    res = passes.result
    ps = res.particles
    counts = ps.counts()
    mass = res.weight * ps.mass
    deposited = ps.status == st.DEPOSITED
    deposited_mass = float(mass[deposited].sum())
    out = {
        "case": case.name, "epoch": sc.epoch, "gap_m": sc.gap,
        "injected": len(ps), "deposited": counts["DEPOSITED"], "agglomerated": counts["AGGLOMERATED"],
        "blocked": counts["BLOCKED"], "escaped": counts["ESCAPED"], "active": counts["ACTIVE"],
        "error": counts["ERROR"],
        "injected_mass_kg": float(res.injected_mass),
        "deposited_mass_kg": deposited_mass,
        "escaped_mass_kg": float(mass[ps.status == st.ESCAPED].sum()),
        "blocked_mass_kg": float(mass[ps.status == st.BLOCKED].sum()),
        "active_mass_kg": float(mass[ps.status == st.ACTIVE].sum()),
        "deposition_rate_kg_per_h": deposited_mass / src.window * 3600.0,
        "leakage_m3_per_s": abs(passes.flow.leakage_flow_rate()),
        "concentration_kg_per_m3": sc.concentration,
        "temperature_K": case.fuel.temperature,
        "simulated_time_s": src.t_end, "injection_window_s": src.window,
        "flow_cached": fl.cached, "navier_stokes": fl.navier_stokes,
        "flow_time_resolved": (fl.field.report.to_dict() if hasattr(fl.field.report, "to_dict")
                               else None),
        "contacts": dict(res.stats),
        "removal": removal_summary(ps, res.events, res.stats),
        "contact_model": contact_readings(passes.model),
        "contact_validity": passes.model.validity.to_dict(),
        "two_way": [asdict(step) for step in passes.iterations],
        "resumed_from_window": passes.resumed_from,
        "regime": {"numbers": reg.numbers, "decisions": reg.decisions_dict()},
        "excluded_mass_fraction": src.parcels.excluded_mass_fraction,
        "simulated_size_range_m": list(src.parcels.simulated_size_range),
    }
    out["chemistry_band"] = chemistry_band(out, case, deposited_colloid_mass(res), reg.decisions)
    from .sources import input_fluxes
    out["inputs"] = input_fluxes(case, src, abs(passes.flow.flow_rate("inlet")), sc.concentration)
    return out


def removal_summary(ps, events, stats: dict) -> dict:
    """What the wall shear did to the landings (``summary["removal"]``).

    ``contacts_removed``: contacts adjudicated REMOVED; ``parcels_removed``: parcels removed at
    least once; ``removed_then``: where those parcels ended (a status count summing to
    ``parcels_removed``: e.g. ``DEPOSITED`` deposited again downstream, ``ESCAPED`` removed
    and carried out); ``removals_per_removed_parcel``: mean removals of a removed parcel;
    ``contacts_removed_logged``: the REMOVED rows of the event log (equal to
    ``contacts_removed``: every adjudicated contact is logged).
    """
    from ..particles.tracker.state import REMOVED
    gone = ps.removals > 0
    n = int(gone.sum())
    logged = events["outcome"] == REMOVED
    return {"contacts_removed": int(stats.get("removed", 0)),
            "contacts_removed_logged": int(logged.sum()),
            "parcels_removed": n, "removed_then": ps.removal_fates(),
            "removals_per_removed_parcel": float(ps.removals[gone].mean()) if n else 0.0}


def _failed_reynolds(case: Case, at_gap: Case, fluid, reached) -> str:
    """The Reynolds number of the jet that failed to converge, and the fraction reached.

    A land's exit jet carries the gap flow: its Reynolds number is the gap's, Re_gap =
    ρ U h / μ (lubrication estimate). A metering edge's jet issues from the opening x_v at
    the Bernoulli velocity sqrt(2 Δp / ρ): Re_jet = ρ sqrt(2 Δp / ρ) x_v / μ. Continuation
    scales the density, so the solve reached about ``reached`` times the target.
    """
    from ..coupling.regimes import gap_reynolds
    Re_gap = gap_reynolds(at_gap, fluid.rho, fluid.mu)
    where = f"the land's exit jet, Re_gap = {Re_gap:.3g} (lubrication estimate)"
    Re = Re_gap
    if case.geometry.scene == "metering_edge":
        U = math.sqrt(2.0 * abs(case.drive.pressure_drop) / fluid.rho)
        Re = fluid.rho * U * case.geometry.opening / fluid.mu
        where = (f"the metering jet, Re_jet = ρ sqrt(2Δp/ρ) x_v/μ = {Re:.3g} (Bernoulli "
                 f"estimate; the land's Re_gap = {Re_gap:.3g})")
    text = f"target Reynolds number of {where}"
    if reached is not None:
        label = "Re_jet" if case.geometry.scene == "metering_edge" else "Re_gap"
        text += f", reached about {label} = {reached * Re:.3g}"
    return text


def _pick_for_figure(d: np.ndarray, n: int = 24) -> np.ndarray:
    """Parcels spread over the size range (log-spaced quantiles) for the trajectory figure."""
    order = np.argsort(d)
    idx = np.unique(np.linspace(0, len(d) - 1, min(n, len(d))).astype(int))
    return order[idx]
