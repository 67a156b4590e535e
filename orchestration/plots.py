"""Figures of a run, after the paper's Figs 8-13, and the scenario comparison of Fig. 11."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .master import Results

FIGURES = {
    "fig08_trajectories.png": "actual vs reference trajectories: travelling x, traversing y, hoisting l (paper Fig. 8)",
    "fig09_voltages.png": "control voltages u_x, u_y, u_l within +-24 V (paper Fig. 9)",
    "fig10_observer_errors.png": "swing observer errors of angle and rate, against the true angles (paper Fig. 10)",
    "fig11_swing.png": "load swing theta_x, theta_y (paper Fig. 11, one scenario)",
    "fig12_references.png": "original (planned) vs modified (swing-corrected, re-planned) trolley references: "
                            "positions, velocities, accelerations (paper Fig. 12)",
    "fig13_tracking_error.png": "trajectory tracking errors d_ref(k) - d(t_k) (paper Fig. 13)",
}


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> Path:
    tmp = path.with_name(f".{path.name}.tmp")
    fig.savefig(tmp, dpi=110, format="png")
    _plt().close(fig)
    return tmp


def original_reference(r: Results, axis: str):
    """Integrate the planned accelerations a_ref with the reference model (24)-(25)."""
    h = float(r.meta.get("step_size", 0.01))
    a = r[f"planner.a_{axis}_ref"][1:]
    d = np.empty(a.size + 1)
    v = np.empty(a.size + 1)
    d[0], v[0] = r[f"planner.{axis}_ref"][1], 0.0
    for k in range(a.size):
        d[k + 1] = d[k] + h * v[k]
        v[k + 1] = v[k] + h * a[k]
    return d[:-1], v[:-1], a


def figures(r: Results, out_dir: Path, title: str = "") -> dict[Path, Path]:
    """Write every figure of ``FIGURES`` under a temporary name; returns {final: temporary}."""
    plt = _plt()
    out = Path(out_dir)
    t = r.time
    ts = t[:-1]                       # time of sample k
    staged = {}
    labels = {"x": "travelling x [m]", "y": "traversing y [m]", "l": "rope length l [m]"}

    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    for ax, a in zip(axes, "xyl"):
        ax.plot(t, r[f"plant.{a}"], label="actual")
        ax.plot(ts, r[f"planner.{a}_ref"][1:], "--", label="reference")
        ax.set_ylabel(labels[a])
        ax.grid(True)
    axes[0].legend()
    axes[0].set_title(f"Trajectories {title}")
    axes[-1].set_xlabel("time [s]")
    staged[out / "fig08_trajectories.png"] = _save(fig, out / "fig08_trajectories.png")

    fig, ax = plt.subplots(figsize=(9, 4))
    for a in "xyl":
        ax.plot(ts, r[f"controller.u_{a}"][1:], label=f"u_{a}")
    ax.axhline(24, color="k", lw=0.8, ls=":")
    ax.axhline(-24, color="k", lw=0.8, ls=":")
    ax.set_ylabel("voltage [V]")
    ax.set_xlabel("time [s]")
    ax.set_title(f"Control voltages {title}")
    ax.legend()
    ax.grid(True)
    staged[out / "fig09_voltages.png"] = _save(fig, out / "fig09_voltages.png")

    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for a in "xy":
        axes[0].plot(t[1:], np.degrees(r[f"controller.theta_{a}_est"][1:] - r[f"plant.theta_{a}"][1:]),
                     label=f"theta_{a}")
        axes[1].plot(t[1:], np.degrees(r[f"controller.omega_{a}_est"][1:] - r[f"plant.omega_{a}"][1:]),
                     label=f"omega_{a}")
    axes[0].set_ylabel("angle error [deg]")
    axes[1].set_ylabel("rate error [deg/s]")
    axes[1].set_xlabel("time [s]")
    axes[0].set_title(f"Swing observer errors {title}")
    for ax in axes:
        ax.legend()
        ax.grid(True)
    staged[out / "fig10_observer_errors.png"] = _save(fig, out / "fig10_observer_errors.png")

    fig, ax = plt.subplots(figsize=(9, 4))
    for a in "xy":
        ax.plot(t, np.degrees(r[f"plant.theta_{a}"]), label=f"theta_{a}")
    ax.set_ylabel("swing [deg]")
    ax.set_xlabel("time [s]")
    ax.set_title(f"Load swing {title}")
    ax.legend()
    ax.grid(True)
    staged[out / "fig11_swing.png"] = _save(fig, out / "fig11_swing.png")

    fig, axes = plt.subplots(3, 2, figsize=(11, 8), sharex=True)
    for col, a in enumerate("xy"):
        d0, v0, a0 = original_reference(r, a)
        axes[0, col].plot(ts, d0, "--", label="original")
        axes[0, col].plot(ts, r[f"planner.{a}_ref"][1:], label="modified")
        axes[1, col].plot(ts, v0, "--")
        axes[1, col].plot(ts, r[f"planner.v_{a}_ref"][1:])
        axes[2, col].plot(ts, a0, "--")
        axes[2, col].plot(ts, r[f"planner.a_{a}_cmd"][1:])
        axes[0, col].set_title(f"{'travelling' if a == 'x' else 'traversing'} {title}")
        axes[0, col].set_ylabel(f"{a}_ref [m]")
        axes[1, col].set_ylabel(f"v_{a}_ref [m/s]")
        axes[2, col].set_ylabel(f"a_{a} [m/s2]")
        axes[2, col].set_xlabel("time [s]")
    axes[0, 0].legend()
    for ax in axes.flat:
        ax.grid(True)
    staged[out / "fig12_references.png"] = _save(fig, out / "fig12_references.png")

    fig, ax = plt.subplots(figsize=(9, 4))
    for a in "xyl":
        ax.plot(ts, 1e3 * (r[f"planner.{a}_ref"][1:] - r[f"plant.{a}"][:-1]), label=f"e_{a}")
    ax.set_ylabel("tracking error [mm]")
    ax.set_xlabel("time [s]")
    ax.set_title(f"Tracking errors {title}")
    ax.legend()
    ax.grid(True)
    staged[out / "fig13_tracking_error.png"] = _save(fig, out / "fig13_tracking_error.png")
    return staged


def compare_swing(runs: dict[str, Results], path: Path) -> Path:
    """Fig. 11 across scenarios: one panel per (trajectory, scenario)."""
    plt = _plt()
    keys = list(runs)
    fig, axes = plt.subplots(2, 3, figsize=(13, 6), sharey=True)
    for ax, key in zip(axes.flat, keys):
        r = runs[key]
        for a in "xy":
            ax.plot(r.time, np.degrees(r[f"plant.theta_{a}"]), label=f"theta_{a}")
        ax.set_title(key)
        ax.grid(True)
        ax.set_xlabel("time [s]")
    axes[0, 0].set_ylabel("swing [deg]")
    axes[1, 0].set_ylabel("swing [deg]")
    axes[0, 0].legend()
    fig.tight_layout()
    tmp = _save(fig, Path(path))
    return tmp
