r"""The benchmark's table: the figures of each strategy's run (``benchmark.csv``, ``benchmark.md``).

Per strategy, over the moves of the run (the planner's transitions); swing amplitudes are
:math:`\sqrt{\theta^2 + (\dot\theta/\omega)^2}`, :math:`\omega = \sqrt{g/L}`, the larger of X and Y, with
:math:`L` the pendulum's length from the trolley to the load's centre of mass (``l + l_hook``,
:func:`orchestration.analysis.largest_swing_amplitude_deg`):

* ``peak_swing_deg``: the largest :math:`\max(|\theta_x|, |\theta_y|)` while a move runs (its
  first sample to its first sample at the goal);
* ``residual_end_move_deg``, ``residual_end_dwell_deg``: the swing amplitude when the move ends
  (the planner's first sample at rest) and at the end of the dwell after it, max over moves;
* ``end_error_mm``: the trolley's XY distance from the reference when the move ends, max over moves;
* ``move_duration_s``: from a move's first sample to its first sample at rest (the longest);
* ``settle_s``: per move, :func:`orchestration.analysis.settling_time` from its start: until the
  trolley stays within 1 mm of the reference and the swing amplitude within 0.2 deg through the
  end of its dwell; the longest, empty (``never`` in the Markdown) if some move never settles
  within its dwell;
* ``max_abs_u_xy_V``, ``max_abs_u_l_V``: largest voltage of the trolley drives and of the hoist;
* ``u2_xy_V2s``: :math:`\int (u_x^2 + u_y^2)\,dt` over the run, the trolley drives' effort.

Both files hold simulated quantities only (no wall times): the same FMUs give the same files.
"""
from __future__ import annotations

import csv
import io
import math
import time
from typing import Any, Optional, TextIO

import numpy as np

from orchestration.analysis import compute, find_transitions, largest_swing_amplitude_deg, settling_time
from orchestration.analysis.transitions import Transition, step_size
from orchestration.cosim.master import Master
from orchestration.cosim.progress import Progress
from orchestration.cosim.results import Results
from orchestration.crane.signals import G
from orchestration.studies.benchmark.strategies import STRATEGIES, Strategy, strategy_config

__all__ = ["POSITION_MM", "SWING_DEG", "TABLE_COLUMNS", "table_metrics", "run_table", "table_csv", "table_markdown"]

#: the settling band of ``settle_s``
POSITION_MM = 1.0
SWING_DEG = 0.2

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


def _largest(values: list[float]) -> Optional[float]:
    return max(values) if values else None


def _moves(r: Results, transitions: list[Transition], amp: np.ndarray) -> dict[str, Any]:
    """The per-move figures of the table, each the largest over the moves (None without a move)."""
    h, n = step_size(r), r.data.shape[0] - 1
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
        s = settling_time(r, t.first, last, POSITION_MM, SWING_DEG, amp)
        if s is None:
            settled = False
        else:
            settle.append(s)
    return {"peak_swing_deg": _largest(peak), "residual_end_move_deg": _largest(res_move),
            "residual_end_dwell_deg": _largest(res_dwell), "end_error_mm": _largest(end_err),
            "move_duration_s": _largest(durations), "settle_s": _largest(settle) if settled else None}


def _voltages(r: Results) -> dict[str, float]:
    """The drives' largest voltages and the trolley drives' effort (the samples' rows 1..n)."""
    h = step_size(r)
    ux, uy, ul = r["controller.u_x"][1:], r["controller.u_y"][1:], r["controller.u_l"][1:]
    return {"max_abs_u_xy_V": float(max(np.abs(ux).max(), np.abs(uy).max())),
            "max_abs_u_l_V": float(np.abs(ul).max()),
            "u2_xy_V2s": float(h * (np.dot(ux, ux) + np.dot(uy, uy)))}


def _first_move_trace(r: Results, transitions: list[Transition], amp: np.ndarray) -> Optional[dict[str, Any]]:
    """The swing over the first move that ended and its dwell, on a time axis from its start."""
    first = next((t for t in transitions if t.end is not None), None)
    if first is None or first.end is None:
        return None
    last = (first.dwell[1] + 1) if first.dwell is not None else first.end
    span = slice(first.first, last + 1)
    return {"t": r.time[span] - r.time[first.first], "theta_x_deg": np.degrees(r["plant.theta_x"][span]),
            "theta_y_deg": np.degrees(r["plant.theta_y"][span]), "amplitude_deg": amp[span],
            "move_end_s": (first.end - first.first) * step_size(r)}


def table_metrics(r: Results, g: float = G) -> dict:
    """The benchmark's figures of one run (module docstring), plus the first move's traces."""
    transitions, _ = find_transitions(r)
    amp = largest_swing_amplitude_deg(r, g)
    out: dict[str, Any] = {**_moves(r, transitions, amp), **_voltages(r)}
    trace = _first_move_trace(r, transitions, amp)
    if trace is not None:
        out["trace"] = trace
    out["complete"] = bool(r.complete)
    out["metrics"] = compute(r, g)
    return out


def run_table(strategies: list[Strategy], trajectory: str, fmus: dict, l_design: Optional[float] = None,
              stream: Optional[TextIO] = None) -> dict[str, dict]:
    """Run every strategy on the paper's experiment in this process: {name: table_metrics}.

    With a ``stream``, one line per strategy as it ends, and on a terminal one progress bar over
    the whole table (each run against the planner's end of its moves)."""
    out = {}
    bar = Progress(f"benchmark {trajectory}", stream=stream) if stream is not None else None
    for i, s in enumerate(strategies):
        started = time.perf_counter()
        observers = [bar.part(i, len(strategies), label=f"benchmark {trajectory}: {s.name}")] if bar else []
        cfg = strategy_config(s, trajectory, fmus, l_design)
        if bar is not None and cfg.stop_time is None and cfg.stop_estimate is not None:
            bar.end_column = ".".join(cfg.stop_estimate)
        r = Master(cfg).run(observers)
        out[s.name] = table_metrics(r)
        if bar is not None:
            bar.note(f"benchmark {trajectory}: {s.name:<14} {i + 1}/{len(strategies)} "
                     f"({time.perf_counter() - started:.1f} s)")
    return out


def _format(value: Optional[float], fmt: str) -> str:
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
