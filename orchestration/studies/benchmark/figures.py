"""The benchmark's figures: ``swing_overlay.png`` draws the swing of every strategy over the first
move and its dwell, from the move's start; ``benchmark_bars.png`` draws the table as bars;
``robustness_<axis>.png`` the robustness curves.  The swing and the robustness curves are small
multiples, a panel per strategy with the others in grey behind it: ten curves of similar size
cannot be told apart on one axes.  Each is staged (written under a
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


#: panels per row of the small multiples (one panel per strategy)
_PER_ROW = 5
#: the other strategies, behind each strategy's own line
_OTHERS = {"color": "0.8", "lw": 0.7, "ls": "-", "zorder": 1}


def _grid(n: int, rows_each: int, figsize_each: tuple[float, float], yscales: tuple[str, ...]) -> tuple[Figure, Any]:
    """Small multiples: a column per strategy (at most :data:`_PER_ROW` per row), ``rows_each``
    panels for each, the panels of a quantity sharing their axes; returns the figure and a grid
    [strategy][panel] of axes."""
    cols = min(n, _PER_ROW) or 1
    rows = -(-n // cols) if n else 1
    fig = pyplot.figure(figsize=(figsize_each[0] * cols, figsize_each[1] * rows * rows_each + 1.2))
    grid = fig.add_gridspec(rows * rows_each, cols)
    axes: list[list[Any]] = []
    first: dict[int, Any] = {}
    for i in range(n):
        row, col = divmod(i, cols)
        panels = []
        for q in range(rows_each):
            ax = fig.add_subplot(grid[row * rows_each + q, col], sharex=first.get(0), sharey=first.get(q))
            first.setdefault(0, ax)
            first.setdefault(q, ax)
            ax.set_yscale(yscales[q])
            ax.grid(alpha=0.3, which="both")
            panels.append(ax)
        axes.append(panels)
    return fig, axes


def figure_overlay(rows: dict[str, dict], trajectory: str, path: Path) -> Path:
    """``swing_overlay.png``: every strategy's swing over the first move and its dwell, one column
    of panels per strategy (theta_x above, the swing amplitude on a log axis below), the other
    strategies in grey behind (staged)."""
    traced = {name: m["trace"] for name, m in rows.items() if m.get("trace") is not None}
    order = {name: i for i, name in enumerate(rows)}
    fig, axes = _grid(len(traced), 2, (3.3, 2.1), ("linear", "log"))
    for (name, tr), (top, bottom) in zip(traced.items(), axes):
        for other, each in traced.items():
            if other != name:
                top.plot(each["t"], each["theta_x_deg"], **_OTHERS)
                bottom.plot(each["t"], each["amplitude_deg"], **_OTHERS)
        style = _style(order[name])
        top.plot(tr["t"], tr["theta_x_deg"], lw=1.2, zorder=3, **style)
        bottom.plot(tr["t"], tr["amplitude_deg"], lw=1.2, zorder=3, **style)
        bottom.axvline(tr["move_end_s"], color="black", lw=0.8, ls=":", zorder=2)
        top.set_title(name, fontsize=9, color=style["color"])
        bottom.set_ylim(bottom=1e-3)
        top.tick_params(labelbottom=False)
        for ax in (top, bottom):
            ax.tick_params(labelsize=7)
    for i, (top, bottom) in enumerate(axes):
        if i % _PER_ROW == 0:
            top.set_ylabel("theta_x [deg]", fontsize=8)
            bottom.set_ylabel("amplitude [deg]", fontsize=8)
        else:
            for ax in (top, bottom):
                ax.tick_params(labelleft=False)
        if i >= len(axes) - _PER_ROW:
            bottom.set_xlabel("time from the move's start [s]", fontsize=8)
    fig.suptitle(f"swing over the first move and its dwell, {trajectory} trajectory: one strategy per column, "
                 "the others in grey; dotted: the move's end", fontsize=10)
    fig.subplots_adjust(left=0.06, right=0.99, top=0.93, bottom=0.07, hspace=0.35, wspace=0.06)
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
    """``robustness_<axis>.png``: the residual swing against the axis' values, one panel per
    strategy (its points marked and joined, the other strategies in grey behind: curves that
    coincide stay apart), a log axis shared by all (staged)."""
    names = list(dict.fromkeys(r["parameters"]["strategy"] for r in rows))
    curves: dict[str, list[tuple[float, float]]] = {}
    for name in names:
        curves[name] = sorted((r["parameters"]["value"], r.get("residual_swing_deg")) for r in rows
                              if r["parameters"]["strategy"] == name and r["parameters"]["axis"] == axis
                              and r["status"] == "complete" and r.get("residual_swing_deg") is not None)
    failed = {name: sum(1 for r in rows if r["parameters"]["strategy"] == name and r["parameters"]["axis"] == axis
                        and r["status"] != "complete") for name in names}
    fig, axes = _grid(len(names), 1, (3.3, 2.6), ("log",))
    for i, (name, (ax,)) in enumerate(zip(names, axes)):
        for other, pts in curves.items():
            if other != name and pts:
                ax.plot(*zip(*pts), marker=".", ms=3, **_OTHERS)
        style = _style(i)
        if curves[name]:
            ax.plot(*zip(*curves[name]), marker="o", ms=4.5, lw=1.0, zorder=3, **style)
        title = name + (f" ({failed[name]} failed)" if failed[name] else "")
        ax.set_title(title, fontsize=9, color=style["color"])
        ax.tick_params(labelsize=7)
        if i % _PER_ROW == 0:
            ax.set_ylabel("residual swing [deg]", fontsize=8)
        else:
            ax.tick_params(labelleft=False)
    fig.supxlabel(label, fontsize=9)
    fig.suptitle(f"robustness: {axis}; residual swing at the end of the dwells, one strategy per panel, "
                 "the others in grey", fontsize=10)
    fig.subplots_adjust(left=0.06, right=0.99, top=0.88, bottom=0.13, hspace=0.4, wspace=0.06)
    return _save(fig, path)
