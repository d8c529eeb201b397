"""Which parcel–parcel contacts in the section are real collisions.

A parcel k stands for ``weight[k]`` real particles, spread over the out-of-plane width W of
the two-dimensional scene (planar: ``Domain.width``; axisymmetric: the circumference 2πr at
the contact point). Two parcels that touch in the section have real particles that meet only
if they also overlap out of the plane: one real particle of parcel i meets on average

    n̄ = w_j (d_i + d_j) / W

particles of parcel j. The contact is taken as a real collision with probability

    p = 1 − exp(−n̄),   n̄ computed with w = max(w_i, w_j),

the probability that a particle of the lighter parcel meets at least one of the heavier; the
adjudicated outcome (stick, agglomerate, rebound) then applies to both parcels whole, which
is exact for equal weights and over-involves the heavier parcel otherwise. Otherwise the
contact is ``PASS``: the two go through each other unchanged. A hit on a deposited parcel is
treated alike, with the deposit's weight. Geometric contacts between single parcels are
thus thinned to the real collision rate (for parcels of less than one real particle, as in
short runs at mg/L concentrations, almost all of them pass).

The random number of a contact is a hash of (seed, the two parcel indices, the bits of the
contact time): no generator state, so a resumed run draws the same numbers and the order in
which events are adjudicated does not matter.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..particles.tracker import EV_PAIR

_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_GOLDEN = np.uint64(0x9E3779B97F4A7C15)


def _mix(z: np.ndarray) -> np.ndarray:
    """The splitmix64 finaliser (uint64 → well-mixed uint64; wraps modulo 2⁶⁴)."""
    z = (z ^ (z >> np.uint64(30))) * _M1
    z = (z ^ (z >> np.uint64(27))) * _M2
    return z ^ (z >> np.uint64(31))


def uniform_hash(seed: int, i: np.ndarray, j: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Deterministic uniform numbers in [0, 1), one per (i, j, t), symmetric in i and j."""
    lo = np.minimum(i, j).astype(np.uint64)
    hi = np.maximum(i, j).astype(np.uint64)
    bits = np.ascontiguousarray(t, dtype=np.float64).view(np.uint64)
    with np.errstate(over="ignore"):
        z = _mix(np.uint64(seed) * _GOLDEN + np.uint64(1))
        z = _mix(z ^ (lo * _GOLDEN))
        z = _mix(z ^ (hi + _GOLDEN))
        z = _mix(z ^ bits)
    return (z >> np.uint64(11)).astype(np.float64) * (1.0 / 9007199254740992.0)


@dataclass(frozen=True)
class PairAcceptance:
    """Thins the tracker's parcel–parcel contacts to real collisions (module docstring).

    axisymmetric : the scene is r–z (W = 2π r at the contact), else planar with W = width
    width : out-of-plane width of a planar scene, m
    seed : the run's seed
    """

    axisymmetric: bool
    width: float
    seed: int

    def probability(self, events: np.ndarray, ps, weight: np.ndarray) -> np.ndarray:
        """Probability that each event is a real collision (1 for wall contacts)."""
        p = np.ones(len(events))
        pair = events["kind"] == EV_PAIR
        if not pair.any():
            return p
        i, j = events["i"][pair], events["j"][pair]
        if self.axisymmetric:
            W = 2.0 * np.pi * np.maximum(events["y"][pair], 0.0)
        else:
            W = np.full(int(pair.sum()), float(self.width))
        w = np.maximum(weight[i], weight[j])
        reach = ps.diameter[i] + ps.diameter[j]
        with np.errstate(divide="ignore", invalid="ignore"):
            nbar = np.where(W > 0.0, w * reach / W, np.inf)
        p[pair] = -np.expm1(-nbar)
        return p

    def __call__(self, events: np.ndarray, ps, weight: np.ndarray) -> np.ndarray:
        """True for the events that are real collisions (always for wall contacts)."""
        u = uniform_hash(self.seed, events["i"], events["j"], events["time"])
        return u < self.probability(events, ps, weight)
