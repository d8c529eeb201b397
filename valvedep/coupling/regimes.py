"""Dimensionless numbers of a scene, and what they allow the run to leave out.

Before a run the case's numbers are estimated from the lubrication solution of the clearance
(mean gap velocity U = h²Δp/(12 μ L) for a pressure drive, Q/(w h) for a flow-rate drive),
the size distribution and the concentration. A term is left out when its estimated relative
effect is below :data:`NEGLIGIBLE` (1 %), and the estimate is reported as the error of leaving
it out. Every choice can be forced in the case file (``[physics]``).

* Navier–Stokes: inertia changes the leakage of a land by about Re·h/L (entrance loss);
  Stokes is used when Re_gap·h/L < 1 % (and Re_gap < 1).
* Saffman lift / Stokes drag ≈ (6.46/6π) a sqrt(G/ν) (Saffman 1965) with the wall shear rate
  G = 6U/h, for the D50-by-number particle; off below 1 %.
* Added mass and pressure-gradient forces scale with ρ_f/ρ_p (Maxey & Riley 1983); off below 1 %
  (never, for gum in fuel: ρ_f/ρ_p ≈ 0.65).
* Particle–particle contacts: the expected number of real shear-induced collisions in the
  clearance, N = ½ Σ_kl n_k n_l (4/3) G (r_k + r_l)³ V_gap t_gap (Smoluchowski 1917), over the
  parcels' real number densities, with the gap volume V_gap = P h L and the transit time
  t_gap = L/U (the chambers' shear is smaller by (h/H)²); off when N < 1. When on, parcels
  collide geometrically with each other: exact for unit weights (dense scenes), an
  approximation otherwise.
* Two-way coupling: the particles' mass loading C/ρ_f bounds their drag reaction relative to the
  fluid momentum; off below 1 %.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

NEGLIGIBLE = 0.01


@dataclass
class Regime:
    """Numbers of a scene and the decisions drawn from them."""

    numbers: dict = field(default_factory=dict)
    decisions: dict = field(default_factory=dict)   # name -> (on, reason)

    def lines(self) -> list[str]:
        out = []
        for name, (on, why) in self.decisions.items():
            out.append(f"{name}: {'on' if on else 'OFF'} — {why}")
        return out


def gap_velocity(case, mu: float) -> float:
    """Mean clearance velocity U, m/s (lubrication estimate)."""
    g, d = case.geometry, case.drive
    if d.flow_rate is not None:
        w = 2 * math.pi * g.spool_radius
        return abs(d.flow_rate) / (w * g.gap)
    return g.gap**2 * d.pressure_drop / (12.0 * mu * g.land_length) + 0.5 * abs(d.spool_velocity)


def decide(case, rho_f: float, mu: float, rho_p: float, parcels_d: np.ndarray,
           parcels_n: np.ndarray, fluid_volume: float, concentration: float) -> Regime:
    """Estimate the numbers and decide each optional term (forced values win)."""
    g, ph = case.geometry, case.physics
    U = gap_velocity(case, mu)
    h, L = g.gap, g.land_length
    Re = rho_f * U * h / mu
    G = 6.0 * U / h
    nu = mu / rho_f
    # number-median colloid
    order = np.argsort(parcels_d)
    cum = np.cumsum(parcels_n[order])
    d50n = float(parcels_d[order][np.searchsorted(cum, 0.5 * cum[-1])]) if len(cum) and cum[-1] > 0 else 1e-6
    a = 0.5 * d50n
    lift_ratio = 6.46 / (6 * math.pi) * a * math.sqrt(G / nu) if G > 0 else 0.0
    am_ratio = rho_f / rho_p
    stokes = {f"St_{q}": rho_p * (dq) ** 2 * U / (18.0 * mu * h)
              for q, dq in (("d10", 1.801e-6), ("d50", 12.359e-6), ("d90", 52.244e-6))}
    n_k = parcels_n / fluid_volume if fluid_volume > 0 else np.zeros_like(parcels_n)
    r = 0.5 * parcels_d
    if len(r) > 3000:   # a subsample keeps the double sum O(10^7)
        idx = np.random.default_rng(0).choice(len(r), 3000, replace=False)
        scale = len(r) / 3000
        r, n_k = r[idx], n_k[idx] * scale
    beta = 4.0 / 3.0 * G * (r[:, None] + r[None, :]) ** 3
    gap_volume = 2 * math.pi * g.spool_radius * h * L
    collisions = 0.5 * float(np.sum(n_k[:, None] * n_k[None, :] * beta)) * gap_volume * (L / U if U > 0 else 0.0)
    loading = concentration / rho_f
    volume_fraction = concentration / rho_p
    settling = (rho_p - rho_f) * 9.80665 * (2 * a) ** 2 / (18 * mu)
    reg = Regime(numbers=dict(gap_velocity=U, gap_reynolds=Re, shear_rate=G, lift_to_drag=lift_ratio,
                              added_mass_ratio=am_ratio, expected_collisions=collisions,
                              mass_loading=loading, volume_fraction=volume_fraction,
                              gravity_to_drag=settling / U if U > 0 else math.inf,
                              d50_by_number=d50n, **stokes))

    def choose(name, forced, on_auto, why_on, why_off):
        if forced != "auto":
            reg.decisions[name] = (bool(forced), "forced in the case file")
        elif not ph.auto:
            reg.decisions[name] = (True, "physics.auto = false: everything on")
        else:
            reg.decisions[name] = (on_auto, why_on if on_auto else why_off)

    choose("navier_stokes", ph.navier_stokes, not (Re * h / L < NEGLIGIBLE and Re < 1.0),
           f"Re_gap = {Re:.3g}: inertia changes the leakage by about Re h/L = {Re * h / L:.1%}",
           f"Re_gap = {Re:.3g}: Stokes, error about Re h/L = {Re * h / L:.2%}")
    choose("lift", ph.lift, lift_ratio >= NEGLIGIBLE,
           f"Saffman lift is {lift_ratio:.1%} of drag for the median colloid",
           f"Saffman lift is {lift_ratio:.2%} of drag: left out")
    choose("added_mass", ph.added_mass, am_ratio >= NEGLIGIBLE,
           f"rho_f/rho_p = {am_ratio:.2f}: added mass and pressure gradient kept",
           f"rho_f/rho_p = {am_ratio:.2g}: left out")
    choose("particle_contacts", ph.particle_contacts, collisions >= 1.0,
           f"{collisions:.3g} real collisions expected in the run",
           f"{collisions:.2g} real collisions expected in the run (< 1): left out")
    choose("two_way", ph.two_way, loading >= NEGLIGIBLE,
           f"mass loading {loading:.2g}: drag reaction on the flow kept",
           f"mass loading {loading:.2g}: the drag reaction changes the flow by < {max(loading, 1e-12):.1g}")
    return reg
