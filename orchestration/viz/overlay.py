"""Runs overlaid: the swing, the tracking error and the voltages of several runs on one figure.

``crane compare RUN_DIR RUN_DIR ...`` draws it: one colour per run, the same axes for all of them,
X in the left column and Y in the right, the hoist in the last row.  Each run's lines come from
its own rows (a thinned record's tracking error from the reference model, see
:mod:`orchestration.analysis.rows`), reduced to what a pixel column shows
(:mod:`orchestration.viz.decimate`).  A run that lacks a signal has no line on that panel, and
the panel's title says which runs it lacks.
"""
from __future__ import annotations

from pathlib import Path
from typing import Mapping, Optional

import numpy as np
from matplotlib.lines import Line2D

from orchestration.analysis.rows import held_time, rows_of, tracking_error
from orchestration.cosim.results import Results
from orchestration.viz.decimate import line
from orchestration.viz.figure import pyplot, stage_png

__all__ = ["OVERLAY_PANELS", "overlay_signal", "overlay_figure"]

#: the panels, row by row: (key, y label); X left, Y right, the hoist last
OVERLAY_PANELS = (
    (("swing_x", "swing angle theta_x [deg]"), ("swing_y", "swing angle theta_y [deg]")),
    (("error_x", "tracking error x_ref - x [mm]"), ("error_y", "tracking error y_ref - y [mm]")),
    (("u_x", "voltage u_x [V]"), ("u_y", "voltage u_y [V]")),
    (("error_l", "tracking error l_ref - l [mm]"), ("u_l", "hoist voltage u_l [V]")),
)


def overlay_signal(r: Results, key: str) -> Optional[tuple[np.ndarray, np.ndarray]]:
    """``(t [s], values)`` of one panel's signal of a run; None if the run lacks it.

    Swing angles in degrees (the plant's true angle), tracking errors in mm (the planner's
    reference against the plant's position, per sample), voltages in V (the controller's
    sample-k output, drawn at t_k)."""
    kind, axis = key.rsplit("_", 1)
    if kind == "swing":
        name = f"plant.theta_{axis}"
        return (r.time, np.degrees(r[name])) if r.has(name) else None
    if kind == "error":
        ref, pos, vel = f"planner.{axis}_ref", f"plant.{axis}", f"planner.v_{axis}_ref"
        if not (r.has(ref) and r.has(pos)):
            return None
        t, err, _ = tracking_error(r, rows_of(r), ref, r[pos], vel)
        return t, 1e3 * err
    name = f"controller.u_{axis}"
    if not r.has(name) or r.time.size < 2:
        return None
    return held_time(r, rows_of(r)), r[name][1:]


def _legend_label(label: str, r: Results) -> str:
    every = rows_of(r).every
    return label if every == 1 else f"{label} (thinned record: every {every}th step)"


def overlay_figure(runs: Mapping[str, Results], path: str | Path, title: str = "") -> Path:
    """The overlay of ``runs`` ({label: Results}, in the legend's order), staged for ``path``;
    returns the staged file."""
    path = Path(path)
    fig, axes = pyplot.subplots(len(OVERLAY_PANELS), 2, figsize=(12, 2.6 * len(OVERLAY_PANELS) + 0.8),
                                sharex=True, squeeze=False)
    colours = pyplot.rcParams["axes.prop_cycle"].by_key()["color"]
    end = max((float(r.time[-1]) for r in runs.values() if r.time.size), default=1.0)
    for i, row in enumerate(OVERLAY_PANELS):
        for j, (key, ylabel) in enumerate(row):
            ax = axes[i][j]
            ax.set_xlim(0.0, end)
            lacking = []
            for n, (label, r) in enumerate(runs.items()):
                signal = overlay_signal(r, key)
                if signal is None:
                    lacking.append(label)
                    continue
                line(ax, *signal, xlim=(0.0, end), color=colours[n % len(colours)], lw=0.9, label=label)
            ax.set_ylabel(ylabel, fontsize=8)
            ax.tick_params(labelsize=7)
            ax.grid(alpha=0.3)
            if lacking:
                ax.set_title(f"not recorded in {', '.join(lacking)}", fontsize=7, color="tab:red")
    for ax in axes[-1]:
        ax.set_xlabel("time [s]", fontsize=8)
    # one entry per run, whatever the first panel holds; a thinned record says so beside its name
    handles = [Line2D([], [], color=colours[n % len(colours)]) for n in range(len(runs))]
    labels = [_legend_label(label, r) for label, r in runs.items()]
    fig.legend(handles, labels, loc="upper center", ncol=min(len(labels), 4), fontsize=8, frameon=False,
               bbox_to_anchor=(0.5, 0.965))
    fig.suptitle(title or f"{len(runs)} runs overlaid: " + ", ".join(runs), fontsize=10)
    fig.subplots_adjust(left=0.07, right=0.98, top=0.9, bottom=0.06, hspace=0.25, wspace=0.2)
    return stage_png(fig, path, metadata={"Software": None})
