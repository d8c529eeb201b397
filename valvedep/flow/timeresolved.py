"""A flow without a steady solution that Newton reaches: integrated in time, and handed to
the tracker as a time-resolved field.

Where the continuation from the Stokes flow stops at a fold of the steady branch (the worn
land at 5 MPa turns back at Re_gap ≈ 130: docs/flow-solver.md), no steady flow connected
to the Stokes one is known, and the flow is what the unsteady equations do.
:func:`integrate_scene` starts the semi-implicit BDF2 integration of :mod:`.unsteady` from
the Stokes flow at the full drive and runs it over a spin-up of ``spinup`` land transit
times, then stores snapshots over a window of ``window`` transits (a transit: the land
length over the mean gap velocity of the Stokes leakage, which the inertia only lowers).
The step is ``courant`` times the element size across the gap over the Stokes flow's
largest speed (at most the Bernoulli speed of the drive); the scheme carries a grad-div
penalty (:data:`GRAD_DIV` viscosities) and the backflow term on the inlet as well as the
outlet (:data:`BACKFLOW`), without which the worn land at 5 MPa blows up
(docs/unsteady-flow.md).

The verdict is :mod:`.stability`'s over the window: **steady** when ‖∂u/∂t‖ decays and the
outlet flow and the probe speed (the middle of the outlet chamber) vary by less than 10⁻³
of their mean — then the last snapshot is the steady flow and the run tracks through it as
through any steady field; **unsteady** otherwise — then the run tracks the particles
through the snapshots, looped over the window (:class:`valvedep.fieldarrays.FieldSeries`),
and the leakage, the regime numbers and the deposit's gap are those of the window's mean
flow. The result says how unsteady it was (RMS/mean of the outlet flow and the probe).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..errors import SolverError
from .field import FlowField
from .unsteady import SnapshotStore

#: Defaults of the integration (numerics.unsteady_* keys of a case).
COURANT = 2.0
SPINUP_TRANSITS = 5.0
WINDOW_TRANSITS = 2.0
SNAPSHOTS = 40
CONVECTION = "convective"
#: Grad-div penalty in viscosities, and the open boundaries with the backflow term: what
#: kept the worn land at 5 MPa bounded (docs/unsteady-flow.md, "The worn land at 5 MPa").
GRAD_DIV = 100.0
BACKFLOW = ("outlet", "inlet")
#: Wall time per step measured on 2 cores for 15-35 k DOFs (docs/unsteady-flow.md), s.
SECONDS_PER_STEP = (0.2, 1.0)
#: A window velocity this many times the Stokes flow's largest is a blow-up.
BLOWUP_SPEED = 3.0


@dataclass
class TimeResolvedReport:
    """What the time integration did (the solver report of a time-resolved FlowField).

    Attributes
    ----------
    steady : bool
        The verdict: the flow settled to a steady state (the FlowField holds it).
    rms_over_mean, probe_rms_over_mean : float
        RMS/mean of the outlet flow rate and of the speed at the probe over the window.
    growth_rate : float, 1/s
        Exponential rate of ‖∂u/∂t‖ over the window.
    period : float or None, s
        Mean period of the probe speed, when it oscillates.
    dt, t_spinup, t_window : float, s
    steps : int
    seconds : float
        Wall time of the integration.
    reason : str
        Why the verdict, and why the flow was integrated (``why``).
    convection : str
        Form of the convection term (:class:`~valvedep.flow.unsteady.TransientSolver`).
    grad_div : float
        Grad-div penalty, in viscosities.
    backflow : tuple of str
        Open boundaries with the backflow term.
    restarted : bool
        The integration started from a given state (a neighbouring flow's, such as the
        previous service epoch's), not from the Stokes flow.
    """

    steady: bool
    rms_over_mean: float
    probe_rms_over_mean: float
    growth_rate: float
    period: float | None
    dt: float
    t_spinup: float
    t_window: float
    steps: int
    seconds: float
    n_dofs: int
    reason: str
    why: str = ""
    convection: str = CONVECTION
    grad_div: float = 0.0
    backflow: tuple = ("outlet",)
    restarted: bool = False
    navier_stokes: bool = True
    converged: bool = True
    iterations: int = 0
    extra: dict = field(default_factory=dict)

    def summary(self) -> str:
        per = f", period {self.period:.3g} s" if self.period else ""
        state = "settled to a steady state" if self.steady else "unsteady"
        stab = f", grad-div {self.grad_div:g}" if self.grad_div else ""
        start = "the previous state" if self.restarted else "the Stokes flow"
        return (f"time-integrated Navier-Stokes ({self.convection} convection{stab}, {self.n_dofs} "
                f"DOFs, from {start}, {self.steps} steps of "
                f"{self.dt:.3g} s, spin-up {self.t_spinup:.3g} s, window {self.t_window:.3g} s): "
                f"{state}; outlet flow RMS/mean {self.rms_over_mean:.2e}, probe RMS/mean "
                f"{self.probe_rms_over_mean:.2e}{per}")

    _KEYS = (("steady", "steady"), ("rms_over_mean", "rms_over_mean"),
             ("probe_rms_over_mean", "probe_rms_over_mean"),
             ("growth_rate", "growth_rate_per_s"), ("period", "period_s"), ("dt", "dt_s"),
             ("t_spinup", "spinup_s"), ("t_window", "window_s"), ("steps", "steps"),
             ("seconds", "seconds"), ("n_dofs", "n_dofs"), ("reason", "reason"), ("why", "why"),
             ("convection", "convection"), ("grad_div", "grad_div"), ("backflow", "backflow"),
             ("restarted", "restarted"))

    def to_dict(self) -> dict:
        """JSON-able, SI (the keys of a run's summary ``flow_time_resolved``)."""
        doc = {key: getattr(self, name) for name, key in self._KEYS}
        doc["backflow"] = list(self.backflow)
        return doc

    @classmethod
    def from_dict(cls, doc: dict) -> "TimeResolvedReport":
        """The report of :meth:`to_dict` (a flow-cache entry)."""
        r = cls(**{name: doc[key] for name, key in cls._KEYS})
        r.backflow = tuple(r.backflow)
        r.iterations = r.steps
        return r


def _land_scales(domain, stokes: FlowField) -> tuple[float, float]:
    """(the speed scale, m/s: the Stokes flow's largest, at most the Bernoulli speed
    sqrt(2Δp/ρ) of a pressure drive, which a jet's inertia does not let the flow exceed;
    land transit time L / U_mean with U_mean = 2/3 of it, s)."""
    from .solver import PressureDrive
    u = stokes.nodal_velocity()
    u_max = float(np.hypot(u[:, 0], u[:, 1]).max())
    if isinstance(stokes.drive, PressureDrive):
        u_max = min(u_max, math.sqrt(2.0 * abs(stokes.drive.delta_p) / stokes.fluid.rho))
    p = domain.params
    length = getattr(p, "land_length", None) or float(np.ptp(domain.vertices[:, 0]))
    u_mean = 2.0 * u_max / 3.0
    return u_max, float(length) / u_mean


def _probe(domain) -> tuple[float, float] | None:
    """The middle of the outlet chamber of a plain land (None: the scene has no such
    parameters; the verdict then rests on the outlet flow alone)."""
    p = domain.params
    if all(hasattr(p, k) for k in ("land_length", "chamber_length", "chamber_depth", "gap")):
        return (p.land_length + 0.5 * p.chamber_length, 0.5 * p.gap + 0.5 * p.chamber_depth)
    return None


@dataclass(frozen=True)
class IntegrationPlan:
    """The steps of a time integration, from the Stokes flow's scales (:func:`plan_integration`)."""

    dt: float              # s
    t_spinup: float        # s
    n_window: int          # steps in the window
    every: int             # steps between snapshots
    courant: float

    @property
    def t_end(self) -> float:
        return self.t_spinup + self.n_window * self.dt

    @property
    def steps(self) -> int:
        return int(math.ceil(self.t_end / self.dt - 1e-9))

    def wall_time(self) -> str:
        """The expected wall time, from :data:`SECONDS_PER_STEP`."""
        lo, hi = (self.steps * t / 60.0 for t in SECONDS_PER_STEP)
        return (f"about {lo:.2g}-{hi:.2g} min at {SECONDS_PER_STEP[0]:g}-{SECONDS_PER_STEP[1]:g} s "
                "per step on 2 cores for 15-35 k DOFs")

    def describe(self) -> str:
        return (f"{self.steps} steps of {self.dt:.3g} s (spin-up {self.t_spinup:.3g} s, window "
                f"{self.t_end - self.t_spinup:.3g} s, Courant number {self.courant:g})")


def plan_integration(domain, stokes: FlowField, *, courant: float = COURANT,
                     spinup: float = SPINUP_TRANSITS, window: float = WINDOW_TRANSITS,
                     snapshots: int = SNAPSHOTS) -> IntegrationPlan:
    """The step (``courant`` times the element size across the gap over the speed scale of
    :func:`_land_scales`), spin-up and window (in land transits) of :func:`integrate_scene`."""
    u_max, transit = _land_scales(domain, stokes)
    cells = max(1, int(getattr(domain.params, "cells_across_gap", 8)))
    dt = courant * (domain.length_scale / cells) / max(u_max, 1e-30)
    n_win = max(4, int(math.ceil(window * transit / dt)))
    return IntegrationPlan(dt=dt, t_spinup=spinup * transit, n_window=n_win,
                           every=max(1, n_win // max(1, snapshots)), courant=courant)


def restart_state(flow) -> np.ndarray | None:
    """The velocity coefficients a later integration of a neighbouring scene (the same mesh
    topology: a scene narrowed by a deposit) starts from: the last stored state of a
    time-integrated ``flow`` (its last snapshot, or the state it settled to), or None when
    ``flow`` was not integrated in time."""
    if not isinstance(getattr(flow, "report", None), TimeResolvedReport):
        return None
    if flow.snapshots is not None and len(flow.snapshots):
        return np.array(flow.snapshots.velocity[-1])
    return np.array(flow.velocity_coefficients)


def integrate_scene(domain, fluid, drive, *, courant: float = COURANT,
                    spinup: float = SPINUP_TRANSITS, window: float = WINDOW_TRANSITS,
                    snapshots: int = SNAPSHOTS, why: str = "", linear_solver: str = "auto",
                    start: FlowField | np.ndarray | None = None, convection: str = CONVECTION,
                    max_steps: int | None = None, progress=None, grad_div: float = GRAD_DIV,
                    backflow: tuple = BACKFLOW) -> FlowField:
    """The flow of ``domain`` by time integration from the Stokes flow, or from ``start`` (a
    FlowField of the same scene, or velocity coefficients on its space, such as
    :func:`restart_state`'s; the step and the transit time are still the Stokes flow's), as
    the module notes say; ``progress`` (callable(float)) is told the fraction
    of the integration done after every step. ``grad_div`` (in viscosities) and ``backflow``
    (open boundaries with the backflow term): the stabilisation of the scheme.

    Returns a :class:`FlowField` whose ``report`` is a :class:`TimeResolvedReport` and,
    when the flow is unsteady, whose coefficients are the window's mean and whose
    ``snapshots`` (:class:`~valvedep.flow.unsteady.SnapshotStore`, SI) the tracker follows.

    Raises
    ------
    SolverError
        When the integration would take more than ``max_steps`` steps (before it starts),
        or blows up (a non-finite state, or a window velocity above :data:`BLOWUP_SPEED`
        times the Stokes flow's largest).
    """
    from .solver import solve
    from .stability import scene_stability
    stokes = solve(domain, fluid, drive, navier_stokes=False, linear_solver=linear_solver)
    restarted = start is not None
    start = stokes.velocity_coefficients if start is None else getattr(
        start, "velocity_coefficients", start)
    if np.shape(start) != np.shape(stokes.velocity_coefficients):
        raise SolverError(f"the start of the time integration has {np.size(start)} velocity "
                          f"coefficients, the scene's space {stokes.velocity_coefficients.size}")
    plan = plan_integration(domain, stokes, courant=courant, spinup=spinup, window=window,
                            snapshots=snapshots)
    dt, t_spin, t_end, every = plan.dt, plan.t_spinup, plan.t_end, plan.every
    if max_steps is not None and plan.steps > max_steps:
        raise SolverError(
            f"integrating the flow in time would take {plan.describe()}, more than "
            f"numerics.unsteady_max_steps = {max_steps}; raise it to run it ({plan.wall_time()}; "
            f"docs/unsteady-flow.md)")
    t0 = time.perf_counter()
    res = scene_stability(domain, fluid, drive, np.asarray(start, float), dt=dt, t_end=t_end,
                          probe=_probe(domain), outlet="outlet", perturbation=0.0,
                          transient_fraction=t_spin / t_end, snapshot_every=every,
                          linear_solver=linear_solver, convection=convection,
                          grad_div=grad_div, backflow=tuple(backflow), progress=progress)
    seconds = time.perf_counter() - t0
    if progress is not None:
        progress(1.0)                      # the last step's time rounds to just below t_end
    snaps = res.snapshots
    # a blown-up state can stay finite: inertia only adds losses to the Stokes flow of the same
    # drive, so a window that reaches BLOWUP_SPEED times its largest velocity is not a flow
    peak = float(np.abs(snaps.velocity).max()) if len(snaps) else float("nan")
    stokes_peak = float(np.abs(stokes.velocity_coefficients).max())
    if not (np.isfinite(peak) and peak <= BLOWUP_SPEED * stokes_peak):
        raise SolverError(
            f"the time integration of the flow blew up (step {dt:.3g} s, Courant number "
            f"{courant:g}, {convection} convection: the window reaches {peak / stokes_peak:.3g} "
            f"times the Stokes flow's largest velocity); a smaller step does not always help "
            f"(docs/unsteady-flow.md, the worn land at 5 MPa)")
    report = TimeResolvedReport(
        steady=bool(res.stable), rms_over_mean=float(res.rms_over_mean),
        probe_rms_over_mean=float(res.probe_rms_over_mean), growth_rate=float(res.growth_rate),
        period=res.period, dt=dt, t_spinup=t_spin, t_window=t_end - t_spin,
        steps=int(res.info["steps"]), seconds=seconds, n_dofs=int(res.info["n_dofs"]),
        reason=res.reason, why=why, convection=convection, grad_div=float(grad_div),
        backflow=tuple(backflow), restarted=restarted, iterations=int(res.info["steps"]))
    if res.stable:
        u, p, kept = snaps.velocity[-1], snaps.pressure[-1], None
    else:
        u, p = snaps.velocity.mean(axis=0), snaps.pressure.mean(axis=0)
        kept = SnapshotStore(snaps.times - snaps.times[0], snaps.velocity, snaps.pressure,
                             (snaps.times[-1] - snaps.times[0]) + every * dt)
    return FlowField(domain=domain, fluid=fluid, drive=drive, velocity_coefficients=np.array(u),
                     pressure_coefficients=np.array(p), space=stokes.space, report=report,
                     info={"time_resolved": report.to_dict()}, snapshots=kept)
