"""The benchmark's figures: ``swing_overlay.png`` draws the swing of every strategy over the first
move and its dwell, on one time axis from the move's start; ``benchmark_bars.png`` draws the table
as bars; ``robustness_<axis>.png`` the robustness curves.  Each is staged (written under a
temporary name) for the command to commit with the other files."""
from __future__ import annotations

from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

from orchestration.studies.benchmark.table import TABLE_COLUMNS
from orchestration.studies.sweep.worker import Row
from orchestration.viz.figure import pyplot, stage_png

__all__ = ["figure_overlay", "figure_bars", "figure_robustness"]

#: no matplotlib version in the PNGs: the same FMUs give the same files
_METADATA: dict[str, str | None] = {"Software": None}


def _style(i: int) -> dict[str, Any]:
    """The colour and line style of strategy ``i`` (in table order), the same in every figure."""
    colors = ("tab:gray", "black", "tab:brown", "tab:blue", "tab:orange", "tab:green", "tab:cyan", "tab:red",
              "tab:olive", "tab:purple")
    return {"color": colors[i % len(colors)], "ls": ("-", "--", "-.", ":")[(i // len(colors)) % 4]}


def _save(fig: Figure, path: Path) -> Path:
    return stage_png(fig, path, metadata=_METADATA)


def figure_overlay(rows: dict[str, dict], trajectory: str, path: Path) -> Path:
    """``swing_overlay.png``: every strategy's swing over the first move and its dwell (staged)."""
    plt = pyplot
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
    """``benchmark_bars.png``: the table as bars, one panel per column (staged)."""
    plt = pyplot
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


def figure_robustness(rows: list[Row], axis: str, label: str, path: Path) -> Path:
    """``robustness_<axis>.png``: the residual swing of every strategy against the axis' values (staged)."""
    plt = pyplot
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
