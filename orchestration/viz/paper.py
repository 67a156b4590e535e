"""The paper's figures of a run: Figs 8-13 (trajectories, voltages, observer errors, swing,
references, tracking errors), each drawn from a :class:`~orchestration.viz.signals.Signals`."""
from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from orchestration.cosim.results import Results
from orchestration.viz.figure import pyplot
from orchestration.viz.layout import AXIS_STYLE, TIME, lines_over_time, new_figure
from orchestration.viz.signals import Signals, column, true_or_encoder

__all__ = ["original_reference", "fig08", "fig09", "fig10", "fig11", "fig12", "fig13"]


def original_reference(r: Results, axis: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Integrate the planned accelerations a_ref with the reference model (24)-(25)."""
    h = float(r.meta.get("step_size", 0.01))
    a = r[column(f"a_{axis}_ref")][1:]
    d = np.empty(a.size + 1)
    v = np.empty(a.size + 1)
    d[0], v[0] = r[column(f"{axis}_ref")][1], 0.0
    for k in range(a.size):
        d[k + 1] = d[k] + h * v[k]
        v[k + 1] = v[k] + h * a[k]
    return d[:-1], v[:-1], a


_LABELS = {"x": "travelling x [m]", "y": "traversing y [m]", "l": "rope length l [m]"}


def fig08(s: Signals) -> Figure:
    """Per axis: actual vs reference, and below it the tracking error that they hide."""
    r = s.r
    t, ts = r.time, r.time[:-1]                       # time of row k, of sample k
    fig = pyplot.figure(figsize=(9, 10), layout="constrained")
    grid = fig.add_gridspec(6, 1, height_ratios=[3, 1.2] * 3)
    axes, first = [], None
    for i, a in enumerate("xyl"):
        ax = fig.add_subplot(grid[2 * i], sharex=first)
        first = first or ax
        err = fig.add_subplot(grid[2 * i + 1], sharex=first)
        axes += [ax, err]
        actual, true = s.first(*true_or_encoder(a))
        reference = r[column(f"{a}_ref")][1:]
        ax.plot(t, actual, color="tab:blue", lw=1.6, label="actual" if true else "encoder")
        ax.plot(ts, reference, color="black", ls="--", lw=1.0, label="reference")
        ax.set_ylabel(_LABELS[a])
        err.plot(ts, 1e3 * (reference - actual[:-1]), color="tab:red", lw=0.9,
                 label="tracking error d_ref(k) - d(t_k)" if true else "tracking error (vs encoder)")
        err.set_ylabel(f"e_{a} [mm]")
        for each in (ax, err):
            s.shade(each)
            each.grid(True)
            if each is not err or i < 2:
                each.tick_params(labelbottom=False)
    axes[-1].set_xlabel(TIME)
    return fig


def fig09(s: Signals) -> Figure:
    """The control voltages within the drives' limits."""
    r = s.r
    fig, ax = lines_over_time((r.time[:-1], r[column(f"u_{a}")][1:], f"u_{a}", a) for a in "xyl")
    ax.axhline(24, color="k", lw=0.9, ls=":", label="±24 V limit")
    ax.axhline(-24, color="k", lw=0.9, ls=":", label="_nolegend_")
    s.over_time(ax, "voltage [V]")
    return fig


def fig10(s: Signals) -> Figure:
    """The swing observer's angle errors, and its rate errors where the rates are recorded."""
    r = s.r
    t = r.time
    wanted = {a: (s.get(column(f"omega_{a}_est")), s.get(column(f"omega_{a}"))) for a in "xy"}
    rates = {a: (est, true) for a, (est, true) in wanted.items() if est is not None and true is not None}
    fig, axes = new_figure(2 if rates else 1, 1, figsize=(9, 6.5 if rates else 4), sharex=True)
    axes = axes[:, 0]
    for a in "xy":
        axes[0].plot(t[1:], np.degrees(r[column(f"theta_{a}_est")][1:] - r[column(f"theta_{a}")][1:]), lw=0.8,
                     label=f"theta_{a}", **AXIS_STYLE[a])
        if a in rates:
            est, true = rates[a]
            axes[1].plot(t[1:], np.degrees(est[1:] - true[1:]), lw=0.8, label=f"omega_{a}", **AXIS_STYLE[a])
    axes[0].set_ylabel("angle error [deg]")
    if rates:
        axes[1].set_ylabel("rate error [deg/s]")
    axes[-1].set_xlabel(TIME)
    for ax in axes:
        s.shade(ax)
        ax.grid(True)
    return fig


def fig11(s: Signals) -> Figure:
    """The load's swing angles (the encoder's where the true ones are not recorded)."""
    lines = []
    for a in "xy":
        theta, true = s.first(*true_or_encoder(f"theta_{a}"))
        lines.append((s.r.time, np.degrees(theta), f"theta_{a}" if true else f"theta_{a} (encoder)", a))
    fig, ax = lines_over_time(lines)
    s.over_time(ax, "swing angle [deg]")
    return fig


_COLUMN_TITLES = {"x": "travelling x", "y": "traversing y", "l": "hoisting l"}


def fig12(s: Signals) -> Figure:
    """Planned against modified references per axis: positions, velocities, accelerations."""
    r = s.r
    ts = r.time[:-1]
    planned = {a: s.get(column(f"a_{a}_ref")) is not None for a in "xy"}
    commanded = {a: s.get(column(f"a_{a}_cmd")) for a in "xyl"}
    accelerations = any(planned.values()) or any(c is not None for c in commanded.values())
    rows = 3 if accelerations else 2
    fig, axes = new_figure(rows, 3, figsize=(13, 8 if accelerations else 5.6), sharex=True)
    for col, a in enumerate("xyl"):
        if a in planned and planned[a]:              # colours fixed: a missing line keeps the others'
            d0, v0, a0 = original_reference(r, a)
            dashed = {"ls": "--", "color": "black", "lw": 0.9, "zorder": 3}    # on top: visible where equal
            axes[0, col].plot(ts, d0, label="original (planned)", **dashed)
            axes[1, col].plot(ts, v0, **dashed)
            axes[2, col].plot(ts, a0, **dashed)
        if a == "l":                                  # the hoist's reference is not swing-corrected
            style, label = {"color": AXIS_STYLE["l"]["color"], "ls": "-"}, "hoist reference"
        else:
            style, label = {"color": "tab:orange", "ls": "-"}, "modified (corrected, re-planned)"
        axes[0, col].plot(ts, r[column(f"{a}_ref")][1:], lw=1.2, label=label, **style)
        axes[1, col].plot(ts, r[column(f"v_{a}_ref")][1:], lw=1.2, **style)
        command = commanded[a]
        if command is not None:
            axes[2, col].plot(ts, command[1:], lw=1.0, **style)
        axes[0, col].set_title(_COLUMN_TITLES[a], fontsize="medium")
        axes[0, col].set_ylabel(f"{a}_ref [m]")
        axes[1, col].set_ylabel(f"v_{a}_ref [m/s]")
        if accelerations:
            axes[2, col].set_ylabel(f"a_{a} [m/s²]")
        axes[-1, col].set_xlabel(TIME)
    for ax in axes.flat:
        s.shade(ax)
        ax.grid(True)
    return fig


def fig13(s: Signals) -> Figure:
    """The tracking errors d_ref(k) - d(t_k) of every axis."""
    r = s.r
    lines = []
    for a in "xyl":
        actual, true = s.first(*true_or_encoder(a))
        lines.append((r.time[:-1], 1e3 * (r[column(f"{a}_ref")][1:] - actual[:-1]),
                      f"e_{a}" if true else f"e_{a} (vs encoder)", a))
    fig, ax = lines_over_time(lines)
    s.over_time(ax, "tracking error [mm]")
    return fig
