"""The paper's figures of a run: Figs 8-13 (trajectories, voltages, observer errors, swing,
references, tracking errors), each drawn from a :class:`~orchestration.viz.signals.Signals`."""
from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from orchestration.analysis.rows import held_time, rows_of, tracking_error
from orchestration.cosim.results import Results
from orchestration.viz.figure import pyplot
from orchestration.viz.layout import AXIS_STYLE, TIME, new_figure
from orchestration.viz.signals import Signals, column, true_or_encoder

__all__ = ["original_reference", "panels", "fig08", "fig09", "fig10", "fig11", "fig12", "fig13"]


def original_reference(r: Results, axis: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Integrate the planned accelerations a_ref with the reference model (24)-(25) over the
    samples the rows hold (d(k+1) = d(k) + dt v(k), v(k+1) = v(k) + dt a(k)): (d, v, a) per row 1..."""
    dt = np.diff(held_time(r, rows_of(r)))
    a = r[column(f"a_{axis}_ref")][1:]
    v = np.r_[0.0, np.cumsum(dt * a[:-1])]
    d = r[column(f"{axis}_ref")][1] + np.r_[0.0, np.cumsum(dt * v[:-1])]
    return d, v, a


_LABELS = {"x": "travelling x [m]", "y": "traversing y [m]", "l": "rope length l [m]"}


def panels(s: Signals, lines: list[tuple[np.ndarray, np.ndarray, str, str, str]],
           figsize: tuple[float, float] = (9, 0.0)) -> tuple[Figure, list[Axes]]:
    """One panel per line, over a shared time axis: ``(time [s], values, label, axis, ylabel)``,
    each in its axis' colour (:data:`~orchestration.viz.layout.AXIS_STYLE`), solid, so that lines
    of the same size never hide each other; returns the figure and its axes."""
    height = figsize[1] or 1.0 + 2.1 * len(lines)
    fig, grid = new_figure(len(lines), 1, figsize=(figsize[0], height), sharex=True)
    axes = list(grid[:, 0])
    for i, (ax, (t, values, label, axis, ylabel)) in enumerate(zip(axes, lines)):
        s.plot(ax, t, values, lw=1.0, label=label, **{**AXIS_STYLE[axis], "ls": "-"})    # alone: solid
        s.over_time(ax, ylabel, xlabel=i == len(lines) - 1, hoist=axis == "l")
    return fig, axes


def _tracking(s: Signals, a: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    """(time of the samples, d(t_k) of the plant, d_ref(k) - d(t_k) [m], true state?) of axis ``a``."""
    actual, true = s.first(*true_or_encoder(a))
    t, err, how = tracking_error(s.r, s.rows, column(f"{a}_ref"), actual, column(f"v_{a}_ref"))
    if how != "same sample":
        s.note(f"e_{a}: {how} (no {column(f'v_{a}_ref')} in a thinned record)")
    return t, actual, err, true


def fig08(s: Signals) -> Figure:
    """Per axis: actual vs reference, and below it the tracking error that they hide."""
    r = s.r
    fig = pyplot.figure(figsize=(9, 10))
    grid = fig.add_gridspec(6, 1, height_ratios=[3, 1.2] * 3)
    axes, first = [], None
    for i, a in enumerate("xyl"):
        ax = fig.add_subplot(grid[2 * i], sharex=first)
        first = first or ax
        err = fig.add_subplot(grid[2 * i + 1], sharex=first)
        axes += [ax, err]
        ts, actual, error, true = _tracking(s, a)
        s.plot(ax, r.time, actual, color="tab:blue", lw=1.6, label="actual" if true else "encoder")
        s.plot(ax, *s.held(column(f"{a}_ref")), color="black", ls="--", lw=1.0, label="reference")
        ax.set_ylabel(_LABELS[a])
        s.plot(err, ts, 1e3 * error, color="tab:red", lw=0.9,
               label="tracking error d_ref(k) - d(t_k)" if true else "tracking error (vs encoder)")
        err.set_ylabel(f"e_{a} [mm]")
        for each in (ax, err):
            s.shade(each, hoist=a == "l")
            each.grid(True)
            if each is not err or i < 2:
                each.tick_params(labelbottom=False)
    axes[-1].set_xlabel(TIME)
    return fig


def fig09(s: Signals) -> Figure:
    """The control voltages within the drives' limits, one panel per drive."""
    fig, axes = panels(s, [(*s.held(column(f"u_{a}")), f"u_{a}", a, f"u_{a} [V]") for a in "xyl"])
    for ax in axes:                               # one legend entry, after the voltages
        for sign in (1, -1):
            last = sign > 0 and ax is axes[-1]
            ax.axhline(sign * 24, color="k", lw=0.9, ls=":", label="±24 V limit" if last else "_nolegend_")
    return fig


def fig10(s: Signals) -> Figure:
    """The swing observer's errors: angle, and rate where the rates are recorded; one panel per axis."""
    r = s.r
    t = r.time
    wanted = {a: (s.get(column(f"omega_{a}_est")), s.get(column(f"omega_{a}"))) for a in "xy"}
    rates = {a: (est, true) for a, (est, true) in wanted.items() if est is not None and true is not None}
    lines = [(t[1:], np.degrees(r[column(f"theta_{a}_est")][1:] - r[column(f"theta_{a}")][1:]),
              f"theta_{a} error", a, f"theta_{a} error [deg]") for a in "xy"]
    lines += [(t[1:], np.degrees(est[1:] - true[1:]), f"omega_{a} error", a, f"omega_{a} error [deg/s]")
              for a, (est, true) in rates.items()]
    fig, _ = panels(s, lines)
    return fig


def fig11(s: Signals) -> Figure:
    """The load's swing angles (the encoder's where the true ones are not recorded), one panel per axis."""
    lines = []
    for a in "xy":
        theta, true = s.first(*true_or_encoder(f"theta_{a}"))
        label = f"theta_{a}" if true else f"theta_{a} (encoder)"
        lines.append((s.r.time, np.degrees(theta), label, a, f"theta_{a} [deg]"))
    fig, _ = panels(s, lines)
    return fig


_COLUMN_TITLES = {"x": "travelling x", "y": "traversing y", "l": "hoisting l"}


def fig12(s: Signals) -> Figure:
    """Planned against modified references per axis: positions, velocities, accelerations."""
    r = s.r
    ts = held_time(r, s.rows)
    planned = {a: s.get(column(f"a_{a}_ref")) is not None for a in "xy"}
    commanded = {a: s.get(column(f"a_{a}_cmd")) for a in "xyl"}
    accelerations = any(planned.values()) or any(c is not None for c in commanded.values())
    rows = 3 if accelerations else 2
    fig, axes = new_figure(rows, 3, figsize=(13, 8 if accelerations else 5.6), sharex=True)
    for col, a in enumerate("xyl"):
        if a in planned and planned[a]:              # colours fixed: a missing line keeps the others'
            dashed = {"ls": "--", "color": "black", "lw": 0.9, "zorder": 3}    # on top: visible where equal
            if s.rows.thinned:      # d and v are integrated from every step's a_ref: not from a thinned record
                s.plot(axes[2, col], ts, r[column(f"a_{a}_ref")][1:], label="original (planned)", **dashed)
                s.note("original (planned) position and velocity need every step's a_ref: acceleration only")
            else:
                d0, v0, a0 = original_reference(r, a)
                s.plot(axes[0, col], ts, d0, label="original (planned)", **dashed)
                s.plot(axes[1, col], ts, v0, **dashed)
                s.plot(axes[2, col], ts, a0, **dashed)
        if a == "l":                                  # the hoist's reference is not swing-corrected
            style, label = {"color": AXIS_STYLE["l"]["color"], "ls": "-"}, "hoist reference"
        else:
            style, label = {"color": "tab:orange", "ls": "-"}, "modified (corrected, re-planned)"
        s.plot(axes[0, col], ts, r[column(f"{a}_ref")][1:], lw=1.2, label=label, **style)
        s.plot(axes[1, col], ts, r[column(f"v_{a}_ref")][1:], lw=1.2, **style)
        command = commanded[a]
        if command is not None:
            s.plot(axes[2, col], ts, command[1:], lw=1.0, **style)
        axes[0, col].set_title(_COLUMN_TITLES[a], fontsize="medium")
        axes[0, col].set_ylabel(f"{a}_ref [m]")
        axes[1, col].set_ylabel(f"v_{a}_ref [m/s]")
        if accelerations:
            axes[2, col].set_ylabel(f"a_{a} [m/s²]")
        axes[-1, col].set_xlabel(TIME)
    for row in axes:
        for col, ax in enumerate(row):
            s.shade(ax, hoist=col == 2)               # the hoist's column: its own zones
            ax.grid(True)
    return fig


def fig13(s: Signals) -> Figure:
    """The tracking errors d_ref(k) - d(t_k) of every axis, one panel per axis."""
    lines = []
    for a in "xyl":
        t, _, err, true = _tracking(s, a)
        lines.append((t, 1e3 * err, f"e_{a}" if true else f"e_{a} (vs encoder)", a, f"e_{a} [mm]"))
    fig, _ = panels(s, lines)
    return fig
