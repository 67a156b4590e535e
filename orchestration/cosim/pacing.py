"""Real-time pacing of a run, for hardware in the loop and for teaching (``crane run --realtime``).

A :class:`Pacer` holds the master to the wall clock: with ``h`` the simulated step and ``F`` the
real-time factor, the *budget* of a step is ``b = h / F`` of wall time, and step ``k`` is
*scheduled* to start at ``S_k = T_0 + k b``, ``T_0`` being the moment step 0 was released.  The
pacer is an observer of the run (:mod:`orchestration.cosim.observers`) with a hook around every
step: the master calls :meth:`Pacer.wait` before step ``k`` and :meth:`Pacer.done` after it, so
that the stepper needs to know nothing of pacing.

Waiting
    :meth:`~Pacer.wait` sleeps until 1 ms before ``S_k`` (``time.sleep``, in slices of at most
    50 ms, so that a Ctrl-C is seen within 50 ms even in slow motion), then spin-waits on
    ``time.perf_counter_ns`` for the last millisecond, which absorbs the wake-up latency of the
    sleep.  All times are integer nanoseconds; ``S_k`` is computed from ``k``, never by adding
    budgets up, so it does not drift.  After a late step the schedule is *not* moved: the next
    steps start at once until the run is back on its grid (the simulated time stays locked to
    the wall clock, as hardware in the loop needs), and each of them is judged against its own
    slot.

Definitions (what ``metrics.json`` reports under ``realtime``)
    * ``A_k``: when step ``k`` actually started (:meth:`~Pacer.wait` returned); ``D_k``: when
      it ended (:meth:`~Pacer.done` was called), its outputs ready.
    * **lateness** of step ``k``: ``A_k - S_k`` (>= 0; the spin-wait never starts a step
      early).  It is the pacing jitter: how late the master released the step.
    * a **late step**: one that ended after the end of its slot, ``D_k > S_k + b = S_k+1``:
      its outputs (the state at ``t_k+1``) were not ready by the wall-clock time that stands
      for ``t_k+1``.  This catches a computation longer than the budget as well as a start so
      late that the step could not finish in its slot, and one overrun is counted once: the
      following steps, released at once, are late only if they too end after their own slots.
      **overrun** of a late step: ``D_k - S_k+1``.
    * **load** of step ``k``: ``(D_k - A_k) / b``, its computation time (everything the master
      does between :meth:`~Pacer.wait` and :meth:`~Pacer.done`) over the wall-clock budget;
      ``mean_load`` is the total computation time over ``steps * b``.

Percentiles
    Every step's lateness goes into a fixed histogram (:class:`LatenessHistogram`, 29 801
    counters whatever the length of the run): 1 us bins below 10 ms, 0.1 ms bins below 1 s,
    10 ms bins below 100 s, one bin above.  ``p99_lateness_ms`` is the upper edge of the bin
    that holds the nearest-rank 99th percentile (the smallest lateness that at least 99 % of
    the steps do not exceed), capped at the exact maximum: never below the true value, and at
    most 1 us above it below 10 ms.  The maximum, the means and the counts are exact.

Strict mode
    With ``strict``, the first late step raises :class:`DeadlineMissed` from
    :meth:`~Pacer.done`, a :class:`~orchestration.cosim.errors.SimulationError`, so the master's failure
    path keeps the partial results (the late step included: its results are valid, only late)
    and the command ends with one line and exit code 1.

Status line
    :class:`LiveStatus`, another observer, redraws one line on the terminal (:class:`StatusLine`)
    at most every 0.25 s of wall time: the simulated time, the measured factor, the late steps,
    and what its *gauges* show (observers with a ``text()``, e.g. the crane's swing,
    :class:`orchestration.crane.status.SwingGauge`).
"""
from __future__ import annotations

import math
import sys
import time
from itertools import accumulate
from typing import Callable, Optional, Protocol, Sequence

from orchestration.cosim import interrupts
from orchestration.cosim.errors import ConfigError, DeadlineMissed, Interrupted
from orchestration.cosim.observers import Observer, RunInfo
from orchestration.cosim.results import Results

#: the real-time factors accepted: slower than 1/1000 a 0.01 s step would last over 10 s of wall
#: time; faster than 1000x its budget (10 us) is far below what one step of the FMUs costs
MIN_FACTOR, MAX_FACTOR = 1e-3, 1e3

#: the last part of a wait that is spin-waited rather than slept [ns]
SPIN_NS = 1_000_000

#: a wait sleeps in slices of at most this, checking for SIGINT/SIGTERM between them [ns]
SLICE_NS = 50_000_000

#: the status line is redrawn at most this often [s of wall time]
REFRESH_S = 0.25

#: the window (steps per hand-over to the recorder) of a paced run.  The hand-over happens
#: between two steps, in the slack of a slot; measured here (2 cores) the recorder takes some
#: 0.7 ms + 20 us per row (2-4 ms for 64 rows, within the ~9.7 ms of slack at factor 1), while
#: the 4096 rows of an unpaced run's window take 100-230 ms (10 to 23 late steps at factor 1)
WINDOW = 64

_NS = 1_000_000_000


def check_factor(value: str | float, option: str = "--realtime") -> float:
    """``value`` as a real-time factor, or a one-line ConfigError naming ``option`` and the range."""
    problem = (f"{option} FACTOR must be a finite number from {MIN_FACTOR:g} to {MAX_FACTOR:g} "
               f"(1 = real time, 2 = twice as fast), not {value!r}")
    if isinstance(value, bool):
        raise ConfigError(problem)
    try:
        factor = float(value)
    except (TypeError, ValueError):
        raise ConfigError(problem) from None
    if not math.isfinite(factor) or not MIN_FACTOR <= factor <= MAX_FACTOR:
        raise ConfigError(problem)
    return factor


class LatenessHistogram:
    """Counts of lateness values [ns] in fixed bins; the percentiles of everything added.

    1 us bins on [0, 10 ms), 0.1 ms bins on [10 ms, 1 s), 10 ms bins on [1 s, 100 s), and one
    bin for 100 s and more: 29 801 counters, the memory of a run of any length.
    """

    #: (start of the tier [ns], bin width [ns], number of bins)
    TIERS = ((0, 1_000, 10_000), (10_000_000, 100_000, 9_900), (1_000_000_000, 10_000_000, 9_900))
    _FIRST = (0, 10_000, 19_900)
    OVERFLOW = 29_800

    def __init__(self):
        self.counts = [0] * (self.OVERFLOW + 1)
        self.n = 0
        self.max = 0

    def add(self, ns: int) -> None:
        if ns < 0:
            ns = 0
        if ns < 10_000_000:
            i = ns // 1_000
        elif ns < 1_000_000_000:
            i = 10_000 + (ns - 10_000_000) // 100_000
        elif ns < 100_000_000_000:
            i = 19_900 + (ns - 1_000_000_000) // 10_000_000
        else:
            i = self.OVERFLOW
        self.counts[i] += 1
        self.n += 1
        if ns > self.max:
            self.max = ns

    def upper_edge(self, i: int) -> float:
        """The upper edge of bin ``i`` [ns] (inf for the overflow bin)."""
        for (start, width, count), first in zip(reversed(self.TIERS), reversed(self._FIRST)):
            if i >= first:
                return math.inf if i >= first + count else start + (i - first + 1) * width
        raise IndexError(i)

    def percentile(self, q: float) -> int:
        """The nearest-rank ``q``-th percentile [ns] (0 < q <= 100): the upper edge of the bin of
        the ceil(q/100 n)-th smallest value, capped at the maximum; 0 if nothing was added."""
        if self.n == 0:
            return 0
        rank = max(1, math.ceil(q / 100.0 * self.n - 1e-9))
        for i, seen in enumerate(accumulate(self.counts)):
            if seen >= rank:
                return int(min(self.upper_edge(i), self.max))
        return self.max


class Pacer(Observer):
    """Paces the steps of a run to the wall clock (the module docstring defines the terms).

    Parameters
    ----------
    factor : the real-time factor F, checked by :func:`check_factor` (ConfigError).
    h : the simulated step [s]; the wall-clock budget of a step is ``h / factor``.
    strict : raise :class:`DeadlineMissed` at the first late step.
    t0 : the simulated time of step 0 [s] (for the status line and the error).
    clock : a monotonic clock in integer nanoseconds (default ``time.perf_counter_ns``).
    sleep : sleeps a number of seconds (default ``time.sleep``).
    interrupted : asked between the slices of a long sleep; a signal it reports raises
        :class:`orchestration.cosim.errors.Interrupted` (default: the deferred SIGINT/SIGTERM).
    window : the most steps between two hand-overs of rows to the recording observers.

    One pacer per run: ``wait(k)`` before step k and ``done(k)`` after it, for k = 0, 1, ...;
    the first ``wait`` fixes ``T_0`` (and returns at once).  As an observer it asks for small
    windows (:data:`WINDOW` steps), and puts its :meth:`report` into ``results.meta["realtime"]``.
    """

    per_step = True

    def __init__(self, factor: str | float, h: float, strict: bool = False, t0: float = 0.0,
                 clock: Callable[[], int] = time.perf_counter_ns, sleep: Callable[[float], None] = time.sleep,
                 interrupted: Optional[Callable[[], Optional[int]]] = interrupts.pending, window: int = WINDOW):
        self.factor = check_factor(factor)
        h = float(h)
        if not math.isfinite(h) or h <= 0:
            raise ConfigError(f"--realtime needs a finite step size > 0, not {h!r}")
        self.h, self.strict, self.t0 = h, bool(strict), float(t0)
        self.budget_ns = h * _NS / self.factor
        self.clock, self.sleep, self.interrupted = clock, sleep, interrupted
        self.window = window
        self.start_ns: Optional[int] = None     # T_0
        self.lateness = LatenessHistogram()
        self.steps = 0                          # steps done
        self.late_steps = 0
        self.first_late: Optional[int] = None
        self.max_overrun_ns = 0
        self.busy_ns = 0                        # total computation time
        self.max_busy_ns = 0
        self.lateness_ns_total = 0
        self.last_ns: Optional[int] = None      # the latest clock reading
        self._step: Optional[int] = None        # the step released by wait, not yet done
        self._started_ns = 0                    # A_k of the latest step started
        self._last_k = 0                        # and its number

    # -- the two hooks --------------------------------------------------------------------------
    def scheduled(self, k: int) -> int:
        """S_k, when step ``k`` is due to start [ns of the clock]; needs ``T_0`` (the first wait)."""
        if self.start_ns is None:
            raise RuntimeError("Pacer.scheduled() before the first Pacer.wait()")
        return self.start_ns + round(k * self.budget_ns)

    def wait(self, k: int) -> None:
        """Before step ``k``: return at its scheduled start, sleeping until 1 ms before it and
        spin-waiting the rest (at once if it is overdue, or if it is the first step)."""
        clock = self.clock
        now = clock()
        if self.start_ns is None:
            self.start_ns = now - round(k * self.budget_ns)
        target = self.scheduled(k)
        while target - now > SPIN_NS:
            self.sleep(min(target - now - SPIN_NS, SLICE_NS) / _NS)
            if self.interrupted is not None:
                signum = self.interrupted()
                if signum is not None:
                    raise Interrupted(signum)
            now = clock()
        while now < target:
            now = clock()
        late = now - target
        self.lateness.add(late)
        self.lateness_ns_total += late
        self._step, self._started_ns, self.last_ns = k, now, now
        self._last_k = k

    def done(self, k: int) -> None:
        """After step ``k``: its computation time, and whether it ended after its slot (then
        :class:`DeadlineMissed` in strict mode)."""
        now = self.clock()
        if self._step != k:
            raise RuntimeError(f"Pacer.done({k}) without Pacer.wait({k})")
        self._step = None
        self.last_ns = now
        busy = now - self._started_ns
        self.busy_ns += busy
        if busy > self.max_busy_ns:
            self.max_busy_ns = busy
        self.steps += 1
        overrun = now - self.scheduled(k + 1)
        if overrun > 0:
            self.late_steps += 1
            if self.first_late is None:
                self.first_late = k
            if overrun > self.max_overrun_ns:
                self.max_overrun_ns = overrun
            if self.strict:
                raise DeadlineMissed(k, self.t0 + k * self.h, overrun, self.budget_ns, self.factor)

    # the observer's hooks: the master calls them around every step
    before_step = wait
    after_step = done

    def finished(self, results: Results) -> None:
        results.meta["realtime"] = self.report()

    # -- what it measured -----------------------------------------------------------------------
    def measured_factor(self) -> Optional[float]:
        """The real-time factor achieved: ``k h / (A_k - T_0)`` of the latest step ``k`` started,
        F when the run keeps its schedule, less when it lags (None before step 1 started)."""
        if self.start_ns is None or not self._last_k or self._started_ns <= self.start_ns:
            return None
        return self._last_k * self.h * _NS / (self._started_ns - self.start_ns)

    def status(self, t: float, *gauges: str) -> str:
        """The live status line: simulated time, measured real-time factor, the gauges' texts
        (e.g. ``swing  1.23 deg``), late steps."""
        measured = self.measured_factor()
        rate = "  --" if measured is None else f"{measured:4.2f}"
        shown = "".join(f" | {text}" for text in gauges)
        return f"t = {t:8.2f} s | real time x{rate} (target x{self.factor:g}){shown} | late steps {self.late_steps}"

    def report(self) -> dict:
        """The pacing of the run so far, for ``metrics.json`` (times in ms, to the microsecond)."""
        steps, budget = self.steps, self.budget_ns
        wall = (self.last_ns - self.start_ns) if self.start_ns is not None and self.last_ns is not None else 0
        measured = self.measured_factor()
        return {
            "factor": self.factor,
            "strict": self.strict,
            "budget_ms": round(budget / 1e6, 6),
            "steps": steps,
            "late_steps": self.late_steps,
            "first_late_step": self.first_late,
            "max_overrun_ms": round(self.max_overrun_ns / 1e6, 3),
            "max_lateness_ms": round(self.lateness.max / 1e6, 3),
            "p99_lateness_ms": round(self.lateness.percentile(99) / 1e6, 3),
            "mean_lateness_ms": round(self.lateness_ns_total / self.lateness.n / 1e6, 3) if self.lateness.n else 0.0,
            "mean_load": round(self.busy_ns / (steps * budget), 4) if steps else 0.0,
            "max_load": round(self.max_busy_ns / budget, 4) if steps else 0.0,
            "wall_s": round(wall / _NS, 6),
            "measured_factor": None if measured is None else round(measured, 4),
            "definitions": ("lateness: start of a step after its scheduled start T0 + k h/FACTOR; "
                            "late step: one that ended after the end of its slot, T0 + (k+1) h/FACTOR; "
                            "load: computation time of a step over h/FACTOR; p99: nearest rank, 1 us bins"),
        }


def summary_line(report: dict) -> str:
    """One line of a :meth:`Pacer.report` for the end of ``crane run --realtime``."""
    return (f"real time x{report['factor']:g}: {report['late_steps']} late steps of {report['steps']}, "
            f"lateness p99 {report['p99_lateness_ms']:.3f} ms, max {report['max_lateness_ms']:.3f} ms, "
            f"mean load {report['mean_load']:.3f} of the {report['budget_ms']:g} ms budget")


class StatusLine:
    """Draws a status line in place on a terminal (stderr by default); nothing into a log file.

    ``status_line(text)`` redraws it, :meth:`close` ends it with a newline (if it was drawn).
    """

    def __init__(self, label: str = "", stream=None):
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = bool(isatty and isatty())
        self.width = 0
        self.shown = False

    def __call__(self, text: str) -> None:
        if not self.enabled:
            return
        line = f"{self.label} {text}" if self.label else text
        self.stream.write("\r" + line + " " * max(0, self.width - len(line)))
        self.stream.flush()
        self.width = len(line)
        self.shown = True

    def close(self) -> None:
        if self.shown:
            self.stream.write("\n")
            self.stream.flush()
            self.shown = False


class Gauge(Observer, Protocol):
    """An observer that shows one quantity of the run on the status line (``swing  1.23 deg``)."""

    def text(self) -> str:
        """The gauge's part of the status line, now."""
        ...


class LiveStatus(Observer):
    """The live status line of a paced run, as an observer after the pacer.

    After a step, at most every ``refresh_s`` of the pacer's wall clock, ``line`` (e.g. a
    :class:`StatusLine`) is called with :meth:`Pacer.status`, the ``gauges``' texts included;
    the gauges are told of the run's start through this observer.  At the end of the run a
    ``line`` with a ``close()`` is closed.
    """

    per_step = True

    def __init__(self, pacer: Pacer, line: Callable[[str], None], gauges: Sequence[Gauge] = (),
                 refresh_s: float = REFRESH_S):
        self.pacer, self.line, self.gauges = pacer, line, list(gauges)
        self.refresh_ns = int(refresh_s * _NS)
        self._shown_ns: Optional[int] = None

    def started(self, run: RunInfo) -> None:
        for gauge in self.gauges:
            gauge.started(run)

    def after_step(self, k: int) -> None:
        now = self.pacer.last_ns
        if now is None or (self._shown_ns is not None and now - self._shown_ns < self.refresh_ns):
            return
        self._shown_ns = now
        pacer = self.pacer
        self.line(pacer.status(pacer.t0 + (k + 1) * pacer.h, *(gauge.text() for gauge in self.gauges)))

    def finished(self, results: Results) -> None:
        close = getattr(self.line, "close", None)
        if close is not None:
            close()


__all__ = ["Pacer", "LiveStatus", "Gauge", "StatusLine", "LatenessHistogram", "check_factor", "summary_line",
           "WINDOW", "MIN_FACTOR", "MAX_FACTOR", "SPIN_NS", "SLICE_NS", "REFRESH_S"]
