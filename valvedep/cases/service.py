"""The service step of a run: the deposit in the clearance grown over service hours.

Epoch 0 is the run's first epoch (the clean clearance). Each later epoch narrows the clean
scene by the deposit profile reached (:func:`~valvedep.geometry.deposit.narrowed`), solves
its flow and tracks a window in it (:func:`~valvedep.cases.runner.track_epoch`, the same
parcels every epoch: common random numbers), and reads what the window left in the
clearance (:func:`~valvedep.coupling.capture.read_capture`). The integration itself (steps,
stops, replayed paths) is :mod:`valvedep.coupling.service`.

Results (the ``service`` section of ``summary.json``):

* the time series of the central path: hours, leakage, smallest local gap, deposit mass in
  the clearance, silt-lock force; the deposit profile along the clearance at every epoch;
* ``hours_to_leakage_loss`` at ``service.leakage_loss_first`` and ``leakage_loss_stop``,
  ``hours_to_stick`` (the gap closes somewhere, or the silt-lock force exceeds
  ``service.driving_force``) and ``stick_by``;
* ``sampling_95``: their 95 % interval over ``service.bootstrap`` bootstrap replicates of the
  parcels (Poisson(1) multiplicities) — sampling only;
* ``model_band``: the same at the ends of the colloid band (the oxidation model's low and
  high concentration; when ``colloid.concentration`` is auto) — the colloid weights scaled;
* ``capture``: per size class, the parcels deposited and trapped in the clearance in the
  first epoch, with their 95 % Wilson intervals.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np

from ..coupling.capture import by_material, by_parcel, read_capture
from ..coupling.service import (HOUR, Epoch, Layers, ServiceInputs, local_gap, next_step,
                                outcomes, replay, thickness_rate)
from ..coupling.spoolforce import FILM_MESH
from ..geometry.deposit import narrowed
from .scene import nominal_gap


def service_inputs(case, stations=None, leakage: float | None = None,
                   section_angles=None, capture=None, area=None) -> ServiceInputs:
    """The integration parameters of ``case.service`` (SI); with the clearance ``stations``,
    the film that adds the hydraulic-lock friction to the force to move the spool (an
    eccentric spool only; ``leakage``, m³/s, sets the pressure drop of a flow-rate drive);
    with the first window's ``capture`` and the stations' wall ``area`` as well, the silt
    cake at the entrance (:func:`entrance_cake`)."""
    sv = case.service
    inputs = ServiceInputs(horizon=sv.horizon, max_step_fraction=sv.max_step_fraction,
                         leakage_losses=(sv.leakage_loss_first, sv.leakage_loss_stop),
                         stroke_period=math.inf if sv.dwelling else sv.stroke_period,
                         driving_force=sv.driving_force,
                         packing_fraction=case.output.packing_fraction, max_epochs=sv.max_epochs,
                         spool_film=None if stations is None else
                         spool_film(case, stations, leakage, section_angles))
    if capture is None or stations is None or area is None:
        return inputs
    return replace(inputs, cake=entrance_cake(case, capture, stations, area, inputs.stroke_period))


def entrance_cake(case, capture, stations, area, stroke_period: float):
    """The :class:`~valvedep.coupling.cake.EntranceCake` of the particles ``capture`` blocked
    in front of the clearance, or None: ``service.entrance_cake = "off"``, nothing blocked, or
    a flow-rate drive (whose leakage the cake cannot change: it raises the pressure drop)."""
    from ..coupling.cake import EntranceCake
    from .flowcache import fluid_of
    from .scene import estimate_case
    sv = case.service
    volume, surface = capture.entrance_rates()
    if sv.entrance_cake == "off" or case.drive.flow_rate is not None or volume <= 0.0:
        return None
    d32 = 6.0 * volume / surface
    dx0 = stations.edges[1] - stations.edges[0]
    g = estimate_case(case, float(stations.gap[0])).geometry
    return EntranceCake(volume_rate=volume, sauter_diameter=d32,
                        perimeter=float(area[1, 0] / dx0), porosity=sv.cake_porosity,
                        sector=math.radians(sv.cake_sector),
                        core=0.5 * float(stations.gap[0]), core_particle=sv.cake_core == "particle",
                        depth=float(g.chamber_depth), length=float(g.chamber_length),
                        stroke_period=stroke_period,
                        drive=case.drive.pressure_drop / fluid_of(case).mu)


def spool_film(case, stations, leakage: float | None = None, section_angles=None):
    """The :class:`~valvedep.coupling.spoolforce.SpoolFilm` of ``case`` on its clearance
    ``stations``, or None for a concentric spool (no lateral force, nothing to solve)."""
    from ..coupling.spoolforce import SpoolFilm
    from .flowcache import fluid_of
    g = case.geometry
    if g.eccentricity == 0.0:
        return None
    mu = fluid_of(case).mu
    film = SpoolFilm(g.spool_radius, stations.edges, stations.centres, stations.gap,
                     g.eccentricity, math.radians(g.eccentricity_angle), mu, 1.0,
                     case.service.spool_friction, section_angles)
    dp = case.drive.pressure_drop
    if case.drive.flow_rate is not None and leakage:
        # the film is linear in Δp: the pressure drop that carries the leakage of the run
        from ..flow.lubrication import solve_film
        n_theta, n_z = FILM_MESH
        q1 = solve_film(film.film(np.zeros((2, stations.n))), mu, 1.0, n_theta=n_theta, n_z=n_z).leakage
        dp = abs(leakage) / q1
    return replace(film, delta_p=float(dp))


def station_areas(domain, stations) -> np.ndarray:
    """(2, n) wall area of each station on the spool and the sleeve side, m²."""
    dx = np.diff(stations.edges)
    if domain.axisymmetric:
        return np.stack([2 * np.pi * stations.y_bottom * dx, 2 * np.pi * stations.y_top * dx])
    return np.stack([domain.width * dx, domain.width * dx])


def read_window(tracked, stations, ids=None):
    """The :class:`~valvedep.coupling.capture.Capture` of one tracked window (or batch),
    ``ids`` its parcels' ids in the window."""
    from ..coupling.siltlock import shear_strength
    res = tracked.passes.result
    mats = tracked.sources.parcels.materials
    strength = np.array([shear_strength(m) for m in mats])[res.particles.material]
    return read_capture(res.particles, res.weight, tracked.sources.window, tracked.scene.domain,
                        stations, strength, ids)


@dataclass(frozen=True)
class FittingParcels:
    """Selects the parcels no larger than ``largest_gap`` (m): those that can enter the
    clearance."""

    largest_gap: float

    def __call__(self, parcels) -> np.ndarray:
        return np.flatnonzero(parcels.diameter <= self.largest_gap)


def run_service(case, first, progress, timings: dict, use_cache: bool, executor=None):
    """The service integration after the first epoch ``first`` (an EpochResult); returns it
    with the ``service`` section in its summary."""
    from .passes import PassCheckpoints
    from .progress import Progress
    from .runner import track_epoch
    base = first.tracked.scene.domain
    gap = nominal_gap(case)
    stations = first.tracked.stations      # those the first window's capture was read on
    area = station_areas(base, stations)
    inputs = service_inputs(case, stations, abs(first.flow.leakage_flow_rate()),
                            capture=first.tracked.capture, area=area)
    H = stations.gap
    epochs = [Epoch(0.0, np.zeros((2, stations.n)), abs(first.flow.leakage_flow_rate()),
                    first.tracked.capture)]
    # Later epochs track only the parcels that fit into the clearance (d <= max H): the others
    # cannot deposit or be trapped in it, whatever the deposit (read_capture leaves them out).
    entering = FittingParcels(float(H.max()))
    t, ended, flow = 0.0, "epochs", first.flow
    grown, removed = [], []              # growth time per epoch (s); what each epoch's shear removed
    progress.stage(f"service life: growing the deposit in the clearance to {inputs.horizon / HOUR:g} h "
                   f"in epochs, each changing no gap by more than {inputs.max_step_fraction:.0%}")
    while True:
        e = epochs[-1]
        layers = Layers(epochs, stations, area, inputs.packing_fraction)
        layers.enter(len(epochs) - 1)
        layers.T[:len(grown)] = grown
        current = layers.deposit()       # the epoch's deposit less what its shear removed
        if len(epochs) > 1 and e.removes:
            removed.append(_removed_fraction(e, current, area))
        rate = layers.rates[-1]
        if e.leakage <= (1.0 - inputs.leakage_losses[-1]) * epochs[0].leakage:
            ended = "leakage"
            break
        if t >= inputs.horizon * (1 - 1e-12):
            ended = "horizon"
            break
        dt, closes = next_step(H, current, rate, t, inputs)
        layers.T[-1] += dt
        grown = list(layers.T)
        deposit, t = layers.deposit(), t + dt
        if closes:
            ended = "closed"
            break
        if not np.any(rate > 0):      # nothing grows: the state at the horizon is this one
            epochs.append(Epoch(t, deposit, e.leakage, e.capture))
            continue
        if len(epochs) >= inputs.max_epochs:
            break
        t0 = time.perf_counter()
        domain = narrowed(base, stations, deposit[0], deposit[1])
        quiet_epoch = Progress(progress.enabled, stages=False,
                               suffix=f" (service epoch {len(epochs)})")
        tracked = track_epoch(case, gap, 0, quiet_epoch, timings, use_cache,
                              PassCheckpoints(None, False, None, len(epochs), gap), domain=domain,
                              quiet=True, select=entering, warm=flow, stations=stations,
                              executor=executor)
        flow = tracked.passes.flow
        capture = tracked.capture.within(epochs[0].capture)
        epochs.append(Epoch(t, deposit, abs(tracked.passes.flow.leakage_flow_rate()), capture,
                            _removals(tracked.passes.model, epochs, domain, stations, base)))
        progress.stage(f"service epoch {len(epochs) - 1} (of at most {inputs.max_epochs - 1}): "
                       f"{t / HOUR:.4g} h, smallest gap {local_gap(H, deposit).min() * 1e6:.3g} um, "
                       f"leakage {epochs[-1].leakage / epochs[0].leakage:.1%} of the clean one "
                       f"({time.perf_counter() - t0:.1f} s)")
    section = _section(case, epochs, stations, area, inputs, ended, first)
    section["removed_by_later_flow"] = removed
    summary = dict(first.summary, service=section, hours_to_stick=section["hours_to_stick"],
                   hours_to_leakage_loss=section["hours_to_leakage_loss"],
                   hours_to_first_leakage_loss=next(iter(section["hours_to_leakage_loss"].values())))
    return replace(first, summary=summary, service=(stations, epochs, section))


def _removals(model, epochs, domain, stations, clean) -> dict:
    """For each earlier epoch e: which rows of its capture the shear of the flow just solved
    on ``domain`` removes (:meth:`~valvedep.coupling.adjudicate.ContactModel.removes_deposits`
    at each row's place on the narrowed walls)."""
    from ..coupling.capture import deposit_contacts
    out = {}
    for e, ep in enumerate(epochs):
        cap = ep.capture
        if len(cap.dep_index):
            points, normals = deposit_contacts(cap, domain, stations, clean)
            i = cap.dep_index
            out[e] = model.removes_deposits(points, normals, cap.material[i], cap.diameter[i])
    return out


def _removed_fraction(epoch, left: np.ndarray, area: np.ndarray) -> dict:
    """What an epoch's shear took of the deposit its flow was solved on: the hours, the
    rows of the earlier captures that fail its shear (those gone already included) and the
    removed fraction of the deposit volume."""
    before = float(np.sum(epoch.deposit * area))
    return {"hours": epoch.time / HOUR,
            "rows_failing_its_shear": int(sum(int(r.sum()) for r in epoch.removes.values())),
            "fraction_of_deposit": (before - float(np.sum(left * area))) / before if before > 0 else 0.0}


def hours_text(h, horizon_h: float, unit: str = " h") -> str:
    """Service hours for people: ``h`` (None or inf: beyond the horizon, "> horizon")."""
    return f"{h:.4g}{unit}" if h is not None and math.isfinite(h) else f"> {horizon_h:g}{unit}"


def describe_service(sv: dict) -> list[str]:
    """The service section in a few lines for the terminal (values may be None: beyond)."""
    hz = sv["settings"]["horizon_h"]
    val = lambda v: math.inf if v is None else v  # noqa: E731
    loss = ", ".join(f"{k} at {hours_text(val(v), hz)}" for k, v in sv["hours_to_leakage_loss"].items())
    lines = [f"service: leakage loss {loss}; stick {hours_text(val(sv['hours_to_stick']), hz)}"
             f" ({sv['stick_by']}); {sv['epochs']} epochs, ended by {sv['ended']}"]
    if "lateral_force_N" in sv:
        F, move = np.asarray(sv["lateral_force_N"]), np.asarray(sv["force_to_move_N"])
        lines.append(f"  hydraulic lock: lateral film force {F[0]:.3g} N clean, {F[-1]:.3g} N at the "
                     f"end (> 0 towards the sleeve); force to move the spool at most {move.max():.3g} N")
    cake = sv.get("entrance_cake") or {}
    if cake.get("model", "none") != "none":
        fill = cake["hours_to_fill_chamber"]
        lines.append(f"  entrance silt cake: leakage x {cake['leakage_factor'][-1]:.3g} at the end "
                     f"(d32 {cake['sauter_diameter_m'] * 1e6:.3g} um, porosity {cake['porosity']:g})"
                     + (f"; it fills the scene's chamber after {hours_text(fill, hz)} of dwell, "
                        "beyond which it lies outside the scene" if math.isfinite(fill) else ""))
    if sv.get("extrapolated"):
        lines.append(f"  ({', '.join(sv['extrapolated'])}: beyond the last tracked epoch at "
                     f"{sv['tracked_until_h']:.4g} h, extrapolated with its capture)")
    s95 = sv.get("sampling_95") or {}
    if s95:
        iv = lambda p: f"{hours_text(val(p[0]), hz)} .. {hours_text(val(p[1]), hz)}"  # noqa: E731
        lines.append("  95 % sampling interval: " + ", ".join(
            f"leakage loss {k} {iv(v)}" for k, v in s95["hours_to_leakage_loss"].items())
            + f"; stick {iv(s95['hours_to_stick'])}")
    for name, ends in (sv.get("model_band") or {}).items():
        parts = [f"{end}: " + ", ".join(f"{k} at {hours_text(val(v), hz)}"
                                        for k, v in r["hours_to_leakage_loss"].items())
                 for end, r in ends.items()]
        lines.append(f"  {name} band: " + "; ".join(parts))
    return lines


def _section(case, epochs, stations, area, inputs, ended, first) -> dict:
    """The ``service`` section of the summary (module docstring)."""
    path = replay(epochs, stations, area, inputs)
    tracked_until = epochs[-1].time if ended in ("leakage", "epochs") else math.inf
    central = outcomes(path, inputs, tracked_until)
    t, dep, q, force = path.arrays()
    mass_per_vol = first.tracked.sources.parcels.density[0] * inputs.packing_fraction
    out = {
        "hours": t / HOUR, "leakage_m3_per_s": q,
        "min_gap_m": [float(local_gap(stations.gap, d).min()) for d in dep],
        "deposit_mass_kg": [float(np.sum(d * area) * mass_per_vol) for d in dep],
        "silt_lock_force_N": np.asarray(path.silt) if path.lateral else force,
        **central, "ended": ended, "path_ended": path.ended, "epochs": len(epochs),
        "tracked_until_h": epochs[-1].time / HOUR,
        "profile": {"x_m": stations.centres, "clean_gap_m": stations.gap,
                    "hours": [e.time / HOUR for e in epochs],
                    "spool_m": [e.deposit[0] for e in epochs],
                    "sleeve_m": [e.deposit[1] for e in epochs]},
        "capture": epochs[0].capture.per_class(),
        "max_deposit_rate_m_per_h": float(thickness_rate(
            epochs[0].capture.deposit_volume_rate(stations), area, inputs.packing_fraction).max() * HOUR),
        "entrance_blocked_per_s": epochs[0].capture.entrance_blocked,
        "settings": {"horizon_h": inputs.horizon / HOUR, "max_step_fraction": inputs.max_step_fraction,
                     "stroke_period_s": inputs.stroke_period, "driving_force_N": inputs.driving_force,
                     "packing_fraction": inputs.packing_fraction, "stations": stations.n},
    }
    if path.lateral:
        out.update(_spool_force_series(path, inputs))
    out["entrance_cake"] = _cake_section(case, inputs.cake, path)
    out["sampling_95"] = _bootstrap(case, epochs, stations, area, inputs)
    out["model_band"] = _bands(case, epochs, stations, area, inputs)
    return out


def _cake_section(case, cake, path) -> dict:
    """The entrance cake of the central path: its parameters and its leakage factor."""
    if cake is None:
        why = ("service.entrance_cake = off" if case.service.entrance_cake == "off" else
               "a flow-rate drive: the cake would raise the pressure drop, not lower the leakage"
               if case.drive.flow_rate is not None else "no particle was blocked in front of the clearance")
        return {"model": "none", "why": why}
    t_end = path.time[-1]
    return {"model": case.service.entrance_cake,
            "solid_volume_rate_m3_per_s": cake.volume_rate, "sauter_diameter_m": cake.sauter_diameter,
            "porosity": cake.porosity, "permeability_m2": cake.permeability,
            "sector_deg": math.degrees(cake.sector), "core_m": cake.r0,
            "chamber_depth_m": cake.depth, "perimeter_m": cake.perimeter,
            "chamber_length_m": cake.length, "hours_to_fill_chamber": cake.filled() / HOUR,
            "radius_at_end_m": cake.radius(t_end), "leakage_factor": np.asarray(path.cake),
            "meaning": "leakage with the cake over leakage without it, at each state; the cake "
                       "holds what was blocked since the last stroke (coupling/cake.py)"}


def _cake_alternatives(case, cake) -> dict:
    """The other defensible choices of the entrance cake (:mod:`valvedep.coupling.cake`),
    each a change of the central cake (None: no cake)."""
    from ..coupling.cake import POROSITY_BAND
    alt = {f"porosity {p:g}": replace(cake, porosity=p) for p in POROSITY_BAND}
    alt["core " + ("half-gap" if cake.core_particle else "particle")] = \
        replace(cake, core_particle=not cake.core_particle)
    other = 90.0 if case.service.cake_sector == 180.0 else 180.0   # the corner or a flat face
    alt[f"sector {other:g} deg"] = replace(cake, sector=math.radians(other))
    alt["no cake"] = None
    return alt


def _spool_force_series(path, inputs) -> dict:
    """The hydraulic-lock part of the force to move the spool along the central path."""
    lateral = np.asarray(path.lateral)
    film = inputs.spool_film
    return {"lateral_force_N": lateral,
            "friction_force_N": np.array([film.friction_force(f) for f in lateral]),
            "force_to_move_N": np.asarray(path.force),
            "spool_film": {"eccentricity": film.eccentricity,
                           "eccentricity_angle_deg": math.degrees(film.eccentricity_angle),
                           "end_clearances_m": list(film.end_clearances()),
                           "delta_p_Pa": film.delta_p, "spool_friction": film.friction,
                           "leakage_ratio_film": _film_leakage_ratio(film),
                           "mesh": list(FILM_MESH),
                           "meaning": "force to move = silt lock + spool_friction * max(lateral, 0); "
                                      "lateral > 0 pushes the spool to the sleeve (hydraulic lock)"}}


def _film_leakage_ratio(film) -> float:
    """Q(ε)/Q(0) of the clean film: how much more the eccentric spool leaks than the concentric
    section model of one section says (1 + 1.5 ε² for a straight land)."""
    from ..flow.lubrication import solve_film
    clean = np.zeros((2, len(film.centres)))
    q = [solve_film(f, film.viscosity, film.delta_p, n_theta=FILM_MESH[0], n_z=FILM_MESH[1]).leakage
         for f in (film.film(clean), replace(film, eccentricity=0.0).film(clean))]
    return float(q[0] / q[1])


def _interval(values: list) -> list:
    v = np.sort(np.asarray(values, float))
    if len(v) == 0:
        return [math.nan, math.nan]
    return [float(np.quantile(v, 0.025, method="inverted_cdf")),
            float(np.quantile(v, 0.975, method="inverted_cdf"))]


def _bootstrap(case, epochs, stations, area, inputs) -> dict:
    """95 % intervals of the outcomes over Poisson(1) bootstrap replicates of the parcels."""
    B = case.service.bootstrap
    if B <= 0:
        return {}
    rng = np.random.default_rng([case.numerics.seed, 17])
    n = epochs[0].capture.n_parcels
    ids = np.unique(np.concatenate([e.capture.parcel for e in epochs]))
    rows = [outcomes(replay(epochs, stations, area, inputs, by_parcel(ids, poisson_at(rng, n, ids))),
                     inputs) for _ in range(B)]
    out = {"replicates": B, "meaning": "sampling only: parcels resampled, the model fixed",
           "hours_to_stick": _interval([r["hours_to_stick"] for r in rows]),
           "hours_to_leakage_loss": {k: _interval([r["hours_to_leakage_loss"][k] for r in rows])
                                     for k in rows[0]["hours_to_leakage_loss"]}}
    return out


def _bands(case, epochs, stations, area, inputs) -> dict:
    """Outcomes at the ends of the colloid band (colloid weights scaled) and, with solid
    contamination, for the other extrapolations of its counts below the smallest coded size
    (debris weights reweighted by :meth:`~valvedep.particles.sources.debris.CumulativeCounts.weight_ratio`)."""
    from ..particles.sources.debris import BELOW_MODES
    from .band import colloid_band
    from .sources import debris_counts
    ends = colloid_band(case)
    out = {}
    if ends is not None and ends[1] > 0:
        out["colloid"] = {name: outcomes(replay(epochs, stations, area, inputs,
                                                by_material(0, c / ends[1])), inputs)
                          for name, c in (("low", ends[0]), ("high", ends[2]))}
    if inputs.cake is not None:
        out["entrance_cake"] = {name: outcomes(replay(epochs, stations, area, replace(inputs, cake=c)), inputs)
                                for name, c in _cake_alternatives(case, inputs.cake).items()}
    counts = debris_counts(case)
    if counts is not None:
        out["below_4um"] = {}
        for mode in BELOW_MODES:
            if mode == case.debris.below_4um:
                continue
            factor = _debris_ratio(counts, case.debris.below_4um, mode)
            out["below_4um"][mode] = outcomes(replay(epochs, stations, area, inputs, factor), inputs)
    return out


def _debris_ratio(counts, central: str, mode: str):
    """A ``factor``: debris rows reweighted from the ``central`` extrapolation below 4 µm(c)
    to ``mode``'s, the colloid rows by 1."""
    def factor(cap):
        f = np.ones(len(cap.weight))
        debris = cap.material == 1
        f[debris] = counts.weight_ratio(cap.diameter[debris], central, mode)
        return f
    return factor


#: Poisson multiplicities are drawn in chunks of this many parcels (bounded memory).
_CHUNK = 1 << 20


def poisson_at(rng: np.random.Generator, n: int, ids: np.ndarray) -> np.ndarray:
    """Poisson(1) multiplicities of the parcels ``ids`` (sorted) out of one draw for all ``n``
    parcels of the window — the same numbers as ``rng.poisson(1.0, n)[ids]``, drawn in chunks
    so that memory does not grow with ``n``."""
    out = np.empty(len(ids))
    for lo in range(0, n, _CHUNK):
        hi = min(n, lo + _CHUNK)
        draw = rng.poisson(1.0, hi - lo)
        a, b = np.searchsorted(ids, [lo, hi])
        out[a:b] = draw[ids[a:b] - lo]
    return out
