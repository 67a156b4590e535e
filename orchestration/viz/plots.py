"""Figures of a run, after the paper's Figs 8-13, the load's path and swing amplitude, and the
scenario comparison of Fig. 11.

Every figure of :data:`FIGURE_SPECS` declares the columns it draws, named through
:mod:`cranefmi.contract`:

* ``needs``: without any of them the figure is not drawn.  An entry may be a tuple of
  alternatives, drawn from the first one recorded: the plant's true state, else its encoder
  reading (the line is then labelled "encoder").
* ``optional``: lines drawn when their columns are recorded (fig12's planned references,
  fig10's rate errors, the load's position, the planner's zones).

A figure drawn without some optional lines, or from an encoder instead of the true state, says
so in a footnote ("not recorded: ...", "encoder for ...").  Every figure follows the same rules:
zones shaded lightly on every plot over time (:mod:`orchestration.viz.signals`), one legend below
the axes, units in every axis label as ``[unit]``, titles naming the run and the FMUs that are
not the project's own (``figures(..., fmus={role: FMU file})``), and a colour and line style of
its own for each axis (:mod:`orchestration.viz.layout`).  The drawing itself is in
:mod:`orchestration.viz.paper` (Figs 8-13) and :mod:`orchestration.viz.load` (the load's figures).
"""
from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Optional, Union

import matplotlib
import numpy as np
from matplotlib.figure import Figure

from orchestration.analysis.rows import mark_thinned
from orchestration.cosim.results import Results
from orchestration.crane.signals import G
from orchestration.store.files import staged_path
from orchestration.viz import load, paper, parallel
from orchestration.viz.figure import stage_png
from orchestration.viz.layout import AXIS_STYLE, TIME, finish, heading, new_figure
from orchestration.viz.signals import Signals, column, true_or_encoder

__all__ = ["Need", "FigureSpec", "FIGURE_SPECS", "FIGURES", "missing", "draw", "figures", "compare_swing",
           "with_run_step"]

Need = Union[str, tuple[str, ...]]


@dataclass(frozen=True)
class FigureSpec:
    """One figure: its file, what it shows, the columns it needs and those it draws if recorded."""

    file: str
    description: str
    needs: tuple[Need, ...]
    optional: tuple[str, ...]
    draw: Callable[[Signals], Figure]
    title: str = ""


_XYL = ("x", "y", "l")
_ZONE = (column("zone"),)
_LOAD = tuple(column(f"load_{a}") for a in "xyz")

#: the figures of a run, in order
FIGURE_SPECS: tuple[FigureSpec, ...] = (
    FigureSpec("fig08_trajectories.png",
               "actual vs reference trajectories: travelling x, traversing y, hoisting l, each with its "
               "tracking error (paper Fig. 8)",
               tuple(column(f"{a}_ref") for a in _XYL) + tuple(true_or_encoder(a) for a in _XYL), _ZONE, paper.fig08,
               "Trajectories"),
    FigureSpec("fig09_voltages.png", "control voltages u_x, u_y, u_l within +-24 V (paper Fig. 9)",
               tuple(column(f"u_{a}") for a in _XYL), _ZONE, paper.fig09, "Control voltages"),
    FigureSpec("fig10_observer_errors.png",
               "swing observer errors of angle and rate, against the true angles (paper Fig. 10)",
               tuple(column(f"theta_{a}_est") for a in "xy") + tuple(column(f"theta_{a}") for a in "xy"),
               tuple(column(f"omega_{a}_est") for a in "xy") + tuple(column(f"omega_{a}") for a in "xy") + _ZONE, paper.fig10,
               "Swing observer errors"),
    FigureSpec("fig11_swing.png", "load swing theta_x, theta_y (paper Fig. 11, one scenario)",
               tuple(true_or_encoder(f"theta_{a}") for a in "xy"), _ZONE, paper.fig11, "Load swing"),
    FigureSpec("fig12_references.png",
               "original (planned) vs modified (swing-corrected, re-planned) trolley references, and the "
               "hoist reference: positions, velocities, accelerations (paper Fig. 12)",
               tuple(column(n) for n in ("x_ref", "v_x_ref", "y_ref", "v_y_ref", "l_ref", "v_l_ref")),
               tuple(column(n) for n in ("a_x_ref", "a_y_ref", "a_x_cmd", "a_y_cmd", "a_l_cmd")) + _ZONE, paper.fig12,
               "References"),
    FigureSpec("fig13_tracking_error.png", "trajectory tracking errors d_ref(k) - d(t_k) (paper Fig. 13)",
               tuple(column(f"{a}_ref") for a in _XYL) + tuple(true_or_encoder(a) for a in _XYL), _ZONE, paper.fig13,
               "Tracking errors"),
    FigureSpec("fig_load_path_xy.png",
               "top view of the trolley's and the load's paths, with the goals where the reference rests",
               (column("x_ref"), column("y_ref"), true_or_encoder("x"), true_or_encoder("y")), _LOAD,
               load.fig_load_path_xy, "Trolley and load paths, top view"),
    FigureSpec("fig_load_path_3d.png", "the trolley's and the load's paths in 3D, with the goals",
               (column("x_ref"), column("y_ref"), column("l_ref"), true_or_encoder("x"), true_or_encoder("y")),
               _LOAD, load.fig_load_path_3d, "Trolley and load paths"),
    FigureSpec("fig_swing_amplitude.png",
               "swing amplitude sqrt(theta^2 + (omega/w)^2), w = sqrt(g/L), L the pendulum's length, per axis",
               tuple(column(f"theta_{a}") for a in "xy") + tuple(column(f"omega_{a}") for a in "xy")
               + (true_or_encoder("l"),), _ZONE, load.fig_swing_amplitude,
               f"Swing amplitude √(θ² + (θ'/ω)²), ω = √(g/L), g = {G:g} m/s²"),
)

#: {file: what it shows}
FIGURES = {spec.file: spec.description for spec in FIGURE_SPECS}
_BY_FILE = {spec.file: spec for spec in FIGURE_SPECS}
#: the panels' titles at a fixed height: no panel has tick labels above it, and matplotlib would
#: otherwise look for them in every panel at every drawing
_RC: dict[Any, Any] = {"axes.titley": 1.0}
#: the figures, the slowest to draw first (so that side by side none is left for last)
_DRAW_ORDER = ("fig12_references.png", "fig08_trajectories.png", "fig10_observer_errors.png", "fig_load_path_xy.png",
               "fig09_voltages.png", "fig13_tracking_error.png", "fig_swing_amplitude.png", "fig11_swing.png",
               "fig_load_path_3d.png")


def missing(spec: FigureSpec, results: Results) -> list[str]:
    """The columns whose absence keeps ``spec`` from being drawn (every alternative of a need)."""
    out = []
    for need in spec.needs:
        alternatives = (need,) if isinstance(need, str) else need
        if not any(results.has(c) for c in alternatives):
            out += [c for c in alternatives if c not in out]
    return out


def draw(file: str, results: Results, title: str = "", fmus: Optional[Mapping[str, object]] = None) -> Figure:
    """The matplotlib figure ``file`` of :data:`FIGURES` (KeyError naming the columns it misses).

    ``title`` names the run (e.g. ``"(fast-III)"``); ``fmus`` ({role: FMU path or file name}) is
    what ran, and the FMUs that are not the project's own are named in the title."""
    spec = _BY_FILE[file]
    gone = missing(spec, results)
    if gone:
        raise KeyError(f"{file} needs {', '.join(gone)}")
    signals = Signals(results)
    with matplotlib.rc_context(_RC):
        fig = spec.draw(signals)
    thinned = signals.thinned()
    fig.suptitle(heading(spec.title, title, fmus) + (f"\n{thinned}" if thinned else ""))
    finish(fig, signals.shaded, signals.footnote())
    return fig


def figures(r: Results, out_dir: Path, title: str = "", fmus: Optional[Mapping[str, object]] = None,
            progress: Optional[Callable[[int, int], None]] = None,
            workers: Optional[int] = None) -> tuple[dict[Path, Path], list[dict]]:
    """Write the figures of ``FIGURES`` whose signals are recorded, under temporary names.

    ``title`` names the run; ``fmus`` ({role: FMU path or file name}, e.g. the configuration's
    components) says what ran: the FMUs that are not the project's own are named in every title.

    Returns ``(staged, omitted)``: ``staged`` maps each final path to its temporary file (rename
    them to commit), in the order of ``FIGURES``; ``omitted`` lists the figures not drawn, in order,
    as ``{"figure": file, "missing": [columns]}``.  A figure drawn without some optional lines is in
    ``staged`` and names what it lacks in its footnote.  ``progress(done, total)`` is told of each
    figure.  ``workers``: processes drawing side by side (:mod:`orchestration.viz.parallel`;
    default one per core, 1 draws them here); the files are the same whichever draws them.
    """
    out = Path(out_dir)
    omitted = [{"figure": spec.file, "missing": gone} for spec in FIGURE_SPECS if (gone := missing(spec, r))]
    skipped = {item["figure"] for item in omitted}
    todo = [spec.file for spec in FIGURE_SPECS if spec.file not in skipped]
    processes = parallel.worker_count(len(todo), workers)
    if processes > 1:
        todo.sort(key=_DRAW_ORDER.index)
    drawn: dict[str, Path] = {}
    count = [len(omitted)]

    def job(file: str) -> Path:
        return stage_png(draw(file, r, title, fmus), out / file)

    def done(file: str, tmp: Path) -> None:
        drawn[file] = tmp
        count[0] += 1
        if progress is not None:
            progress(count[0], len(FIGURE_SPECS))

    if progress is not None and omitted:
        progress(count[0], len(FIGURE_SPECS))
    try:
        parallel.run_tasks(todo, job, done, processes)
    except BaseException:       # no staged file outlives a failure (a killed worker's half-written one too)
        for file in todo:
            staged_path(out / file).unlink(missing_ok=True)
        raise
    return {out / spec.file: drawn[spec.file] for spec in FIGURE_SPECS if spec.file in drawn}, omitted


def with_run_step(results: Results, metrics: Path) -> Results:
    """``results`` read from a run folder's CSV, marked as thinned (every n-th step, see
    :func:`orchestration.analysis.rows.mark_thinned`) when the run's ``metrics`` file (its
    metrics.json: ``steps``, ``simulated_time_s``) shows its step shorter than the rows' spacing.
    Without that file (a failed run) the rows are taken for every step."""
    try:
        m = json.loads(Path(metrics).read_text())
        steps, span = int(m["steps"]), float(m["simulated_time_s"])
    except (OSError, ValueError, KeyError, TypeError):
        return results
    if steps <= 0:
        return results
    return mark_thinned(results, round(span / steps, 12), steps)


def compare_swing(runs: dict[str, Results], path: Path) -> Path:
    """Fig. 11 across scenarios: for each run (trajectory, scenario) a panel of theta_x above one of
    theta_y (they coincide on the symmetric moves); the encoder angles for a run without the true
    ones, no lines for a run with neither."""
    keys = list(runs)
    fig, axes = new_figure(4, 3, figsize=(13, 9), sharex=True, sharey=True)
    shaded: list[str] = []
    for n, key in enumerate(keys[:6]):
        r = runs[key]
        s = Signals(r)
        row, col = 2 * (n // 3), n % 3
        for q, a in enumerate("xy"):
            ax = axes[row + q, col]
            theta = next((c for c in true_or_encoder(f"theta_{a}") if r.has(c)), None)
            if theta is not None:
                encoder = theta != column(f"theta_{a}")
                s.plot(ax, r.time, np.degrees(r[theta]), lw=0.9, label=f"theta_{a}" + (" (encoder)" if encoder else ""),
                       **{**AXIS_STYLE[a], "ls": "-"})
            s.shade(ax)
            ax.grid(True)
            if col == 0:
                ax.set_ylabel(f"theta_{a} [deg]")
        shaded += [label for label in s.shaded if label not in shaded]
        thinned = s.thinned(short=True)
        axes[row, col].set_title(key + (f" ({thinned})" if thinned else ""), fontsize="medium")
    for ax in axes[-1, :]:
        ax.set_xlabel(TIME)
    fig.suptitle("Load swing by scenario")
    if runs:
        finish(fig, shaded, ncols=6)
    return stage_png(fig, path)
