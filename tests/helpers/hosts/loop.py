"""The closed loop every host runs, our own run of it, and how a host's run is compared with ours.

The loop is the paper's fast Scenario III at 0.01 s for 54 s: plant, controller and planner
with the FMUs' defaults (which are Scenario III's bindings), connected by the contract's
names, the 21 connections our master makes.  A host's run is a :class:`HostRun`; its
agreement with ours is the largest absolute difference, over every row and every connected
signal, from our master's run with the host's coupling.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

import numpy as np
from fmpy import read_model_description

from orchestration.cosim.master import Master
from orchestration.cosim.results import Results
from orchestration.crane.scenarios import paper_case

#: the communication step and the stop time of the loop [s]
STEP = 0.01
STOP = 54.0
#: rows of a run: the one after initialization and one per step
ROWS = int(round(STOP / STEP)) + 1
#: how close a host must come to our run, per value, on every connected signal
AGREEMENT = 1e-12


@dataclass(frozen=True)
class Link:
    """One connection: ``source.output -> target.input`` (the same name on both ends)."""

    source: str
    output: str
    target: str
    input: str

    @property
    def column(self) -> str:
        """The column of our results that the connection carries."""
        return f"{self.source}.{self.output}"


@dataclass(frozen=True)
class Loop:
    """The FMUs of the loop, its connections and what each FMU declares."""

    fmus: dict[str, Path]
    links: tuple[Link, ...]
    #: {component: {variable name: fmpy ScalarVariable}}
    variables: dict[str, dict]

    def outputs(self, component: str, types: tuple[str, ...] = ("Real", "Integer", "Boolean")) -> list[str]:
        """The names of ``component``'s outputs of the given FMI types, in the description's order."""
        return [v.name for v in self.variables[component].values() if v.causality == "output" and v.type in types]

    def inputs_of(self, component: str) -> list[Link]:
        """The connections that feed ``component``."""
        return [link for link in self.links if link.target == component]

    @property
    def columns(self) -> list[str]:
        """The connected signals, each once."""
        return list(dict.fromkeys(link.column for link in self.links))

    def fmi_version(self) -> str:
        """The FMI version the loop's FMUs declare (all the same)."""
        versions = {read_model_description(str(path)).fmiVersion for path in self.fmus.values()}
        assert len(versions) == 1, versions
        return versions.pop()


@dataclass
class HostRun:
    """What a host gave: its name and version, its coupling and the values it recorded.

    ``values`` maps ``"<component>.<output>"`` to one value per row (row 0 after
    initialization, row k after the k-th step) from row ``first`` on (a host that records
    no row after initialization starts at 1); ``wall`` is the host's run time [s];
    ``steps`` the (t, h) of every doStep one FMU received, where the host lets us see them.
    """

    host: str
    version: str
    coupling: str
    values: dict[str, np.ndarray]
    wall: float
    steps: list[tuple[float, float]] = field(default_factory=list)
    first: int = 0


def closed_loop(fmus: Mapping[str, Path]) -> Loop:
    """The loop of fast Scenario III on ``fmus`` ({role: path}), connected as our master connects it."""
    master = Master(paper_case("fast", "III", fmus=dict(fmus)))
    links = tuple(Link(c.source.component, c.source.name, c.target.component, c.target.name)
                  for c in master.connections)
    variables = {role: {v.name: v for v in read_model_description(str(path)).modelVariables}
                 for role, path in fmus.items()}
    return Loop(dict(fmus), links, variables)


def our_run(loop: Loop, coupling: str) -> Results:
    """Our master's run of the loop with ``coupling`` ("jacobi" or "gauss-seidel")."""
    results = Master(paper_case("fast", "III", fmus=loop.fmus, coupling=coupling)).run()
    assert results.complete and results.data.shape[0] == ROWS, (results.complete, results.data.shape)
    return results


def initial_outputs(loop: Loop, ours: Results) -> dict[str, dict[str, float]]:
    """{component: {input: the value its producer outputs after initialization}} (row 0 of ours)."""
    out: dict[str, dict[str, float]] = {}
    for link in loop.links:
        out.setdefault(link.target, {})[link.input] = float(ours[link.column][0])
    return out


def differences(loop: Loop, ours: Results, run: HostRun) -> dict[str, float]:
    """{connected signal: max abs difference of the host's rows from ours, over all rows}."""
    out = {}
    for column in loop.columns:
        theirs = np.asarray(run.values[column], dtype=float)
        rows = ROWS - run.first
        assert theirs.shape == (rows,), f"{run.host} recorded {theirs.shape} rows of {column}, not {rows}"
        out[column] = float(np.max(np.abs(theirs - ours[column][run.first:])))
    return out


def agreement(loop: Loop, ours: Results, run: HostRun) -> float:
    """The worst difference of :func:`differences`."""
    return max(differences(loop, ours, run).values())
