"""What a worker does: one :class:`Task` in, one :class:`Row` out.

:func:`run_one` is one closed-loop run of a task's system plus its metrics (no figures, no
files).  A worker process keeps its FMU instances from one run to the next
(:class:`orchestration.cosim.master.Session`: ``fmi2Reset``, then the run's own parameters) instead of
instantiating the FMUs for every run; the rows are bit-identical either way
(``run_one(task, reuse=False)`` instantiates anew).  The metrics read the run's arrays as the
master returns them.

A run that fails (:class:`~orchestration.cosim.fmu.SimulationError`, a ConfigError, anything else)
is a ``failed`` row with the message as its cause: one row, never the whole sweep.
"""
from __future__ import annotations

import atexit
import threading
from dataclasses import dataclass, field, fields, replace
from typing import Any, Callable, Iterable, Mapping, Optional, Union

from orchestration.analysis import compute, settling
from orchestration.cosim.config import SystemConfig
from orchestration.cosim.errors import ConfigError, SimulationError
from orchestration.cosim.master import Master, Session

#: metric columns of runs.csv, in order (the fields of :class:`Row` after its parameters)
METRICS = ("peak_swing_deg", "max_end_of_transition_error_mm", "max_abs_u_V", "settling_time_s",
           "residual_swing_deg", "max_swing_amplitude_end_constant_deg", "replan_count",
           "simulated_time_s", "steps", "wall_time_s")
#: columns that differ between repeated sweeps of the same file (everything else is identical)
TIMING_COLUMNS = ("wall_time_s",)
#: the statuses of a row
STATUSES = ("complete", "failed", "crashed")


@dataclass(frozen=True)
class Task:
    """One run of a sweep: its index, its system, the drawn values and the settling band."""

    index: int
    config: SystemConfig
    #: the drawn values {column: value} (what runs.csv shows of the run)
    parameters: dict[str, Any] = field(default_factory=dict)
    #: keyword arguments of :func:`orchestration.analysis.settling` (position_mm, swing_deg)
    settling: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def of(cls, task: Union["Task", Mapping[str, Any]]) -> "Task":
        """A Task as it is, or one from a mapping with the same keys (``{"index": ..., "config": ...}``)."""
        if isinstance(task, Task):
            return task
        return cls(index=int(task["index"]), config=task["config"], parameters=dict(task.get("parameters", {})),
                   settling=dict(task.get("settling", {})))


@dataclass
class Row:
    """The outcome of one run: status, cause and drawn values, then the metrics (None when a
    run did not complete, or when a swapped-in FMU cannot give that metric)."""

    index: int
    status: str
    cause: str = ""
    parameters: dict[str, Any] = field(default_factory=dict)
    peak_swing_deg: Optional[float] = None
    max_end_of_transition_error_mm: Optional[float] = None
    max_abs_u_V: Optional[float] = None
    settling_time_s: Optional[float] = None
    residual_swing_deg: Optional[float] = None
    max_swing_amplitude_end_constant_deg: Optional[float] = None
    replan_count: Optional[int] = None
    simulated_time_s: Optional[float] = None
    steps: Optional[int] = None
    wall_time_s: Optional[float] = None

    def metrics(self) -> dict[str, Any]:
        """{metric column: value} in the order of :data:`METRICS`."""
        return {m: getattr(self, m) for m in METRICS}

    def without_timing(self) -> "Row":
        """The row with its :data:`TIMING_COLUMNS` blanked: what two sweeps of one file share."""
        blank: dict[str, Any] = {c: None for c in TIMING_COLUMNS}
        return replace(self, **blank)

    # Read access by field name, as for the dictionaries that rows used to be
    # (``row["status"]``, ``row.get("peak_swing_deg")``), for code written against those.
    def __getitem__(self, key: str):
        if key not in _FIELDS:
            raise KeyError(key)
        return getattr(self, key)

    def get(self, key: str, default: Any = None) -> Any:
        return getattr(self, key) if key in _FIELDS else default


_FIELDS = frozenset(f.name for f in fields(Row))


def crashed_row(task: Union[Task, Mapping[str, Any]], cause: str) -> Row:
    """The row of a run whose worker process died."""
    task = Task.of(task)
    return Row(index=task.index, status="crashed", cause=cause, parameters=dict(task.parameters))


# -- the worker process's instances ------------------------------------------------------------------
_session: Optional[Session] = None
_session_lock = threading.Lock()


def worker_session() -> Session:
    """The FMU instances this process keeps for its runs (freed when the process exits)."""
    global _session
    with _session_lock:
        if _session is None:
            _session = Session()
            atexit.register(_session.close)
        return _session


# -- one run -----------------------------------------------------------------------------------------
def run_one(task: Union[Task, Mapping[str, Any]], reuse: bool = True) -> Row:
    """One closed-loop run -> its row (no figures).  ``reuse``: on this process's kept instances
    (:func:`worker_session`), else on new ones."""
    task = Task.of(task)
    row = Row(index=task.index, status="failed", parameters=dict(task.parameters))
    try:
        results = Master(task.config).run(session=worker_session() if reuse else None)
        m = compute(results)
        s = settling(results, **task.settling)
        # a metric a swapped-in FMU cannot give is None (NaN in the CSV), not a failed run
        return replace(
            row, status="complete",
            peak_swing_deg=m.get("peak_swing_deg"),
            max_end_of_transition_error_mm=m.get("max_end_of_transition_error_mm"),
            max_abs_u_V=max(m["max_abs_u_V"].values()) if "max_abs_u_V" in m else None,
            settling_time_s=s["settling_time_s"],
            residual_swing_deg=s["residual_swing_deg"],
            max_swing_amplitude_end_constant_deg=m.get("max_swing_amplitude_end_constant_deg"),
            replan_count=m.get("replan_count"),
            simulated_time_s=m["simulated_time_s"],
            steps=m["steps"],
            wall_time_s=m["wall_time_s"])
    except (SimulationError, ConfigError) as err:
        row.cause = str(err)
    except Exception as err:                # a bug or a surprise: one row, not the whole sweep
        row.cause = f"{type(err).__name__}: {err}"
    return row


def run_fresh(task: Union[Task, Mapping[str, Any]]) -> Row:
    """:func:`run_one` on new instances (the reference the reuse is checked against)."""
    return run_one(task, reuse=False)


#: the signature of a worker function: what :func:`orchestration.studies.sweep.execute` runs per task
WorkerFunction = Callable[[Task], Row]


def run_plain(tasks: Iterable[Union[Task, Mapping[str, Any]]], worker: Optional[WorkerFunction] = None) -> list[Row]:
    """The same tasks in a plain loop in this process (reference for tests and the benchmark)."""
    worker = worker or run_one
    return [worker(Task.of(t)) for t in tasks]
