"""What every co-simulation engine offers: our master and libcosim's behind one protocol.

:class:`Engine` is what :func:`orchestration.studies.experiments.run_case` and the exports need of a
master: its validated connections, a report of its system, and a run that returns
:class:`~orchestration.cosim.results.Results` (raising ``SimulationError`` or ``RunInterrupted``
with the partial results).  :class:`orchestration.cosim.master.Master` and
:class:`orchestration.interop.libcosim.LibcosimMaster` both implement it; a test checks both.
"""
from __future__ import annotations

from typing import Callable, Optional, Protocol, runtime_checkable

from orchestration.cosim.config import SystemConfig
from orchestration.cosim.results import Results
from orchestration.cosim.system import Connection


@runtime_checkable
class Engine(Protocol):
    """A master that runs a :class:`SystemConfig`."""

    config: SystemConfig

    @property
    def connections(self) -> list[Connection]:
        """The validated connections of the system."""
        ...

    def report(self) -> dict:
        """What the run records about its system: warnings, skipped presets, renames, stop rule."""
        ...

    def run(self, progress: Optional[Callable[[float, float], None]] = None) -> Results:
        """Run to the stop time; ``progress(t, horizon)`` as the run goes."""
        ...
