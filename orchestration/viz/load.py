"""The load's figures of a run: its path and the trolley's (top view and 3D) with the goals where
the reference rests, and its swing amplitude over time."""
from __future__ import annotations

from typing import Any, Optional

import numpy as np
from matplotlib.figure import Figure

from orchestration.analysis import find_transitions, pendulum_lengths
from orchestration.cosim.results import Results
from orchestration.crane.signals import G, swing_amplitude
from orchestration.viz.figure import pyplot
from orchestration.viz.layout import lines_over_time, new_figure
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
    """Top view of the trolley's and the load's paths, with the goals."""
    r = s.r
    x, y, load = _paths(s)
    fig, axes = new_figure(figsize=(7.5, 7))
    ax = axes[0, 0]
    ax.plot(r[column("x_ref")][1:], r[column("y_ref")][1:], color="0.55", ls=":", lw=1.0, label="trolley reference")
    ax.plot(x, y, color="tab:blue", lw=1.6, label="trolley")
    if load is not None:
        ax.plot(load[:, 0], load[:, 1], color="tab:red", lw=0.8, label="load")
    ax.plot([x[0]], [y[0]], "o", color="tab:blue", mfc="none", ms=8, label="start")
    _goal_marks(ax, r)
    ax.set_xlabel("travelling x [m]")
    ax.set_ylabel("traversing y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True)
    return fig


def fig_load_path_3d(s: Signals) -> Figure:
    """The trolley's and the load's paths in 3D, with the goals."""
    r = s.r
    x, y, load = _paths(s)
    fig = pyplot.figure(figsize=(8, 7), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    ax.plot(x, y, np.zeros_like(x), color="tab:blue", lw=1.6, label="trolley")
    if load is not None:
        ax.plot(load[:, 0], load[:, 1], load[:, 2], color="tab:red", lw=0.8, label="load")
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
    fig, ax = lines_over_time((r.time, np.degrees(amplitude[a]), f"A_{a}", a) for a in "xy")
    ax.set_ylim(bottom=0.0)
    s.over_time(ax, "swing amplitude [deg]")
    return fig
