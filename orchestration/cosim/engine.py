"""What every co-simulation engine offers: our master and libcosim's behind one protocol.

:class:`Engine` is all that :func:`orchestration.studies.experiments.run_case` and the exports
need of a master: its validated connections, a report of its system, the columns its runs
record (known before a run, so that a recording can be checked first), and a run that tells
its observers (:mod:`orchestration.cosim.observers`) and returns
:class:`~orchestration.cosim.results.Results`, raising ``SimulationError`` or ``RunInterrupted``
with the partial results.  An engine that cannot stream its rows hands them to the observers
at the end of the run.  :class:`orchestration.cosim.master.Master` and
:class:`orchestration.interop.libcosim.LibcosimMaster` both implement it; a test checks both.
"""
from __future__ import annotations

from typing import Protocol, Sequence, runtime_checkable

from orchestration.cosim.config import SystemConfig
from orchestration.cosim.observers import Observer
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

    def columns(self) -> list[str]:
        """The columns a run records, ``<component>.<variable>``, known before it runs."""
        ...

    def run(self, observers: Sequence[Observer] = ()) -> Results:
        """Run to the stop time, telling ``observers`` (the recording ones get every row)."""
        ...


__all__ = ["Engine"]
