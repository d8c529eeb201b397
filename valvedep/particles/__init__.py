"""Materials, contact mechanics and the adhesion criterion, size distributions, and the numba
Lagrangian tracker.

The tracker's public names are importable from here (loaded on first use, so that importing
the criterion does not import the tracker kernels)::

    from valvedep.particles import ParticleSet, Tracker, TrackerOptions, EVENT_DTYPE
"""

from importlib import import_module

_LAZY = {
    "ParticleSet": "state", "ACTIVE": "state", "DEPOSITED": "state", "AGGLOMERATED": "state",
    "BLOCKED": "state", "ESCAPED": "state", "ERROR": "state", "STATUS_NAMES": "state",
    "REASON_NAMES": "state",
    "Tracker": "tracker", "TrackerOptions": "tracker", "EVENT_DTYPE": "tracker",
    "REBOUND": "tracker", "STICK": "tracker", "PASS": "tracker", "EV_WALL": "tracker",
    "EV_PAIR": "tracker",
}

__all__ = sorted(_LAZY)


def __getattr__(name):
    if name in _LAZY:
        return getattr(import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
