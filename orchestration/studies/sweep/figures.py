"""The figures of a sweep: ``hist_metrics.png`` and ``scatter_<metric>.png``.

Every run of the sweep is on every scatter: a complete run at its value (blue within the bounds,
red when it missed one); a complete run without a value (a move that never settled, a metric a
swapped-in FMU cannot give) as a grey triangle on the top edge; a failed or crashed run as a
black cross on the bottom edge.  Each panel's title counts them.  A parameter drawn by
``choice`` is a category: its values are evenly spaced ticks, labelled as written in the file,
with the runs spread a little around each, never a continuous axis between them.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Optional

import numpy as np
from matplotlib.ticker import MaxNLocator

from orchestration.studies.sweep.distributions import Distribution
from orchestration.studies.sweep.spec import GUST_KEYS, SweepSpec
from orchestration.studies.sweep.worker import METRICS
from orchestration.viz.figure import pyplot, stage_png

__all__ = ["SUMMARISED", "LABELS", "value_of", "categories", "draw_figures"]

#: the metrics summarised with percentiles (and drawn)
SUMMARISED = METRICS[:5]
LABELS = {"peak_swing_deg": "peak swing [deg]", "max_end_of_transition_error_mm": "end-of-transition error [mm]",
          "max_abs_u_V": "max |u| [V]", "settling_time_s": "settling time [s]",
          "residual_swing_deg": "residual swing [deg]"}
#: half the width of the spread of the runs around a category's tick
_JITTER = 0.15


def value_of(row: Any, key: str) -> float:
    """A metric of a row (a :class:`~.worker.Row` or a row of runs.csv) as a float (NaN where it has none)."""
    v = row.get(key)
    return float(v) if v is not None else math.nan


def _distribution(spec: SweepSpec, column: str) -> Optional[Distribution]:
    dist = dict(spec.distributions).get(column)
    if dist is None and spec.gust is not None and column.startswith("gust."):
        entry = spec.gust.get(column.partition(".")[2])
        dist = entry if isinstance(entry, Distribution) else None
    return dist


def categories(spec: SweepSpec, column: str) -> Optional[list]:
    """The values of a column drawn by ``choice``, in the file's order (None: a continuous one)."""
    dist = _distribution(spec, column)
    if dist is None or dist.kind != "choice":
        return None
    return list(dict.fromkeys(dist.args))


def _label(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return f"{value:g}" if isinstance(value, float) else str(value)


def _positions(spec: SweepSpec, column: str, rows: list[dict]) -> np.ndarray:
    """The x of each row on the panel of ``column``: its value, or its category's index with a
    spread that depends on the run's index only (the same figure for the same sweep)."""
    cats = categories(spec, column)
    if cats is None:
        return np.array([math.nan if r[column] is None else float(r[column]) for r in rows])
    spread = [(((r["index"] * 0.6180339887) % 1.0) * 2 - 1) * _JITTER for r in rows]
    return np.array([cats.index(r[column]) + s if r[column] in cats else math.nan for r, s in zip(rows, spread)])


def _bound_lines(ax, spec: SweepSpec, metric: str, vertical: bool) -> None:
    line = ax.axvline if vertical else ax.axhline
    if metric == "max_end_of_transition_error_mm":
        line(spec.bounds["end_error_mm"], color="tab:red", ls="--", lw=0.8)
    if metric == "max_abs_u_V":
        line(spec.bounds["u_V"], color="tab:red", ls="--", lw=0.8)


def _histograms(spec: SweepSpec, flat: list[dict], counts: dict, out: Path) -> Path:
    complete = [r for r in flat if r["status"] == "complete"]
    fig, axes = pyplot.subplots(2, 3, figsize=(12, 7))
    for ax, m in zip(axes.flat, SUMMARISED):
        v = [x for x in (value_of(r, m) for r in complete) if math.isfinite(x)]
        if v:
            ax.hist(v, bins=min(40, max(5, int(math.sqrt(len(v))) * 2)), color="tab:blue", alpha=0.8)
        _bound_lines(ax, spec, m, vertical=True)
        ax.set_xlabel(LABELS[m])
        ax.set_ylabel("runs")
        ax.set_title(_panel_title(flat, complete, m), fontsize=9)
    axes.flat[-1].axis("off")
    axes.flat[-1].text(0.05, 0.95, "\n".join(f"{k}: {v}" for k, v in counts.items()), va="top", family="monospace")
    fig.suptitle(f"sweep {spec.name}: {len(flat)} runs, seed {spec.seed}")
    fig.subplots_adjust(left=0.06, right=0.98, top=0.9, bottom=0.08, hspace=0.4, wspace=0.3)
    return stage_png(fig, out / "hist_metrics.png")


def _panel_title(flat: list[dict], complete: list[dict], metric: str) -> str:
    """``n of N runs`` with a value, and what the others are."""
    valued = sum(math.isfinite(value_of(r, metric)) for r in complete)
    parts = [f"{valued} of {len(flat)} runs"]
    if len(complete) - valued:
        parts.append(f"{len(complete) - valued} without a value")
    if len(flat) - len(complete):
        parts.append(f"{len(flat) - len(complete)} failed")
    return ", ".join(parts)


def _scatter_panel(ax, spec: SweepSpec, flat: list[dict], column: str, metric: str) -> None:
    """One parameter against one metric, every run on it."""
    x = _positions(spec, column, flat)
    y = np.array([value_of(r, metric) for r in flat])
    complete = np.array([r["status"] == "complete" for r in flat])
    within = np.array([bool(r["within_bounds"]) for r in flat])
    has = np.isfinite(y)
    edge = ax.get_xaxis_transform()          # x in data, y in axes fraction
    for mask, style in ((complete & has & within, dict(s=8, color="tab:blue", label="within bounds")),
                        (complete & has & ~within, dict(s=8, color="tab:red", label="missed a bound"))):
        if mask.any():
            ax.scatter(x[mask], y[mask], **style)
    if (complete & ~has).any():
        ax.scatter(x[complete & ~has], np.full((complete & ~has).sum(), 0.97), transform=edge, marker="^", s=14,
                   color="0.5", label="never settled" if metric == "settling_time_s" else "no value", clip_on=False)
    if (~complete).any():
        ax.scatter(x[~complete], np.full((~complete).sum(), 0.03), transform=edge, marker="x", s=14,
                   color="black", label="failed or crashed", clip_on=False)
    _bound_lines(ax, spec, metric, vertical=False)
    cats = categories(spec, column)
    if cats is not None:
        ax.set_xticks(range(len(cats)), [_label(c) for c in cats])
        ax.set_xlim(-0.5, len(cats) - 0.5)
    else:
        ax.xaxis.set_major_locator(MaxNLocator(4))
    ax.set_xlabel(column + (" (category)" if cats is not None else ""), fontsize=8)
    ax.set_ylabel(LABELS[metric], fontsize=8)
    ax.set_title(_panel_title(flat, [r for r in flat if r["status"] == "complete"], metric), fontsize=7)
    ax.tick_params(labelsize=7)


def _varied(spec: SweepSpec, flat: list[dict]) -> list[str]:
    """The drawn columns that vary (a fixed gust entry or the noise seed tells nothing here)."""
    fixed_gust = {f"gust.{k}" for k in GUST_KEYS if spec.gust is not None and not isinstance(spec.gust[k], Distribution)}
    return [c for c in spec.columns if c != "plant.noise_seed" and c not in fixed_gust
            and len({r[c] for r in flat if r[c] is not None}) > 1]


def draw_figures(spec: SweepSpec, flat: list[dict], counts: dict, out: Path) -> dict[Path, Path]:
    """``hist_metrics.png`` and ``scatter_<metric>.png``, staged: {final: temporary}."""
    staged = {out / "hist_metrics.png": _histograms(spec, flat, counts, out)}
    params = _varied(spec, flat)
    if not params:
        return staged
    ncols = min(4, len(params))
    nrows = math.ceil(len(params) / ncols)
    for m in SUMMARISED:
        fig, axes = pyplot.subplots(nrows, ncols, figsize=(3.2 * ncols, 2.9 * nrows), squeeze=False)
        for ax, p in zip(axes.flat, params):
            _scatter_panel(ax, spec, flat, p, m)
        for ax in list(axes.flat)[len(params):]:
            ax.axis("off")
        handles = {h.get_label(): h for ax in axes.flat for h in ax.collections if not h.get_label().startswith("_")}
        fig.legend(list(handles.values()), list(handles), loc="lower center", ncol=len(handles), fontsize=7,
                   frameon=False)
        fig.suptitle(f"sweep {spec.name}: {LABELS[m]} against the drawn parameters, all {len(flat)} runs",
                     fontsize=10)
        fig.subplots_adjust(left=0.08, right=0.98, top=1 - 0.6 / (2.9 * nrows), bottom=0.75 / (2.9 * nrows),
                            hspace=0.6, wspace=0.4)
        name = f"scatter_{m}.png"
        staged[out / name] = stage_png(fig, out / name)
    return staged
