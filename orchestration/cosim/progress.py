"""One progress bar for every long command: runs, compare, sweeps, animations."""
from __future__ import annotations

import sys
import time
from typing import Optional, TextIO

from orchestration.cosim.observers import Observer, RunInfo
from orchestration.cosim.results import Results


class Progress(Observer):
    """A one-line progress bar on stderr, shown on a terminal once the work has taken a second.

    ``progress(done, total)`` updates it (``done`` in ``unit``: simulated seconds of a run,
    frames of an animation, runs of a sweep); a log file gets no carriage returns.  It is also
    an observer of a run: every simulated second it shows the time reached against the run's
    horizon, and it closes itself at the end of the run.
    """

    def __init__(self, label: str, stream: Optional[TextIO] = None, unit: str = "s"):
        self.label, self.unit = label, unit
        self.stream = stream if stream is not None else sys.stderr
        self.started_at = time.perf_counter()
        self.total = 0.0
        self.shown = False
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = bool(isatty and isatty())

    def __call__(self, done: float, total: float) -> None:
        if not self.enabled:
            return
        elapsed = time.perf_counter() - self.started_at
        if elapsed < 1.0:
            return
        frac = min(1.0, done / total) if total > 0 else 1.0
        bar = "#" * int(30 * frac)
        amount = f"t = {done:7.2f} s" if self.unit == "s" else f"{done:g} of {total:g} {self.unit}"
        self.stream.write(f"\r{self.label} [{bar:<30}] {amount} ({elapsed:5.1f} s wall)")
        self.stream.flush()
        self.shown = True

    def close(self) -> None:
        if self.shown:
            self.stream.write("\n")
            self.stream.flush()

    # -- as an observer of a run ------------------------------------------------------------------
    def started(self, run: RunInfo) -> None:
        self.total = run.horizon

    def stepped(self, k: int, t: float) -> None:
        self(t, self.total)

    def finished(self, results: Results) -> None:
        self.close()


__all__ = ["Progress"]
