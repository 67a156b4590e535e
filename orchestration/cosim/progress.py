"""One progress bar for every long command: runs, compare, plots, sweeps, animations, the benchmark."""
from __future__ import annotations

import sys
import time
from typing import Callable, Optional, TextIO

from orchestration.cosim.observers import Observer, RunInfo
from orchestration.cosim.results import Results


def clock(seconds: float) -> str:
    """A duration as ``12 s``, ``3:07`` or ``1:02:03`` [s]."""
    s = max(0, int(round(seconds)))
    if s < 60:
        return f"{s} s"
    h, rest = divmod(s, 3600)
    return f"{h}:{rest // 60:02d}:{rest % 60:02d}" if h else f"{rest // 60}:{rest % 60:02d}"


class Progress(Observer):
    """A one-line progress bar on stderr, shown on a terminal once the work has taken a second.

    ``progress(done, total)`` updates it (``done`` in ``unit``: simulated seconds of a run,
    frames of an animation, runs of a sweep, figures); the line ends with the wall time so far
    and the estimated time left (ETA: the rate since the first update, which is taken as the
    start; ``ETA ?`` until there is a rate, or when ``done`` passed an estimated ``total``).  A
    stream that is not a terminal (a log file, a pipe) gets nothing.

    It is also an observer of a run: every simulated second it shows the time reached against
    the run's expected end: ``expected_end`` [s], else the value of the output ``end_column``
    (``<component>.<variable>``, read in the latest row as the run goes: a planner's end of its
    moves, which a re-plan may move), else the run's horizon (its latest possible end: a run
    that stops on a condition may end long before it).  It closes itself at the end of the run.
    ``part(i, n)`` makes the bar one part of ``n`` (the six cases of ``crane compare``): the
    fraction shown is that of the whole.
    """

    def __init__(self, label: str, stream: Optional[TextIO] = None, unit: str = "s",
                 expected_end: Optional[float] = None, end_column: Optional[str] = None):
        self.label, self.unit = label, unit
        self.stream = stream if stream is not None else sys.stderr
        self.started_at = time.perf_counter()
        self.total = 0.0
        self.expected_end = expected_end
        self.end_column = end_column
        self._read_end: Optional[Callable[[], float]] = None
        self.shown = False
        self.parts = (0, 1)
        self._base: Optional[tuple[float, float]] = None     # (wall, fraction) of the first update
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = bool(isatty and isatty())

    def part(self, index: int, count: int, label: Optional[str] = None,
             expected_end: Optional[float] = None) -> "Progress":
        """Show part ``index`` (from 0) of ``count`` next (its own total, the whole's fraction)."""
        self.parts = (index, count)
        if label is not None:
            self.label = label
        self.expected_end = expected_end
        return self

    def eta(self, fraction: float, now: float) -> Optional[float]:
        """The wall time left [s] at ``fraction`` of the whole done (None: no rate yet)."""
        if self._base is None:
            self._base = (now, fraction)
            return None
        t0, f0 = self._base
        if fraction <= f0 or fraction > 1.0:
            return None
        return (now - t0) * (1.0 - fraction) / (fraction - f0)

    def __call__(self, done: float, total: float) -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        own = done / total if total > 0 else 1.0
        index, count = self.parts
        fraction = (index + min(1.0, own)) / count
        left = self.eta(fraction if own <= 1.0 else 2.0, now)
        elapsed = now - self.started_at
        if elapsed < 1.0:
            return
        bar = "#" * int(30 * min(1.0, fraction))
        amount = f"t = {done:7.2f} s" if self.unit == "s" else f"{done:g} of {total:g} {self.unit}"
        if count > 1:
            amount += f", {index + 1} of {count}"
        eta = "?" if left is None else clock(left)
        self.stream.write(f"\r{self.label} [{bar:<30}] {amount} ({elapsed:5.1f} s wall, ETA {eta})\x1b[K")
        self.stream.flush()
        self.shown = True

    def clear(self) -> None:
        """Erase the bar's line if it is showing, for other output to take its place (the bar
        draws again at its next update)."""
        if self.shown:
            self.stream.write("\r\x1b[K")
            self.stream.flush()
            self.shown = False

    def note(self, line: str) -> None:
        """Print ``line`` on the stream, in place of the bar's line if it is showing."""
        self.clear()
        self.stream.write(line + "\n")
        self.stream.flush()

    def close(self) -> None:
        """End the bar's line, if it was drawn (the last part of a whole, or any part alone)."""
        if self.shown and self.parts[0] + 1 >= self.parts[1]:
            self.stream.write("\n")
            self.stream.flush()
            self.shown = False

    # -- as an observer of a run ------------------------------------------------------------------
    def started(self, run: RunInfo) -> None:
        self.total = self.expected_end if self.expected_end is not None else run.horizon
        if self.expected_end is None and self.end_column is not None:
            self._read_end = run.latest(self.end_column)
            self._update_end(run.start_time)

    def _update_end(self, t: float) -> None:
        if self._read_end is not None:
            end = float(self._read_end())
            if end > t and end == end:
                self.total = end

    def stepped(self, k: int, t: float) -> None:
        self._update_end(t)
        self(t, self.total)

    def finished(self, results: Results) -> None:
        self.close()


__all__ = ["Progress", "clock"]
