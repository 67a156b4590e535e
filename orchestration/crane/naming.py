"""The names of runs, which are the names of their output folders: ``fast-III``, ``fast-III-jacobi``,
``fast-III-controller-PD``, ``gust-libcosim``.

A name says what ran: the case (:func:`case_name` of a paper case, or a scenario file's or an
SSP system's own name), then every role whose FMU was swapped in, then the coupling and the
engine when they are not the defaults (:func:`run_name`).
"""
from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Optional

__all__ = ["DEFAULT_COUPLING", "DEFAULT_ENGINE", "case_name", "run_name"]

#: the coupling and the engine a name leaves unsaid
DEFAULT_COUPLING = "gauss-seidel"
DEFAULT_ENGINE = "fmpy"


def case_name(trajectory: str, scenario: str) -> str:
    """The name of one of the paper's six cases: ``<trajectory>-<scenario>`` (``fast-III``)."""
    return f"{trajectory}-{scenario}"


def run_name(base: str, swaps: Optional[Mapping[str, str | Path]] = None, coupling: Optional[str] = None,
             engine: Optional[str] = None, explicit_coupling: bool = False) -> str:
    """The name of a run: ``base``, ``-<role>-<FMU file stem>`` for every swapped-in FMU of
    ``swaps`` ({role: path}), ``-<coupling>``, ``-<engine>``.

    The coupling is named when it is not :data:`DEFAULT_COUPLING`, or always when
    ``explicit_coupling`` says it was chosen over the base's own (a scenario file's); the engine
    when it is not :data:`DEFAULT_ENGINE`.
    """
    name = base + "".join(f"-{role}-{Path(path).stem}" for role, path in (swaps or {}).items())
    if coupling and (explicit_coupling or coupling != DEFAULT_COUPLING):
        name += f"-{coupling}"
    if engine and engine != DEFAULT_ENGINE:
        name += f"-{engine}"
    return name
