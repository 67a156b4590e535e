r"""Anti-sway strategy benchmark: ``crane benchmark [--trajectory fast|slow] [--workers N] [--scheduler ADDR] [--out DIR]``.

The strategies
--------------
============== ============================ ============================ ===========================
name           planner                      controller                   presets
============== ============================ ============================ ===========================
paper-I        CranePlanner                 CraneController              Scenario I (no feedforward, no swing control)
paper-II       CranePlanner                 CraneController              Scenario II (feedforward)
paper-III      CranePlanner                 CraneController              Scenario III (feedforward, swing control)
ZV-fixed       CraneShaperPlanner, ZV       CraneController              Scenario II; shaper at l_design
ZVD-fixed      CraneShaperPlanner, ZVD      CraneController              Scenario II; shaper at l_design
EI-fixed       CraneShaperPlanner, EI       CraneController              Scenario II; shaper at l_design
ZV-scheduled   CraneShaperPlanner, ZV       CraneController              Scenario II; shaper on l_ref
ZVD-scheduled  CraneShaperPlanner, ZVD      CraneController              Scenario II; shaper on l_ref
EI-scheduled   CraneShaperPlanner, EI       CraneController              Scenario II; shaper on l_ref
LQR            CranePlanner                 CraneLqrController           Scenario II (swing control off)
============== ============================ ============================ ===========================

Every strategy runs the paper's experiment of the chosen trajectory (Table 2, three times
forward and back, 4 s dwell) on the same CranePlant.  A preset that an FMU lacks is skipped
(the shaping planner has no ``swing_control``).  ``l_design`` (``--l-design``) is the fixed
shapers' design length, default the mean of the trajectory's l_low and l_high.

The table (``benchmark.csv``, ``benchmark.md``)
-----------------------------------------------
Per strategy, over the moves of the run (the planner's transitions); swing amplitudes are
:math:`\sqrt{\theta^2 + (\dot\theta/\omega)^2}`, :math:`\omega = \sqrt{g/L}`, the larger of X and Y, with
:math:`L` the pendulum's length from the trolley to the load's centre of mass (``l + l_hook``):

* ``peak_swing_deg``: the largest :math:`\max(|\theta_x|, |\theta_y|)` while a move runs (its
  first sample to its first sample at the goal);
* ``residual_end_move_deg``, ``residual_end_dwell_deg``: the swing amplitude when the move ends
  (the planner's first sample at rest) and at the end of the dwell after it, max over moves;
* ``end_error_mm``: the trolley's XY distance from the reference when the move ends, max over moves;
* ``move_duration_s``: from a move's first sample to its first sample at rest (the longest);
* ``settle_s``: per move, the time from its start until the trolley stays within 1 mm of the
  reference and the swing amplitude within 0.2 deg through the end of its dwell; the longest,
  empty (``never`` in the Markdown) if some move never settles within its dwell;
* ``max_abs_u_xy_V``, ``max_abs_u_l_V``: largest voltage of the trolley drives and of the hoist;
* ``u2_xy_V2s``: :math:`\int (u_x^2 + u_y^2)\,dt` over the run, the trolley drives' effort.

Both files hold simulated quantities only (no wall times): the same FMUs give the same files.
Every file is written under a temporary name and renamed when all are done; only then are an
earlier benchmark's files in the folder removed (a refused or interrupted benchmark leaves them
as they were, beside ``error.txt``), and the folder is locked while a benchmark runs.
``swing_overlay.png`` draws the swing of every strategy over the first move and its dwell, on
one time axis from the move's start; ``benchmark_bars.png`` draws the table as bars.

Robustness curves (``robustness.csv``, ``robustness_<axis>.png``)
-----------------------------------------------------------------
One run per strategy and swept value, each the experiment with one repetition (forward and
back), on the sweep engine's Dask executor and worker (``orchestration.studies.sweep.execute`` and
``run_one``): the residual swing is the sweep's ``residual_swing_deg``, the largest swing
amplitude at the end of a dwell.  The axes:

* ``mass``: the plant's load mass ``plant.m`` from 0.5 to 2 times the controller's assumed mass
  (the start value of ``m`` of the paper controller), which every controller keeps assuming;
* ``gust``: a gust of 0 to 1 N on ``plant.f_wind_x`` over the paper's constant-velocity zone of
  the first move, ``[t_b, t_f - t_b]`` (the same window for every strategy; a shaped move's
  constant-velocity zone lies within it);
* ``l_hook``: the distance from the rope's end to the load's centre of mass, 0 to 0.10 m, so
  the pendulum is ``l + l_hook`` while encoders, hoist and every controller and shaper see
  ``l``.  It needs a plant that declares the parameter ``l_hook``; with one that does not, the
  axis is skipped and the command says so.  The swing amplitudes take :math:`\omega` of the
  pendulum, :math:`\sqrt{g/(l + l_{hook})}`, from the load's recorded position.

Errors
------
An unknown strategy name, ``l_design <= 0``, a shaper that does not fit the move (the shaping
planner refuses it when it initializes) and every other configuration problem end the command
at start-up with one :class:`ConfigError` line, before any run: every strategy's system is
built and initialized once first.
"""
from __future__ import annotations

import argparse
import csv
import io
import math
import os
import signal
import sys
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Optional, Sequence, TextIO

import numpy as np

from orchestration.analysis import compute, find_transitions, pendulum_lengths
from orchestration.cosim import interrupts
from orchestration.cosim.config import SystemConfig
from orchestration.cosim.errors import ConfigError, RunInterrupted, SimulationError
from orchestration.cosim.master import Master
from orchestration.cosim.results import Results
from orchestration.crane.fmus import fmu_paths
from orchestration.crane.scenarios import TRAJECTORIES, paper_case
from orchestration.store.folder import RunFolder

#: the FMUs a benchmark uses, by CATALOGUE key
FMU_KEYS = ("plant", "controller", "planner", "shaper_planner", "lqr_controller")
#: gravity of the swing amplitude's pendulum frequency [m/s^2]
G = 9.81
#: the settling band of ``settle_s``
POSITION_MM = 1.0
SWING_DEG = 0.2


@dataclass(frozen=True)
class Strategy:
    """One anti-sway strategy: which planner and controller, the paper case, their parameters."""

    name: str
    description: str
    scenario: str                   # the paper case whose presets apply
    planner: str = "planner"        # CATALOGUE key of the planner FMU
    controller: str = "controller"  # CATALOGUE key of the controller FMU
    planner_parameters: dict = field(default_factory=dict)
    controller_parameters: dict = field(default_factory=dict)

    @property
    def fixed_shaper(self) -> bool:
        return self.planner == "shaper_planner" and self.planner_parameters.get("frequency_mode") == 0


def _shaper(name: str, code: int, mode: int) -> Strategy:
    how = "designed at l_design" if mode == 0 else "scheduled on the reference rope length"
    return Strategy(f"{name}-{'fixed' if mode == 0 else 'scheduled'}",
                    f"{name} input shaper {how}, the paper's controller with feedforward", "II",
                    planner="shaper_planner", planner_parameters={"shaper": code, "frequency_mode": mode})


STRATEGIES: tuple[Strategy, ...] = (
    Strategy("paper-I", "the paper's Scenario I: state feedback only", "I"),
    Strategy("paper-II", "the paper's Scenario II: with the computed-torque feedforward", "II"),
    Strategy("paper-III", "the paper's Scenario III: feedforward and load swing control", "III"),
    _shaper("ZV", 0, 0), _shaper("ZVD", 1, 0), _shaper("EI", 2, 0),
    _shaper("ZV", 0, 1), _shaper("ZVD", 1, 1), _shaper("EI", 2, 1),
    Strategy("LQR", "gain-scheduled LQR anti-sway controller, the paper's planner without swing control", "II",
             controller="lqr_controller"),
)
BY_NAME = {s.name: s for s in STRATEGIES}

#: robustness axes: name -> (label, number of points' values from ``points``)
AXES = ("mass", "gust", "l_hook")
AXIS_LABELS = {"mass": "load mass plant.m [kg] (the controllers assume {assumed:g} kg)",
               "gust": "gust on the load along X over [t_b, t_f - t_b] of the first move [N]",
               "l_hook": "rope end to load centre of mass l_hook [m] (pendulum l + l_hook)"}

#: columns of benchmark.csv, in order, with their Markdown headings and formats
TABLE_COLUMNS = (
    ("peak_swing_deg", "peak swing while moving [deg]", ".3f"),
    ("residual_end_move_deg", "residual swing, end of move [deg]", ".3f"),
    ("residual_end_dwell_deg", "residual swing, end of dwell [deg]", ".3f"),
    ("end_error_mm", "end-of-transition error [mm]", ".3f"),
    ("move_duration_s", "move duration [s]", ".2f"),
    ("settle_s", "settled (1 mm, 0.2 deg) after [s]", ".2f"),
    ("max_abs_u_xy_V", "max abs u X, Y [V]", ".2f"),
    ("max_abs_u_l_V", "max abs u hoist [V]", ".2f"),
    ("u2_xy_V2s", "integral u_x^2 + u_y^2 [V^2 s]", ".1f"),
)
ROBUSTNESS_COLUMNS = ("axis", "value", "strategy", "status", "residual_swing_deg", "peak_swing_deg",
                      "max_end_of_transition_error_mm", "max_abs_u_V", "settling_time_s", "cause")


# -- configuration ---------------------------------------------------------------------------------
def default_fmus(folder: Optional[str | Path] = None) -> dict[str, Path]:
    """{catalogue key: path} of the FMUs a benchmark uses, in ``folder`` (default ./fmus)."""
    return fmu_paths(FMU_KEYS, folder)


def select(names: Optional[list[str]] = None) -> list[Strategy]:
    """The strategies of ``names`` (all, in table order, for None); ConfigError for an unknown one."""
    if names is None:
        return list(STRATEGIES)
    unknown = [n for n in names if n not in BY_NAME]
    if unknown:
        raise ConfigError(f"unknown strategy {', '.join(repr(n) for n in unknown)}; strategies are "
                          f"{', '.join(BY_NAME)}")
    if not names:
        raise ConfigError("no strategy selected")
    return [BY_NAME[n] for n in dict.fromkeys(names)]


def check_l_design(l_design: Optional[float]) -> None:
    """ConfigError unless ``l_design`` is None (the default) or a finite length > 0."""
    if l_design is None:
        return
    if isinstance(l_design, bool) or not isinstance(l_design, (int, float)) or not math.isfinite(l_design) \
            or not l_design > 0.0:
        raise ConfigError(f"l_design = {l_design!r} m: the fixed shapers' design length must be a finite length > 0 "
                          "(leave it out for the mean of the trajectory's l_low and l_high)")


def strategy_config(strategy: Strategy, trajectory: str, fmus: dict, l_design: Optional[float] = None,
                    planner: Optional[dict] = None, plant: Optional[dict] = None,
                    schedules: Sequence = ()) -> SystemConfig:
    """The SystemConfig of one strategy: a paper case with its planner and controller FMUs.

    ``planner`` and ``plant`` are further explicit parameters (every FMU must declare them);
    ``schedules`` drive free inputs (the gust).
    """
    cfg = paper_case(trajectory, strategy.scenario,
                     fmus={"plant": fmus["plant"], "controller": fmus[strategy.controller],
                           "planner": fmus[strategy.planner]})
    planner_params = {**strategy.planner_parameters, **(planner or {})}
    if l_design is not None and strategy.fixed_shaper:
        planner_params["l_design"] = float(l_design)
    params = {"planner": planner_params, "controller": dict(strategy.controller_parameters),
              "plant": dict(plant or {})}
    return replace(cfg, parameters={k: v for k, v in params.items() if v}, schedules=list(schedules))


def _refusal(err: SimulationError) -> str:
    return err.log if getattr(err, "log", None) else str(err)


def validate(strategies: list[Strategy], trajectory: str, fmus: dict, l_design: Optional[float]) -> None:
    """Build and initialize every strategy's system once; ConfigError naming the first refusal.

    Initialization is where an FMU refuses a configuration (a shaper that does not fit the
    move, weights the LQR design refuses); nothing is run.
    """
    if trajectory not in TRAJECTORIES:
        raise ConfigError(f"unknown trajectory {trajectory!r}; choose one of {', '.join(TRAJECTORIES)}")
    check_l_design(l_design)
    needed = sorted({"plant", *(s.planner for s in strategies), *(s.controller for s in strategies)},
                    key=FMU_KEYS.index)
    missing = [str(fmus[k]) for k in needed if not Path(fmus[k]).exists()]
    if missing:
        raise ConfigError(f"FMU file(s) {', '.join(missing)} do not exist; build them with `crane build`")
    for strategy in strategies:
        cfg = strategy_config(strategy, trajectory, fmus, l_design)
        try:
            Master(cfg).initial_values()
        except ConfigError as err:
            raise ConfigError(f"strategy {strategy.name}: {err}") from None
        except SimulationError as err:
            raise ConfigError(f"strategy {strategy.name}: the {err.component} refuses its configuration: "
                              f"{_refusal(err)}") from None


# -- the table ---------------------------------------------------------------------------------------
def swing_amplitude(r: Results, g: float = G) -> np.ndarray:
    """Per row: max over X, Y of sqrt(theta^2 + (omega/w)^2), w = sqrt(g/L), in degrees (L: the
    pendulum's length, :func:`orchestration.analysis.metrics.pendulum_lengths`)."""
    w = np.sqrt(g / pendulum_lengths(r))
    return np.degrees(np.maximum(np.hypot(r["plant.theta_x"], r["plant.omega_x"] / w),
                                 np.hypot(r["plant.theta_y"], r["plant.omega_y"] / w)))


def _settle_time(err_mm: np.ndarray, amp: np.ndarray, h: float) -> Optional[float]:
    """Time from the first row until err and amp stay within the band through the last row."""
    ok = (err_mm <= POSITION_MM) & (amp <= SWING_DEG)
    if not ok[-1]:
        return None
    bad = np.flatnonzero(~ok)
    return float((bad[-1] + 1) * h) if bad.size else 0.0


def table_metrics(r: Results, g: float = G) -> dict:
    """The benchmark's figures of one run (module docstring), plus the first move's traces."""
    h = float(r.meta.get("step_size", 0.01))
    transitions, _ = find_transitions(r)
    n = r.data.shape[0] - 1
    amp = swing_amplitude(r, g)
    swing = np.degrees(np.maximum(np.abs(r["plant.theta_x"]), np.abs(r["plant.theta_y"])))
    x, y = r["plant.x"], r["plant.y"]
    x_ref, y_ref = r["planner.x_ref"], r["planner.y_ref"]
    peak: list[float] = []
    res_move: list[float] = []
    res_dwell: list[float] = []
    end_err: list[float] = []
    durations: list[float] = []
    settle: list[float] = []
    settled = True
    for t in transitions:
        if t.end is None:
            continue
        peak.append(float(swing[t.first:t.end + 1].max()))
        res_move.append(float(amp[t.end]))
        end_err.append(1e3 * math.hypot(x[t.end] - x_ref[min(t.end + 1, n)], y[t.end] - y_ref[min(t.end + 1, n)]))
        durations.append((t.end - t.first) * h)
        if t.dwell is None:
            continue
        last = t.dwell[1] + 1
        res_dwell.append(float(amp[last]))
        rows = np.arange(t.first, last + 1)
        ref_rows = np.minimum(rows + 1, n)
        err_mm = 1e3 * np.hypot(x[rows] - x_ref[ref_rows], y[rows] - y_ref[ref_rows])
        s = _settle_time(err_mm, amp[rows], h)
        if s is None:
            settled = False
        else:
            settle.append(s)
    ux, uy, ul = r["controller.u_x"][1:], r["controller.u_y"][1:], r["controller.u_l"][1:]
    out: dict[str, Any] = {
        "peak_swing_deg": max(peak) if peak else None,
        "residual_end_move_deg": max(res_move) if res_move else None,
        "residual_end_dwell_deg": max(res_dwell) if res_dwell else None,
        "end_error_mm": max(end_err) if end_err else None,
        "move_duration_s": max(durations) if durations else None,
        "settle_s": max(settle) if settle and settled else None,
        "max_abs_u_xy_V": float(max(np.abs(ux).max(), np.abs(uy).max())),
        "max_abs_u_l_V": float(np.abs(ul).max()),
        "u2_xy_V2s": float(h * (np.dot(ux, ux) + np.dot(uy, uy))),
    }
    first = next((t for t in transitions if t.end is not None), None)
    if first is not None and first.end is not None:
        last = (first.dwell[1] + 1) if first.dwell is not None else first.end
        span = slice(first.first, last + 1)
        out["trace"] = {"t": r.time[span] - r.time[first.first], "theta_x_deg": np.degrees(r["plant.theta_x"][span]),
                        "theta_y_deg": np.degrees(r["plant.theta_y"][span]), "amplitude_deg": amp[span],
                        "move_end_s": (first.end - first.first) * h}
    out["complete"] = bool(r.complete)
    out["metrics"] = compute(r, g)
    return out


def run_table(strategies: list[Strategy], trajectory: str, fmus: dict, l_design: Optional[float] = None,
              stream: Optional[TextIO] = None) -> dict[str, dict]:
    """Run every strategy on the paper's experiment in this process: {name: table_metrics}."""
    out = {}
    for i, s in enumerate(strategies):
        started = time.perf_counter()
        r = Master(strategy_config(s, trajectory, fmus, l_design)).run()
        out[s.name] = table_metrics(r)
        if stream is not None:
            print(f"benchmark {trajectory}: {s.name:<14} {i + 1}/{len(strategies)} "
                  f"({time.perf_counter() - started:.1f} s)", file=stream, flush=True)
    return out


def _format(value, fmt: str) -> str:
    return "" if value is None else format(value, fmt)


def table_csv(rows: dict[str, dict], trajectory: str) -> str:
    """benchmark.csv: one row per strategy, full precision (repr of the floats)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["trajectory", "strategy"] + [c for c, _, _ in TABLE_COLUMNS])
    for name, m in rows.items():
        w.writerow([trajectory, name] + ["" if m[c] is None else repr(float(m[c])) for c, _, _ in TABLE_COLUMNS])
    return buf.getvalue()


def table_markdown(rows: dict[str, dict], trajectory: str, l_design: Optional[float]) -> str:
    """benchmark.md: the table, formatted, with what each column means."""
    design = f"{l_design:g} m" if l_design is not None else "the mean of l_low and l_high"
    lines = [f"# Anti-sway benchmark, {trajectory} trajectory", "",
             f"The paper's experiment (Table 2, {trajectory}: three times forward and back, 4 s dwell) on the "
             f"same CranePlant; fixed shapers designed at {design}. Maxima over the six moves. "
             "Swing amplitude sqrt(theta^2 + (theta_dot/omega)^2), omega = sqrt(g/L), L = l + l_hook, the larger of X and Y. "
             "`never`: some move is not within 1 mm and 0.2 deg by the end of its dwell.", ""]
    heads = ["strategy"] + [head for _, head, _ in TABLE_COLUMNS]
    lines.append("| " + " | ".join(heads) + " |")
    lines.append("|" + "|".join(["---"] + ["---:"] * len(TABLE_COLUMNS)) + "|")
    for name, m in rows.items():
        cells = [name]
        for c, _, fmt in TABLE_COLUMNS:
            cells.append("never" if c == "settle_s" and m[c] is None else _format(m[c], fmt))
        lines.append("| " + " | ".join(cells) + " |")
    lines.append("")
    lines += [f"- **{s.name}**: {s.description}." for s in STRATEGIES if s.name in rows]
    return "\n".join(lines) + "\n"


# -- robustness --------------------------------------------------------------------------------------
def _start_value(path: Path, name: str) -> Optional[float]:
    from fmpy import read_model_description

    for v in read_model_description(str(path), validate=False).modelVariables:
        if v.name == name and v.start is not None:
            return float(v.start)
    return None


def plant_declares(fmus: dict, name: str) -> bool:
    """Whether the plant FMU has a parameter ``name``."""
    from fmpy import read_model_description

    return any(v.name == name and v.causality == "parameter"
               for v in read_model_description(str(fmus["plant"]), validate=False).modelVariables)


def robustness_values(axis: str, points: int, assumed_mass: float) -> list[float]:
    """The swept values of one axis (``points`` evenly spaced, the ends included)."""
    lo, hi = {"mass": (0.5 * assumed_mass, 2.0 * assumed_mass), "gust": (0.0, 1.0), "l_hook": (0.0, 0.10)}[axis]
    return [float(v) for v in np.round(np.linspace(lo, hi, points), 12)]


def robustness_tasks(strategies: list[Strategy], trajectory: str, fmus: dict, axes: list[str], points: int,
                     l_design: Optional[float] = None) -> list[dict]:
    """One sweep task per (axis, value, strategy): the experiment with one repetition."""
    from orchestration.studies.sweep import gust_schedules
    from planner_fmu.variables import TABLE_2

    row = TABLE_2[trajectory]
    assumed = _start_value(fmus["controller"], "m") or 0.8
    tasks: list[dict] = []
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
                tasks.append({"index": len(tasks), "config": cfg, "settling": {"position_mm": POSITION_MM,
                                                                                "swing_deg": SWING_DEG},
                              "parameters": {"axis": axis, "value": value, "strategy": s.name}})
    return tasks


def robustness_csv(rows: list) -> str:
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


# -- figures -----------------------------------------------------------------------------------------
def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _style(i: int) -> dict:
    colors = ("tab:gray", "black", "tab:brown", "tab:blue", "tab:orange", "tab:green", "tab:cyan", "tab:red",
              "tab:olive", "tab:purple")
    return {"color": colors[i % len(colors)], "ls": ("-", "--", "-.", ":")[(i // len(colors)) % 4]}


def _save(fig, path: Path) -> Path:
    tmp = path.with_name(f".{path.name}.tmp")
    fig.savefig(tmp, dpi=110, format="png", metadata={"Software": None})
    _plt().close(fig)
    return tmp


def figure_overlay(rows: dict[str, dict], trajectory: str, path: Path) -> Path:
    plt = _plt()
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    for i, (name, m) in enumerate(rows.items()):
        tr = m.get("trace")
        if tr is None:
            continue
        a1.plot(tr["t"], tr["theta_x_deg"], lw=1.0, label=name, **_style(i))
        a2.plot(tr["t"], tr["amplitude_deg"], lw=1.0, **_style(i))
        a2.axvline(tr["move_end_s"], lw=0.6, alpha=0.6, **{**_style(i), "ls": ":"})
    a1.set_ylabel("theta_x [deg]")
    a2.set_ylabel("swing amplitude [deg]")
    a2.set_yscale("log")
    a2.set_ylim(bottom=1e-3)
    a2.set_xlabel("time from the start of the first move [s] (dotted: the move's end)")
    a1.set_title(f"swing over the first move and its dwell, {trajectory} trajectory")
    for a in (a1, a2):
        a.grid(alpha=0.3)
    fig.legend(loc="lower center", ncols=5, fontsize=8, frameon=False)
    fig.subplots_adjust(left=0.08, right=0.98, top=0.94, bottom=0.16, hspace=0.08)
    return _save(fig, path)


def figure_bars(rows: dict[str, dict], trajectory: str, path: Path) -> Path:
    plt = _plt()
    names = list(rows)
    fig, axes = plt.subplots(3, 3, figsize=(13, 9))
    for ax, (column, head, _) in zip(axes.flat, TABLE_COLUMNS):
        values = [rows[n][column] for n in names]
        finite = [v for v in values if v is not None]
        top = max(finite) if finite else 1.0
        heights = [v if v is not None else 0.0 for v in values]
        bars = ax.bar(range(len(names)), heights, color=[_style(i)["color"] for i in range(len(names))])
        for b, v in zip(bars, values):
            if v is None:
                ax.text(b.get_x() + b.get_width() / 2, 0.02 * top, "never", rotation=90, ha="center",
                        va="bottom", fontsize=7)
        ax.set_title(head, fontsize=9)
        ax.set_xticks(range(len(names)))
        ax.set_xticklabels(names, rotation=60, ha="right", fontsize=7)
        ax.tick_params(axis="y", labelsize=7)
        ax.grid(axis="y", alpha=0.3)
    fig.suptitle(f"anti-sway benchmark, {trajectory} trajectory")
    fig.subplots_adjust(left=0.05, right=0.99, top=0.93, bottom=0.1, hspace=0.75, wspace=0.25)
    return _save(fig, path)


def figure_robustness(rows: list, axis: str, label: str, path: Path) -> Path:
    plt = _plt()
    fig, ax = plt.subplots(figsize=(9, 5.5))
    names = list(dict.fromkeys(r["parameters"]["strategy"] for r in rows))
    for i, name in enumerate(names):
        pts = sorted((r["parameters"]["value"], r.get("residual_swing_deg")) for r in rows
                     if r["parameters"]["strategy"] == name and r["parameters"]["axis"] == axis
                     and r["status"] == "complete" and r.get("residual_swing_deg") is not None)
        if pts:
            ax.plot(*zip(*pts), marker="o", ms=3, lw=1.2, label=name, **_style(i))
    ax.set_yscale("log")
    ax.set_xlabel(label)
    ax.set_ylabel("residual swing at the end of the dwells [deg]")
    ax.set_title(f"robustness: {axis}")
    ax.grid(alpha=0.3, which="both")
    fig.legend(loc="lower center", ncols=5, fontsize=8, frameon=False)
    fig.subplots_adjust(left=0.1, right=0.98, top=0.93, bottom=0.24)
    return _save(fig, path)


# -- the command ---------------------------------------------------------------------------------------
@dataclass
class BenchmarkRun:
    """What :func:`run_benchmark` returns."""

    table: dict
    robustness: list
    skipped: list
    written: list
    table_s: float
    robustness_s: float            # the robustness sweep, the cluster's start-up included
    workers: int = 0
    cluster_startup_s: float = 0.0


#: what a benchmark writes into its folder (and removes there first, with its figures and temporary files)
OUTPUTS = ("benchmark.csv", "benchmark.md", "robustness.csv", "swing_overlay.png", "benchmark_bars.png")


def _remove_earlier(out: Path) -> None:
    """Remove what an earlier benchmark left in ``out`` (just before this one's files go in)."""
    for name in OUTPUTS + ("error.txt",):
        (out / name).unlink(missing_ok=True)
    for path in out.glob("robustness_*.png"):
        path.unlink()


def _stage_text(out: Path, name: str, text: str) -> Path:
    tmp = out / f".{name}.tmp"
    tmp.write_text(text)
    return tmp


def _stage_outputs(out: Path, table: dict, rows: list, trajectory: str, l_design: Optional[float], figures: bool,
                   axes: list[str], fmus: dict) -> dict[Path, Path]:
    """Every output under a temporary name: {final path: temporary path}."""
    staged = {out / "benchmark.csv": _stage_text(out, "benchmark.csv", table_csv(table, trajectory)),
              out / "benchmark.md": _stage_text(out, "benchmark.md", table_markdown(table, trajectory, l_design))}
    if axes:
        staged[out / "robustness.csv"] = _stage_text(out, "robustness.csv", robustness_csv(rows))
    if figures:
        staged[out / "swing_overlay.png"] = figure_overlay(table, trajectory, out / "swing_overlay.png")
        staged[out / "benchmark_bars.png"] = figure_bars(table, trajectory, out / "benchmark_bars.png")
        assumed = _start_value(fmus["controller"], "m") or 0.8
        for axis in axes:
            name = f"robustness_{axis}.png"
            staged[out / name] = figure_robustness(rows, axis, AXIS_LABELS[axis].format(assumed=assumed), out / name)
    return staged


def run_benchmark(trajectory: str = "fast", fmus: Optional[dict] = None, out: Optional[Path] = None,
                  strategies: Optional[list[str]] = None, l_design: Optional[float] = None,
                  workers: Optional[int] = None, scheduler: Optional[str] = None, robustness: bool = True,
                  points: int = 6, axes: Optional[list[str]] = None, figures: bool = True,
                  stream: Optional[TextIO] = None) -> BenchmarkRun:
    """The whole benchmark: validate, run the table, run the robustness sweep, write the files.

    Raises
    ------
    ConfigError
        At start-up, before any run (module docstring).
    """
    from orchestration.studies.sweep import check_cluster_args

    fmus = {**default_fmus(), **(fmus or {})}
    chosen = select(strategies)
    if points < 2:
        raise ConfigError(f"--points = {points}: a robustness curve needs at least 2 values")
    axes = list(AXES if axes is None else axes)
    bad = [a for a in axes if a not in AXES]
    if bad:
        raise ConfigError(f"unknown robustness axis {', '.join(bad)}; axes are {', '.join(AXES)}")
    if robustness:
        check_cluster_args(workers, scheduler)
    validate(chosen, trajectory, fmus, l_design)
    skipped = []
    if robustness and "l_hook" in axes and not plant_declares(fmus, "l_hook"):
        axes.remove("l_hook")
        skipped.append(f"robustness axis l_hook skipped: the plant {Path(fmus['plant']).name} declares no "
                       "parameter l_hook (the distance from the rope's end to the load's centre of mass)")
    tasks = robustness_tasks(chosen, trajectory, fmus, axes, points, l_design) if robustness else []
    if tasks:
        Master(tasks[0]["config"])           # a ConfigError names the first problem, before any run
    out = Path(out) if out is not None else Path("results") / f"benchmark-{trajectory}"
    # one run per folder, nothing of an earlier benchmark lost: its files stay until this one's
    # are complete; SIGINT/SIGTERM stop between runs and leave error.txt beside them
    with interrupts.deferred(), RunFolder(out) as folder:
        try:
            return _run_into(folder.path, chosen, trajectory, fmus, l_design, tasks, workers, scheduler,
                             figures, axes, skipped, stream)
        except (KeyboardInterrupt, interrupts.Interrupted, RunInterrupted) as err:
            signum = getattr(err, "signum", signal.SIGINT)
            folder.fail("benchmark interrupted before its files were written")
            raise RunInterrupted(0.0, signum) from None


def _run_into(out: Path, chosen, trajectory, fmus, l_design, tasks, workers, scheduler, figures, axes, skipped,
              stream) -> BenchmarkRun:
    for message in skipped:
        if stream is not None:
            print(f"crane: note: {message}", file=stream)
    started = time.perf_counter()
    table = run_table(chosen, trajectory, fmus, l_design, stream=stream)
    interrupts.check()
    table_s = time.perf_counter() - started
    rows, robustness_s, n_workers, startup_s = [], 0.0, 0, 0.0
    if tasks:
        from orchestration.studies.sweep import execute

        if stream is not None:
            where = f"the cluster at {scheduler}" if scheduler else \
                f"a local cluster of {workers or os.cpu_count()} worker processes"
            print(f"benchmark {trajectory}: {len(tasks)} robustness runs on {where}", file=stream, flush=True)
        started = time.perf_counter()
        run = execute(tasks, workers=workers, scheduler=scheduler)
        if run.interrupted:
            raise KeyboardInterrupt
        rows, n_workers, startup_s = run.rows, run.workers, run.startup_s
        robustness_s = time.perf_counter() - started
    try:
        staged = _stage_outputs(out, table, rows, trajectory, l_design, figures, axes if tasks else [], fmus)
        interrupts.check()
    except BaseException:
        for tmp in out.glob(".*.tmp"):
            tmp.unlink(missing_ok=True)
        raise
    _remove_earlier(out)
    for final, tmp in staged.items():
        os.replace(tmp, final)
    return BenchmarkRun(table, rows, skipped, list(staged), table_s, robustness_s, n_workers, startup_s)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``crane benchmark``."""
    parser.add_argument("--trajectory", choices=tuple(TRAJECTORIES), default="fast",
                        help="paper trajectory (default fast)")
    parser.add_argument("--workers", type=int, default=None,
                        help="local Dask worker processes of the robustness runs (default: cores)")
    parser.add_argument("--scheduler", help="address of an existing Dask scheduler (instead of a local cluster)")
    parser.add_argument("--out", help="output folder (default results/benchmark-<trajectory>)")
    parser.add_argument("--strategies", metavar="NAMES",
                        help=f"comma-separated subset of {', '.join(BY_NAME)} (default all)")
    parser.add_argument("--l-design", type=float, default=None, metavar="M",
                        help="design rope length of the fixed shapers [m] (default: mean of l_low and l_high)")
    parser.add_argument("--points", type=int, default=6, help="values per robustness axis (default 6)")
    parser.add_argument("--no-robustness", action="store_true", help="only the table, no robustness sweep")
    parser.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    parser.add_argument("--fmu-dir", help="folder of the FMUs (default: fmus/ of the checkout)")


def run_benchmark_command(args: argparse.Namespace) -> int:
    """``crane benchmark``: run, write, print the table and where the files are."""
    names = None if not args.strategies else [n.strip() for n in args.strategies.split(",") if n.strip()]
    fmus = default_fmus(Path(args.fmu_dir)) if args.fmu_dir else None
    result = run_benchmark(args.trajectory, fmus=fmus, out=Path(args.out) if args.out else None,
                           strategies=names, l_design=args.l_design, workers=args.workers,
                           scheduler=args.scheduler, robustness=not args.no_robustness, points=args.points,
                           figures=not args.no_figures, stream=sys.stderr)
    print(table_markdown(result.table, args.trajectory, args.l_design), end="")
    failed = [r for r in result.robustness if r["status"] != "complete"]
    if result.robustness:
        print(f"robustness: {len(result.robustness)} runs in {result.robustness_s:.1f} s on {result.workers} "
              f"workers (cluster start {result.cluster_startup_s:.1f} s), {len(failed)} failed or crashed")
    for message in result.skipped:
        print(f"note: {message}")
    for path in result.written:
        print(f"  wrote {path}")
    return 0
