"""The observers of a run: what records it, shows it or paces it, apart from the stepping.

As in libcosim, a master steps and its observers watch: ``Master(config).run(observers=[...])``
tells each :class:`Observer` that the run started (:class:`RunInfo`: its columns, its time grid, a
way to read the latest row), hands the recording ones the rows in blocks, tells them every
simulated second how far it got, calls the per-step ones around every step, and ends with the
:class:`~orchestration.cosim.results.Results`, complete or partial.  The CSV recorder
(:class:`orchestration.store.recorder.Recorder`), the progress bar
(:class:`orchestration.cosim.progress.Progress`), the real-time pacer and its status line
(:mod:`orchestration.cosim.pacing`) are observers.

An observer declares what it needs, so that the loop pays only for what is asked:

``records``
    It takes the rows as the run goes (:meth:`Observer.rows`); the master then keeps a window
    of rows, hands each full window over, and returns Results without rows once it handed one
    over (constant memory).  With no recording observer the Results hold every row.
``window``
    The most steps between two hand-overs it allows (None: any; the master's default is
    :data:`WINDOW`).  The pacer asks for small windows, so that a hand-over fits in a step's slack.
``per_step``
    It is called before and after every step (:meth:`Observer.before_step`,
    :meth:`Observer.after_step`).  Without one, the loop makes no call per step.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Optional, Protocol, Sequence, runtime_checkable

import numpy as np

from orchestration.cosim.results import Results

#: steps per hand-over of rows when no observer asks for fewer
WINDOW = 4096

#: a function reading one value of the latest recorded row
Reader = Callable[[], float]


def _no_reader(column: str) -> Optional[Reader]:
    return None


@dataclass(frozen=True)
class RunInfo:
    """What an observer learns when a run starts, after its components initialized.

    Attributes
    ----------
    columns : tuple of str
        The recorded columns, ``<component>.<variable>``, in the order of the rows.
    start_time, step_size : float
        t_0 and h [s]: row k is the state at t_0 + k h.
    max_steps : int
        The most steps the run takes (it may stop earlier, on its stop condition).
    latest : callable
        ``latest(column)`` is a function that reads ``column`` in the latest recorded row, or
        None when the engine cannot tell (or records no such column).
    """

    columns: tuple[str, ...]
    start_time: float
    step_size: float
    max_steps: int
    latest: Callable[[str], Optional[Reader]] = field(default=_no_reader, compare=False)

    @property
    def horizon(self) -> float:
        """The time the run ends at, at the latest [s]."""
        return self.start_time + self.max_steps * self.step_size


@runtime_checkable
class Observer(Protocol):
    """What a master calls on an observer of its run; subclass it and override what you need.

    Every hook does nothing by default; the class attributes declare what the observer needs
    (see the module docstring).
    """

    #: takes the rows as the run goes (then the Results hold none)
    records: bool = False
    #: the most steps between two hand-overs of rows it allows (None: any)
    window: Optional[int] = None
    #: called before and after every step
    per_step: bool = False

    def started(self, run: RunInfo) -> None:
        """The components are initialized; step 0 comes next."""
        return None

    def rows(self, first_row: int, columns: Sequence[str], data: np.ndarray) -> None:
        """Rows ``first_row``, ``first_row + 1``, ... (``data[:, j]`` is ``columns[j]``), in order,
        each row once (only for an observer that ``records``)."""
        return None

    def stepped(self, k: int, t: float) -> None:
        """``k`` steps are done, the run is at ``t`` [s] (about once per simulated second)."""
        return None

    def before_step(self, k: int) -> None:
        """Step ``k`` (from t_k) comes next (only with ``per_step``)."""
        return None

    def after_step(self, k: int) -> None:
        """Step ``k`` is done and its outputs recorded (only with ``per_step``)."""
        return None

    def finished(self, results: Results) -> None:
        """The run ended: completed, failed or interrupted (``results.complete`` says), before the
        master returns or raises."""
        return None


class RowSink(Observer):
    """An observer that hands every block of rows to ``sink(first_row, columns, data)``.

    For a plain callable that takes rows (a CSV writer, a metric stream); ``window`` bounds the
    steps per block (None: the master's default).
    """

    records = True

    def __init__(self, sink: Callable[[int, list[str], np.ndarray], None], window: Optional[int] = None):
        self.sink = sink
        self.window = window

    def rows(self, first_row: int, columns: Sequence[str], data: np.ndarray) -> None:
        self.sink(first_row, list(columns), data)


def _each(hooks: list[Callable[[int], None]]) -> Optional[Callable[[int], None]]:
    """One callable for a list of per-step hooks (None for none: the loop skips it)."""
    if not hooks:
        return None
    if len(hooks) == 1:
        return hooks[0]

    def every(k: int) -> None:
        for hook in hooks:
            hook(k)

    return every


class Observers:
    """The observers of one run, sorted by what each needs (what a master drives)."""

    def __init__(self, observers: Sequence[Observer] = ()):
        self.all = list(observers)
        self.recording = [o for o in self.all if o.records]
        windows = [o.window for o in self.all if o.window is not None]
        #: steps per hand-over of rows, or None when nothing records (the run stays in memory)
        self.window: Optional[int] = (min(windows + [WINDOW]) if self.recording else None)
        if self.window is not None and self.window < 1:
            raise ValueError(f"an observer's window must be at least one step, not {self.window}")
        per_step = [o for o in self.all if o.per_step]
        self.before = _each([o.before_step for o in per_step])
        self.after = _each([o.after_step for o in per_step])

    def started(self, run: RunInfo) -> None:
        for o in self.all:
            o.started(run)

    def rows(self, first_row: int, columns: Sequence[str], data: np.ndarray) -> None:
        for o in self.recording:
            o.rows(first_row, columns, data)

    def stepped(self, k: int, t: float) -> None:
        for o in self.all:
            o.stepped(k, t)

    def finished(self, results: Results) -> None:
        for o in self.all:
            o.finished(results)


__all__ = ["Observer", "Observers", "RunInfo", "RowSink", "Reader", "WINDOW"]
