"""The co-simulation core: an FMI 2.0 co-simulation master for any system, on numpy and fmpy only.

::

    from orchestration.cosim import Master, SystemConfig

    results = Master(SystemConfig(components={"a": "A.fmu", "b": "B.fmu"}, stop_time=10.0)).run()
    results["b.y"]                                  # a column, <component>.<variable>

The layers, from the FMU up: :mod:`~orchestration.cosim.fmu` (one instance over fmpy's ctypes
functions), :mod:`~orchestration.cosim.config` (a run as data), :mod:`~orchestration.cosim.system`
and :mod:`~orchestration.cosim.validation` (connections and every check before a run, with a
domain's :mod:`~orchestration.cosim.rules`), :mod:`~orchestration.cosim.plan` and
:mod:`~orchestration.cosim.stepper` (the communication steps), :mod:`~orchestration.cosim.master`
(the run and its instances), :mod:`~orchestration.cosim.observers` (what records, shows or paces a
run: :mod:`~orchestration.cosim.progress`, :mod:`~orchestration.cosim.pacing`; each timed apart
by :mod:`~orchestration.cosim.timing`),
:mod:`~orchestration.cosim.engine` (what every master offers) and
:mod:`~orchestration.cosim.errors`.
"""
from orchestration.cosim import errors
from orchestration.cosim.config import COUPLINGS, MAX_STEPS, Schedule, SystemConfig
from orchestration.cosim.engine import Engine
from orchestration.cosim.errors import (
    ConfigError,
    DeadlineMissed,
    Interrupted,
    RunInterrupted,
    SimulationError,
)
from orchestration.cosim.fmu import FmuInstance, open_instance
from orchestration.cosim.master import Master, Session
from orchestration.cosim.observers import Observer, RowSink, RunInfo
from orchestration.cosim.pacing import LiveStatus, Pacer, StatusLine
from orchestration.cosim.progress import Progress
from orchestration.cosim.results import Results
from orchestration.cosim.rules import NO_RULES, Rules
from orchestration.cosim.timing import Timed, spent

__all__ = ["Master", "Session", "SystemConfig", "Schedule", "Results", "Engine", "Observer", "RunInfo", "RowSink",
           "Progress", "Pacer", "LiveStatus", "StatusLine", "Timed", "spent", "Rules", "NO_RULES", "FmuInstance", "open_instance",
           "errors", "ConfigError", "SimulationError", "DeadlineMissed", "RunInterrupted", "Interrupted",
           "COUPLINGS", "MAX_STEPS"]
