"""Known constraints between parameters, checked on a sweep's drawn ranges before any run.

A run whose parameters break one of them is refused by an FMU while it initializes, one run at
a time; a sweep whose ranges reach such a corner would spend its cluster on refusals.  So the
ranges are checked once, in the driver: every corner of the box the drawn columns span (each
column's extremes: a bounded distribution's support, else the extremes of its samples), with
the fixed and start values for the rest.  The one constraint known today is the planner's
eq. (43): under load swing control, ``k_theta >= 1.5*|l_dot|max`` with
``|l_dot|max = 2*|l_low - l_high|/t_b``.
"""
from __future__ import annotations

import itertools
from typing import Any, Mapping, Optional

from fmpy import read_model_description

from orchestration.cosim.errors import ConfigError
from orchestration.studies.sweep.spec import SweepSpec
from planner_fmu.variables import EQ43_FACTOR, FROM_TRAJECTORY, TABLE_2, TRAJECTORIES

__all__ = ["EQ43", "eq43_margin", "check_constraints"]

#: the constraint as the refusal names it
EQ43 = (f"eq. (43): k_theta >= {EQ43_FACTOR:g}*|l_dot|max, |l_dot|max = 2*|l_low - l_high|/t_b, "
        "under swing control")
#: the planner parameters eq. (43) reads
_EQ43_NAMES = ("trajectory", "t_b", "l_low", "l_high", "swing_control", "enforce_eq43", "k_theta_x", "k_theta_y")


def _resolved(values: Mapping[str, Any], name: str) -> float:
    """t_b, l_low or l_high: the value, or the selected trajectory's where it is the sentinel."""
    value = float(values[name])
    if value != FROM_TRAJECTORY:
        return value
    row = TRAJECTORIES[int(values["trajectory"])] if 0 <= int(values["trajectory"]) < len(TRAJECTORIES) else None
    return float(TABLE_2[row][name]) if row is not None else value


def eq43_margin(values: Mapping[str, Any]) -> Optional[float]:
    """``min(k_theta_x, k_theta_y) - 1.5*|l_dot|max`` [m/s] of one set of planner parameters;
    None where eq. (43) does not apply (no swing control, or the planner told to run anyway)."""
    if not bool(values["swing_control"]) or not bool(values["enforce_eq43"]):
        return None
    t_b = _resolved(values, "t_b")
    if t_b <= 0:
        return None                       # the planner refuses it with its own message
    l_dot = 2.0 * abs(_resolved(values, "l_low") - _resolved(values, "l_high")) / t_b
    return min(float(values["k_theta_x"]), float(values["k_theta_y"])) - EQ43_FACTOR * l_dot


def _planner_values(spec: SweepSpec) -> Optional[dict[str, Any]]:
    """The planner's fixed values (the base case's, else its start values); None if the planner
    FMU lacks a parameter eq. (43) reads (another planner: the constraint is not known)."""
    path = spec.base.components.get("planner")
    if path is None:
        return None
    md = read_model_description(str(path), validate=False)
    starts = {v.name: v.start for v in md.modelVariables if v.causality == "parameter"}
    if not all(name in starts for name in _EQ43_NAMES):
        return None
    values: dict[str, Any] = {}
    for name in _EQ43_NAMES:
        start = starts[name]
        values[name] = start.lower() == "true" if isinstance(start, str) and start.lower() in ("true", "false") \
            else float(start)
    values.update({k: v for k, v in spec.base.parameters.get("planner", {}).items() if k in _EQ43_NAMES})
    return values


def _extremes(spec: SweepSpec, samples: list[dict[str, Any]], column: str) -> list:
    """The extreme values of a drawn column: its distribution's support, else its samples'."""
    dist = dict(spec.distributions)[column]
    support = dist.support()
    if support is not None:
        return sorted(set(support), key=float) if dist.kind != "choice" else list(dict.fromkeys(support))
    drawn = [float(s[column]) for s in samples]
    return [min(drawn), max(drawn)]


def check_constraints(spec: SweepSpec, samples: list[dict[str, Any]]) -> None:
    """ConfigError, one line naming the constraint, if a corner of the drawn ranges breaks eq. (43)."""
    fixed = _planner_values(spec)
    if fixed is None:
        return
    drawn = [f"planner.{n}" for n in _EQ43_NAMES if f"planner.{n}" in dict(spec.distributions)]
    if not drawn:
        return
    worst: Optional[tuple[float, dict]] = None
    for corner in itertools.product(*(_extremes(spec, samples, c) for c in drawn)):
        values = {**fixed, **{c.partition(".")[2]: v for c, v in zip(drawn, corner)}}
        margin = eq43_margin(values)
        if margin is not None and margin < 0 and (worst is None or margin < worst[0]):
            worst = (margin, dict(zip(drawn, corner)))
    if worst is None:
        return
    broken = sum(1 for s in samples
                 if (m := eq43_margin({**fixed, **{c.partition(".")[2]: s[c] for c in drawn}})) is not None and m < 0)
    at = ", ".join(f"{c} = {float(v):g}" for c, v in worst[1].items())
    raise ConfigError(f"{spec.path.name}: the drawn range of {', '.join(drawn)} breaks {EQ43} "
                      f"(short by {-worst[0]:.4g} m/s at {at}; {broken} of {spec.runs} drawn runs would be "
                      "refused): narrow the range, raise k_theta or turn swing_control off")
