"""Checkpoints of a running case: the coupled loop's state in HDF5, atomically replaced.

A checkpoint holds the state of one tracking pass (epoch, two-way iteration) after a window,
under a key that also fixes the case, the parcel count and the seed; ``valvedep run --resume``
recomputes everything deterministic before that pass (mesh, cached flow, injection from the
seed) and continues the pass from the stored window, so the final results are identical to an
uninterrupted run. A completed run removes its checkpoint.
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

CHECKPOINT_NAME = "checkpoint.h5"


def case_key(case) -> str:
    doc = {f: asdict(getattr(case, f)) for f in ("geometry", "drive", "fuel", "colloid", "debris",
                                                 "physics", "numerics", "output")}
    doc["name"] = case.name
    return hashlib.sha256(json.dumps(doc, sort_keys=True, default=str).encode()).hexdigest()[:24]


class Checkpointer:
    """Writes the loop state every ``interval`` seconds of wall time (0: every window)."""

    def __init__(self, folder: Path, case, interval: float):
        self.path = Path(folder) / CHECKPOINT_NAME
        self.base = case_key(case)
        self.interval = interval
        self._last = time.monotonic()

    def callback(self, epoch: int, iteration: int):
        key = f"{self.base}:{epoch}:{iteration}"

        def write(state: dict) -> None:
            now = time.monotonic()
            if self.interval > 0 and now - self._last < self.interval:
                return
            self._last = now
            self._write(key, state)
        return write

    def _write(self, key: str, state: dict) -> None:
        import h5py
        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_name(f".{self.path.name}.{os.getpid()}.tmp")
        with h5py.File(tmp, "w") as f:
            f.attrs["key"] = key
            f.attrs["window"] = int(state["window"])
            f.attrs["injected"] = int(state["injected"])
            f.attrs["stats"] = json.dumps(state["stats"])
            for name, value in state.items():
                if isinstance(value, np.ndarray):
                    f.create_dataset(name, data=value)
        os.replace(tmp, self.path)

    def load(self, epoch: int, iteration: int) -> dict | None:
        """The stored state of this pass, or None."""
        import h5py
        if not self.path.is_file():
            return None
        key = f"{self.base}:{epoch}:{iteration}"
        with h5py.File(self.path, "r") as f:
            if f.attrs.get("key") != key:
                return None
            state = {name: f[name][()] for name in f}
            state["window"] = int(f.attrs["window"])
            state["injected"] = int(f.attrs["injected"])
            state["stats"] = json.loads(f.attrs["stats"])
        return state

    def stored_pass(self):
        """(epoch, iteration) of the stored checkpoint if it belongs to this case, else None."""
        import h5py
        if not self.path.is_file():
            return None
        with h5py.File(self.path, "r") as f:
            key = str(f.attrs.get("key", ""))
        base, _, rest = key.partition(":")
        if base != self.base:
            return None
        epoch, _, iteration = rest.partition(":")
        return int(epoch), int(iteration)

    def remove(self) -> None:
        try:
            self.path.unlink()
        except FileNotFoundError:
            pass
