"""Every error of the co-simulation core, each with its fields declared.

* :class:`ConfigError`: a system, scenario or FMU that cannot run (found before it runs);
* :class:`SimulationError`: a component failed while the run stepped (or while it started);
  :class:`DeadlineMissed` is the real-time one;
* :class:`RunInterrupted`: SIGINT or SIGTERM stopped a run between two steps;
* :class:`Interrupted`: a deferred signal noticed between two steps (what a master turns into
  :class:`RunInterrupted`).

A master that fails hands back what it recorded: :meth:`SimulationError.carrying` and
:meth:`RunInterrupted.carrying` give a copy of the error with ``results`` (the partial results)
and ``during_startup`` (True when the failure came before the first step) filled in.  Each
error's message is its ``str``; every field is set by its constructor.
"""
from __future__ import annotations

import signal
from typing import Any, Iterable, Optional, TypeVar

from orchestration.cosim.results import Results

#: the exit code the shell convention gives each deferred signal (128 + number)
EXIT_CODES: dict[int, int] = {signal.SIGINT: 130, signal.SIGTERM: 143}

#: FMI 2.0 status codes, as the messages name them
_LABELS = {2: "discard", 3: "error", 4: "fatal"}

_E = TypeVar("_E", bound="_Fields")


def _rebuild(cls: type[BaseException], args: tuple, fields: dict) -> Any:
    """An error of class ``cls`` with message ``args`` and attributes ``fields``, made without
    calling its constructor (the constructor takes the fields, the message is derived)."""
    err = BaseException.__new__(cls)
    err.args = args
    err.__dict__.update(fields)
    return err


class _Fields(Exception):
    """An exception whose constructor takes its fields and derives its message from them.

    ``BaseException`` pickles and copies an exception by calling the class with its message;
    these are rebuilt from their fields instead, so that a Dask worker can send one back.
    """

    def __reduce__(self) -> tuple:
        return _rebuild, (type(self), self.args, dict(self.__dict__))

    def _replaced(self: _E, **fields: Any) -> _E:
        return _rebuild(type(self), self.args, {**self.__dict__, **fields})


class ConfigError(_Fields):
    """A system, scenario or FMU that cannot run; the message is one readable line.

    Attributes
    ----------
    problems : list of str
        Every problem found; the message joins them.
    """

    problems: list[str]

    def __init__(self, problems: str | Iterable[str]):
        self.problems = [problems] if isinstance(problems, str) else list(problems)
        if len(self.problems) == 1:
            text = self.problems[0]
        else:
            text = (f"{len(self.problems)} problems: "
                    + "; ".join(f"({i}) {p}" for i, p in enumerate(self.problems, 1)))
        super().__init__(text)


class SimulationError(_Fields):
    """A component failed during the run.

    Attributes
    ----------
    component : str
        The failing component (``realtime`` for a missed deadline, ``libcosim`` when libcosim
        does not say).
    time : float
        Simulated time of the failure [s].
    function : str
        The FMI function that failed (``fmi2DoStep``, ...).
    status : int
        Its FMI status (3 error, 4 fatal).
    log : str
        The component's own message.
    results : Results or None
        What the run recorded up to the failure, marked incomplete (set by the master).
    during_startup : bool
        The failure came before the first step (a configuration an FMU refused).
    """

    component: str
    time: float
    function: str
    status: int
    log: str
    results: Optional[Results]
    during_startup: bool

    def __init__(self, component: str, time: float, function: str, status: int, message: str, *,
                 results: Optional[Results] = None, during_startup: bool = False):
        self.component, self.time, self.function, self.status, self.log = component, time, function, status, message
        self.results, self.during_startup = results, during_startup
        super().__init__(self.describe())

    def describe(self) -> str:
        """The one-line message."""
        label = _LABELS.get(self.status, str(self.status))
        return f"{self.component} failed at t = {self.time:.2f} s ({self.function} -> {label}): {self.log}"

    def carrying(self, results: Optional[Results], during_startup: bool = False) -> "SimulationError":
        """A copy of this error (same class, same message) with the partial results."""
        return self._replaced(results=results, during_startup=during_startup)


class DeadlineMissed(SimulationError):
    """A step of a ``--realtime-strict`` run ended after its slot (see :mod:`orchestration.cosim.pacing`).

    A :class:`SimulationError` of the component ``realtime``, so that a master keeps the partial
    results and the CLI exits with code 1.

    Attributes
    ----------
    step : int
        The late step.
    overrun_ns : int
        How long after the end of its slot it ended [ns].
    budget_ns : float
        The wall-clock budget of a step [ns].
    factor : float
        The real-time factor.
    """

    step: int
    overrun_ns: int
    budget_ns: float
    factor: float

    def __init__(self, step: int, time_s: float, overrun_ns: int, budget_ns: float, factor: float, *,
                 results: Optional[Results] = None, during_startup: bool = False):
        self.step, self.overrun_ns, self.budget_ns, self.factor = step, overrun_ns, budget_ns, factor
        message = (f"real-time deadline missed at t = {time_s:.2f} s: step {step} ended "
                   f"{overrun_ns / 1e6:.3f} ms after the end of its {budget_ns / 1e6:.3f} ms slot "
                   f"(--realtime {factor:g} --realtime-strict stops at the first late step)")
        super().__init__("realtime", time_s, "deadline", 3, message, results=results,
                         during_startup=during_startup)

    def describe(self) -> str:
        """The one-line message: the log is the whole story here."""
        return self.log


class Interrupted(_Fields):
    """A deferred signal arrived (see :mod:`orchestration.cosim.interrupts`).

    Attributes
    ----------
    signum : int
        The signal (SIGINT or SIGTERM).
    """

    signum: int

    def __init__(self, signum: int):
        self.signum = signum
        super().__init__(f"interrupted ({signal.Signals(signum).name})")

    @property
    def exit_code(self) -> int:
        return EXIT_CODES.get(self.signum, 130)


class RunInterrupted(_Fields):
    """A run was interrupted (SIGINT or SIGTERM) between two steps.

    Attributes
    ----------
    time : float
        Simulated time it stopped at [s].
    signum : int
        The signal.
    results : Results or None
        What the run recorded, marked incomplete (set by the master).
    during_startup : bool
        The signal came before the first step.
    completed : bool
        The signal came after the last step: the run completed, what followed it did not.
    """

    time: float
    signum: int
    results: Optional[Results]
    during_startup: bool
    completed: bool

    def __init__(self, time: float, signum: int = signal.SIGINT, *, results: Optional[Results] = None,
                 during_startup: bool = False, completed: bool = False):
        self.time, self.signum = time, signum
        self.results, self.during_startup, self.completed = results, during_startup, completed
        super().__init__(self._message())

    def _message(self) -> str:
        if self.completed:
            return f"interrupted after the run completed at t = {self.time:.2f} s; its results are complete"
        if self.during_startup:
            return f"interrupted at t = {self.time:.2f} s, before the first step (the FMUs were starting)"
        return f"interrupted at t = {self.time:.2f} s"

    @property
    def exit_code(self) -> int:
        return EXIT_CODES.get(self.signum, 130)

    def carrying(self, results: Optional[Results], during_startup: bool = False) -> "RunInterrupted":
        """A copy of this error with the partial results (its message says when it came before the first step)."""
        err = self._replaced(results=results, during_startup=during_startup)
        err.args = (err._message(),)
        return err


__all__ = ["ConfigError", "SimulationError", "DeadlineMissed", "Interrupted", "RunInterrupted", "EXIT_CODES"]
