"""Progress reports of a run on stderr: stage lines, and a bar (a terminal) or tenths (a log)."""

from __future__ import annotations

import sys


class Progress:
    """Stage and fraction reports: a tqdm bar on a terminal, plain lines otherwise (stderr);
    with ``stages`` False the fractions only (a service epoch: its minutes-long flow
    integration shows, its stages do not), their labels followed by ``suffix``."""

    def __init__(self, enabled: bool = True, stages: bool = True, suffix: str = ""):
        self.enabled = enabled
        self.stages = stages
        self.suffix = suffix
        self.tty = sys.stderr.isatty()
        self._bar = None
        self._last = -1

    def stage(self, name: str) -> None:
        if not (self.enabled and self.stages):
            return
        self.close()
        print(f"valvedep: {name}", file=sys.stderr, flush=True)

    def fraction(self, label: str, f: float) -> None:
        if not self.enabled:
            return
        label += self.suffix
        if self.tty:
            if self._bar is None:
                from tqdm import tqdm
                self._bar = tqdm(total=100, desc=label, file=sys.stderr, leave=False)
            self._bar.n = int(100 * f)
            self._bar.refresh()
        elif int(10 * f) > self._last:
            self._last = int(10 * f)
            print(f"valvedep: {label} {100 * f:.0f} %", file=sys.stderr, flush=True)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None
        self._last = -1
