"""The configuration of a run, as data, and the checks of its values.

:class:`SystemConfig` is everything a run needs (components, parameters and presets, name
mappings, schedules, coupling, step and stop times); :class:`Schedule` drives an input no
component feeds.  :func:`coerce` and :func:`check_stop_time` are the typed-value rules that
scenario files, the command line and SSP files all go through.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Optional, Union

import numpy as np

from orchestration.cosim.errors import ConfigError
from orchestration.cosim.rules import NO_RULES, Rules

if TYPE_CHECKING:
    from fmpy.model_description import ScalarVariable

COUPLINGS = ("gauss-seidel", "jacobi")


@dataclass
class Schedule:
    """A time schedule for a free input: zero-order hold of ``values`` from each of ``times`` on."""

    target: str                 # "component.input"
    times: list[float]
    values: list[float]

    def sample(self, t: np.ndarray, before: float = np.nan) -> np.ndarray:
        """Values at times ``t`` [s]; ``before`` until the first time (the input's start value).

        The master refuses non-finite schedule values, so NaN can mark "before the first time".
        """
        times = np.asarray(self.times, float)
        values = np.asarray(self.values, float)
        idx = np.searchsorted(times, t + 1e-9, side="right") - 1
        return np.where(idx >= 0, values[np.clip(idx, 0, None)], before)


@dataclass
class SystemConfig:
    """Everything a run needs, as data.

    ``components`` is ordered in dataflow (Gauss-Seidel) order.  ``parameters`` are set
    explicitly (a component that lacks one is an error); ``presets`` are soft: each applies
    only where the FMU declares it (the paper's switches), and the run records the ones it
    skipped.  ``init_links`` copy an output of an initialized component into a parameter of a
    later one before it initializes, e.g. the plant starts where the planner's reference
    starts; they are soft like presets.  ``renames`` map, per component, an FMU's own variable
    names to system (domain) names.
    """

    components: dict[str, Path]
    parameters: dict[str, dict[str, object]] = field(default_factory=dict)
    presets: dict[str, dict[str, object]] = field(default_factory=dict)
    renames: dict[str, dict[str, str]] = field(default_factory=dict)
    free_inputs: tuple[str, ...] = ()
    #: inputs ("component.input") left at their start value on purpose: no producer is looked for
    allow_unconnected: tuple[str, ...] = ()
    init_links: tuple[tuple[str, str, str, str], ...] = ()
    #: the domain's rules (the roles, what each must declare, ...); the default knows none
    rules: Rules = NO_RULES
    schedules: list[Schedule] = field(default_factory=list)
    coupling: str = "gauss-seidel"
    step_size: float = 0.01
    start_time: float = 0.0
    stop_time: Optional[float] = None
    #: (component, Boolean output): stop once it is true.  Without that output the run ends at
    #: the component's DefaultExperiment stopTime, and without one it cannot start.
    stop_when: Optional[tuple[str, str]] = None
    #: (component, output) read after initialization that estimates the end of the run: what an
    #: exported system (SSP, OSP) uses as its fixed stop time when ``stop_when`` has none
    stop_estimate: Optional[tuple[str, str]] = None
    #: explicit connections (source, output, target, input) by the FMUs' own names, e.g. from an
    #: SSD; None: by system name
    connections: Optional[tuple[tuple[str, str, str, str], ...]] = None
    max_time: float = 3600.0
    #: recording: seconds between recorded rows (None: every step) and globs over
    #: "<component>.<variable>" selecting the recorded columns (None: all)
    output_interval: Optional[float] = None
    record: Optional[tuple[str, ...]] = None


#: the most steps one run may take (a larger stop time is a typing error, not an experiment)
MAX_STEPS = 10 ** 8


def check_stop_time(stop_time: object, start_time: float, step_size: float) -> list[str]:
    """Problems of a stop time [s]: it must be a finite number after the start, at most MAX_STEPS steps."""
    if isinstance(stop_time, bool) or not isinstance(stop_time, (int, float)) or not np.isfinite(stop_time):
        return [f"stop_time = {stop_time!r} must be a finite number of seconds in "
                f"({start_time:g}, {start_time + MAX_STEPS * step_size:g}] s"]
    steps = (stop_time - start_time) / step_size
    if not 1 <= round(steps) <= MAX_STEPS:
        return [f"stop_time = {stop_time:g} s is outside its valid range "
                f"[{start_time + step_size:g}, {start_time + MAX_STEPS * step_size:g}] s "
                f"(at least one and at most {MAX_STEPS:.0e} steps of {step_size:g} s)"]
    return []


def coerce(var: ScalarVariable, value: object, label: str) -> Union[float, int, bool]:
    """``value`` as the FMI type of ``var``; ConfigError unless it has that type already.

    A Real takes integers and floats (never strings or booleans); Integer and Boolean take
    only their own type.  numpy scalars count as the Python type they hold.
    """
    if isinstance(value, np.generic):
        value = value.item()
    if var.type == "Real" and isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    if var.type in ("Integer", "Enumeration") and isinstance(value, int) and not isinstance(value, bool):
        return int(value)
    if var.type == "Boolean" and isinstance(value, bool):
        return value
    kind = "a number" if var.type == "Real" else ("an integer" if var.type == "Integer" else "true or false")
    raise ConfigError(f"{label} is {var.type}: it takes {kind}, not {value!r}")
