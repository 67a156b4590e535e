r"""Robustness curves of the benchmark (``robustness.csv``): the residual swing against a swept value.

One run per strategy and swept value, each the experiment with one repetition (forward and
back), on the sweep engine's Dask executor and worker (:func:`orchestration.studies.sweep.execute`
and ``run_one``): the residual swing is the sweep's ``residual_swing_deg``, the largest swing
amplitude at the end of a dwell.  The axes:

* ``mass``: the plant's load mass ``plant.m`` from 0.5 to 2 times the controller's assumed mass
  (the start value of ``m`` of the paper controller), which every controller keeps assuming;
* ``gust``: a gust of 0 to 1 N on ``plant.f_wind_x`` over the paper's constant-velocity zone of
  the first move, ``[t_b, t_f - t_b]`` (the same window for every strategy; a shaped move's
  constant-velocity zone lies within it);
* ``l_hook``: the distance from the rope's end to the load's centre of mass, 0 to 0.10 m, so
  the pendulum is ``l + l_hook`` while encoders, hoist and every controller and shaper see
  ``l``.  It needs a plant that declares the parameter ``l_hook`` (:func:`plant_declares`).  The
  swing amplitudes take the pendulum's frequency :math:`\sqrt{g/(l + l_{hook})}` from the load's
  recorded position.
"""
from __future__ import annotations

import csv
import io
from pathlib import Path
from typing import Optional

import numpy as np
from fmpy import read_model_description

from orchestration.studies.benchmark.strategies import Strategy, strategy_config
from orchestration.studies.benchmark.table import POSITION_MM, SWING_DEG
from orchestration.studies.sweep.sampling import gust_schedules
from orchestration.studies.sweep.worker import Row, Task
from planner_fmu.variables import TABLE_2

__all__ = ["AXES", "AXIS_LABELS", "ROBUSTNESS_COLUMNS", "start_value", "plant_declares", "assumed_mass",
           "robustness_values", "robustness_tasks", "robustness_csv"]

#: the robustness axes, and the label of each on its figure
AXES = ("mass", "gust", "l_hook")
AXIS_LABELS = {"mass": "load mass plant.m [kg] (the controllers assume {assumed:g} kg)",
               "gust": "gust on the load along X over [t_b, t_f - t_b] of the first move [N]",
               "l_hook": "rope end to load centre of mass l_hook [m] (pendulum l + l_hook)"}
#: columns of robustness.csv
ROBUSTNESS_COLUMNS = ("axis", "value", "strategy", "status", "residual_swing_deg", "peak_swing_deg",
                      "max_end_of_transition_error_mm", "max_abs_u_V", "settling_time_s", "cause")


def start_value(path: Path, name: str) -> Optional[float]:
    """The start value of variable ``name`` of the FMU at ``path`` (None if it has none)."""
    for v in read_model_description(str(path), validate=False).modelVariables:
        if v.name == name and v.start is not None:
            return float(v.start)
    return None


def plant_declares(fmus: dict, name: str) -> bool:
    """Whether the plant FMU has a parameter ``name``."""
    return any(v.name == name and v.causality == "parameter"
               for v in read_model_description(str(fmus["plant"]), validate=False).modelVariables)


def assumed_mass(fmus: dict) -> float:
    """The load mass the controllers assume [kg]: the start value of the paper controller's ``m``."""
    return start_value(fmus["controller"], "m") or 0.8


def robustness_values(axis: str, points: int, assumed_mass: float) -> list[float]:
    """The swept values of one axis (``points`` evenly spaced, the ends included)."""
    lo, hi = {"mass": (0.5 * assumed_mass, 2.0 * assumed_mass), "gust": (0.0, 1.0), "l_hook": (0.0, 0.10)}[axis]
    return [float(v) for v in np.round(np.linspace(lo, hi, points), 12)]


def robustness_tasks(strategies: list[Strategy], trajectory: str, fmus: dict, axes: list[str], points: int,
                     l_design: Optional[float] = None) -> list[Task]:
    """One sweep task per (axis, value, strategy): the experiment with one repetition."""
    row = TABLE_2[trajectory]
    assumed = assumed_mass(fmus)
    tasks: list[Task] = []
    for axis in axes:
        for value in robustness_values(axis, points, assumed):
            for s in strategies:
                plant: dict[str, float] = {}
                schedules: list = []
                if axis == "mass":
                    plant["m"] = value
                elif axis == "l_hook":
                    plant["l_hook"] = value
                else:
                    schedules = gust_schedules(value, 0.0, row["t_b"], row["t_f"] - 2.0 * row["t_b"])
                cfg = strategy_config(s, trajectory, fmus, l_design, planner={"repetitions": 1}, plant=plant,
                                      schedules=schedules)
                tasks.append(Task(index=len(tasks), config=cfg, settling={"position_mm": POSITION_MM,
                                                                          "swing_deg": SWING_DEG},
                                  parameters={"axis": axis, "value": value, "strategy": s.name}))
    return tasks


def robustness_csv(rows: list[Row]) -> str:
    """robustness.csv: one row per run, full precision (repr of the floats)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(ROBUSTNESS_COLUMNS)
    for r in rows:
        p = r["parameters"]
        cells = [p["axis"], repr(float(p["value"])), p["strategy"], r["status"]]
        for c in ROBUSTNESS_COLUMNS[4:-1]:
            v = r.get(c)
            cells.append("" if v is None else repr(float(v)))
        cells.append(r.get("cause", ""))
        w.writerow(cells)
    return buf.getvalue()
