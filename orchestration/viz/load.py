"""The load's figures of a run: its path and the trolley's (top view and 3D) with the goals where
the reference rests, and its swing amplitude over time."""
from __future__ import annotations

from typing import Any, Optional

import numpy as np
from matplotlib.figure import Figure

from orchestration.analysis import find_transitions, pendulum_lengths
from orchestration.cosim.results import Results
from orchestration.crane.signals import G, swing_amplitude
from orchestration.viz import decimate
from orchestration.viz.figure import pyplot
from orchestration.viz.layout import new_figure
from orchestration.viz.paper import panels
from orchestration.viz.signals import Signals, column, true_or_encoder

__all__ = ["goals", "fig_load_path_xy", "fig_load_path_3d", "fig_swing_amplitude"]


def goals(r: Results) -> list[tuple[int, float, float, float]]:
    """Where the reference rests at the end of every move: ``[(transition, x_ref, y_ref, l_ref)]``.

    The reference of the first sample after the transition's decelerating zone (or its first
    sample at rest, for transitions found from the motion); the last sample's for a transition
    the run did not finish.  Without any transition, the end of the run.
    """
    n = r.data.shape[0] - 1
    refs = [r[column(f"{a}_ref")] for a in "xyl"]
    transitions, _ = find_transitions(r)
    out: list[tuple[int, float, float, float]] = []
    for t in transitions:
        sample = t.end if t.end is not None else t.last
        row = min(sample + 1, n)                      # sample k's reference is row k+1
        x, y, l = (float(v[row]) for v in refs)
        out.append((t.index, x, y, l))
    if not out:
        x, y, l = (float(v[-1]) for v in refs)
        out.append((0, x, y, l))
    return out


def _goal_marks(ax: Any, r: Results, z: Optional[str] = None) -> None:
    """Mark the goals (each point once, with the transitions that end there)."""
    points: dict[tuple, list[int]] = {}
    for n, gx, gy, gl in goals(r):
        key = (round(gx, 9), round(gy, 9)) + ((round(-gl, 9),) if z == "load" else ())
        points.setdefault(key, []).append(n)
    first = True
    for key, numbers in points.items():
        label = ("goal (transitions)" if z is None else "goal") if first else "_nolegend_"
        if z is None:
            ax.plot(*key, "X", color="black", ms=9, ls="none", label=label, zorder=5)
            ax.annotate(", ".join(str(n) for n in numbers if n), key, textcoords="offset points", xytext=(7, 6),
                        fontsize=7)
        else:
            zz = key[2] if z == "load" else 0.0
            ax.plot([key[0]], [key[1]], [zz], "X", color="black", ms=8, ls="none", label=label, zorder=5)
        first = False


def _paths(s: Signals) -> tuple[np.ndarray, np.ndarray, Optional[np.ndarray]]:
    """(trolley x, y, load (n, 3) or None) for the path figures."""
    x, _ = s.first(*true_or_encoder("x"))
    y, _ = s.first(*true_or_encoder("y"))
    return x, y, s.load()


def fig_load_path_xy(s: Signals) -> Figure:
    """Top view of the trolley's and the load's paths with the start and the goals, and beside it
    the load's offset from the trolley in millimetres (a swing of a few mm is invisible at the
    scale of the path)."""
    r = s.r
    x, y, load = _paths(s)
    fig, axes = new_figure(1, 2 if load is not None else 1, figsize=(12 if load is not None else 7.5, 6.4))
    ax = axes[0, 0]
    ax.plot(*decimate.path(r[column("x_ref")][1:], r[column("y_ref")][1:]), color="0.55", ls=":", lw=1.0,
            label="trolley reference")
    ax.plot(*decimate.path(x, y), color="tab:blue", lw=1.6, label="trolley")
    if load is not None:
        ax.plot(*decimate.path(load[:, 0], load[:, 1]), color="tab:red", lw=0.8, label="load")
    _goal_marks(ax, r)
    # after the goals, larger: a ring around the cross of a goal at the start
    ax.plot([x[0]], [y[0]], "o", color="tab:purple", mfc="none", mew=2.0, ms=15, ls="none", label="start", zorder=6)
    ax.annotate("start", (x[0], y[0]), textcoords="offset points", xytext=(-14, -20), fontsize=8, color="tab:purple")
    ax.set_xlabel("travelling x [m]")
    ax.set_ylabel("traversing y [m]")
    ax.set_title("paths [m]", fontsize="medium")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True)
    if load is not None:
        off = axes[0, 1]
        dx, dy = 1e3 * (load[:, 0] - x), 1e3 * (load[:, 1] - y)
        off.plot(*decimate.path(dx, dy), color="tab:red", lw=0.6, label="load's offset from the trolley")
        off.plot([dx[0]], [dy[0]], "o", color="tab:purple", mfc="none", mew=2.0, ms=15, ls="none", zorder=6)
        largest = float(np.nanmax(np.hypot(dx, dy)))
        extent = max(float(np.ptp(x)), float(np.ptp(y)))
        off.set_title(f"load's offset from the trolley [mm], magnified: 1 mm here is 1 m on the left\n"
                      f"(largest {largest:.3g} mm; the path spans {extent:.3g} m)", fontsize="medium")
        off.set_xlabel("x offset [mm]")
        off.set_ylabel("y offset [mm]")
        off.set_aspect("equal", adjustable="datalim")
        off.grid(True)
    return fig


def fig_load_path_3d(s: Signals) -> Figure:
    """The trolley's and the load's paths in 3D, with the goals."""
    r = s.r
    x, y, load = _paths(s)
    fig = pyplot.figure(figsize=(8, 7))
    ax = fig.add_subplot(projection="3d")
    ax.plot(*decimate.path(x, y, np.zeros_like(x), cells=500), color="tab:blue", lw=1.6, label="trolley")
    if load is not None:
        ax.plot(*decimate.path(load[:, 0], load[:, 1], load[:, 2], cells=500), color="tab:red", lw=0.8,
                label="load")
    _goal_marks(ax, r, z="trolley")
    if load is not None:
        _goal_marks(ax, r, z="load")
    ax.set_xlabel("travelling x [m]")
    ax.set_ylabel("traversing y [m]")
    ax.set_zlabel("height z [m]", labelpad=14)
    ax.tick_params(axis="z", pad=6)
    ax.view_init(elev=22, azim=-60)
    return fig


def fig_swing_amplitude(s: Signals) -> Figure:
    """The swing amplitude of each axis over time, with the pendulum's length of the record."""
    r = s.r
    rope, _ = s.first(*true_or_encoder("l"))
    length = pendulum_lengths(r, rope)
    amplitude = {a: swing_amplitude(r[column(f"theta_{a}")], r[column(f"omega_{a}")], length, G) for a in "xy"}
    fig, axes = panels(s, [(r.time, np.degrees(amplitude[a]), f"A_{a}", a, f"A_{a} [deg]") for a in "xy"])
    for ax in axes:
        ax.set_ylim(bottom=0.0)
    return fig
