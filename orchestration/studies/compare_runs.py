"""``crane compare RUN_DIR RUN_DIR [...]``: one's own runs side by side.

Nothing runs: each run folder's results are read as they are (``results.csv``, or
``results.partial.csv`` when that is the newer one: a later run that failed, drawn and named as
partial), with the folder locked while it is read, so a run still writing into it is refused,
never half read.  Into the output folder (default ``results/compare-<run>-vs-<run>``):

* ``overlay.png``: the swing, the tracking error and the voltages of every run on the same axes
  (:func:`orchestration.viz.overlay.overlay_figure`);
* ``compare_runs.csv`` and ``compare_runs.md``: one row per run, its figures of merit from its
  ``metrics.json`` (empty for a partial run, which has none: the table says so).

The Markdown table is printed too.  The paper's six cases are the other mode of ``crane
compare`` (:func:`orchestration.studies.experiments.compare`).
"""
from __future__ import annotations

import csv
import io
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Optional, Sequence

from orchestration.cosim.errors import ConfigError
from orchestration.cosim.results import Results
from orchestration.store import folder as output
from orchestration.store.files import stage_text
from orchestration.viz.overlay import overlay_figure
from orchestration.viz.plots import with_run_step

__all__ = ["COMPARED", "OVERLAY", "TABLE_CSV", "TABLE_MD", "ComparedRun", "read_run", "default_out",
           "compare_table", "compare_runs"]

OVERLAY, TABLE_CSV, TABLE_MD = "overlay.png", "compare_runs.csv", "compare_runs.md"
#: the columns of the table after ``run`` and ``results``: (key, heading, where in metrics.json)
COMPARED = (
    ("simulated_time_s", "simulated [s]", ("simulated_time_s",)),
    ("peak_swing_deg", "peak swing [deg]", ("peak_swing_deg",)),
    ("swing_end_constant_deg", "swing amplitude, end of constant zone [deg]", ("max_swing_amplitude_end_constant_deg",)),
    ("end_error_mm", "end-of-transition error [mm]", ("max_end_of_transition_error_mm",)),
    ("max_tracking_x_mm", "max tracking error X, moving [mm]", ("max_tracking_error_moving_mm", "x")),
    ("max_tracking_y_mm", "max tracking error Y, moving [mm]", ("max_tracking_error_moving_mm", "y")),
    ("max_abs_u_x_V", "max abs u_x [V]", ("max_abs_u_V", "x")),
    ("max_abs_u_y_V", "max abs u_y [V]", ("max_abs_u_V", "y")),
    ("max_abs_u_l_V", "max abs u_l [V]", ("max_abs_u_V", "l")),
)


@dataclass
class ComparedRun:
    """One run folder as compared: its label, what was read, and its metrics (None if partial)."""

    label: str
    folder: Path
    results: Results
    partial: bool
    metrics: Optional[dict[str, Any]]


def _newer_partial(folder: Path) -> bool:
    complete, partial = folder / output.RESULTS, folder / output.PARTIAL
    if not complete.exists() and not partial.exists():
        raise ConfigError(f"{folder} holds no {output.RESULTS} or {output.PARTIAL} (is it the output folder "
                          "of a crane run?)")
    return partial.exists() and (not complete.exists() or partial.stat().st_mtime >= complete.stat().st_mtime)


def read_run(folder: Path) -> ComparedRun:
    """A run folder's results (locked while read; ConfigError if it is in use or holds none)."""
    folder = Path(folder)
    partial = _newer_partial(folder)
    with output.RunFolder(folder):
        if partial:
            results = output.read_csv(folder / output.PARTIAL)
            return ComparedRun(f"{folder.name} (partial, {results.steps} steps)", folder, results, True, None)
        results = with_run_step(output.read_csv(folder / output.RESULTS), folder / output.METRICS)
        try:
            metrics = json.loads((folder / output.METRICS).read_text())
        except (OSError, ValueError):
            metrics = None
        return ComparedRun(folder.name, folder, results, False, metrics if isinstance(metrics, dict) else None)


def default_out(folders: Sequence[Path]) -> Path:
    """``results/compare-<run>-vs-<run>...`` of the folders' names."""
    return Path("results") / ("compare-" + "-vs-".join(Path(f).resolve().name for f in folders))


def _metric(metrics: Optional[dict], where: tuple[str, ...]) -> Optional[float]:
    value: Any = metrics
    for key in where:
        value = value.get(key) if isinstance(value, dict) else None
    return float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else None


def compare_table(runs: Sequence[ComparedRun]) -> tuple[list[str], list[list[str]]]:
    """(header, rows) of the table: the run, what was read, then :data:`COMPARED`."""
    header = ["run", "results"] + [key for key, _, _ in COMPARED]
    rows = []
    for run in runs:
        read = output.PARTIAL if run.partial else output.RESULTS
        if not run.partial and run.metrics is None:
            read += f" (no {output.METRICS})"
        values = [_metric(run.metrics, where) for _, _, where in COMPARED]
        rows.append([run.folder.name, read] + ["" if v is None else f"{v:.6g}" for v in values])
    return header, rows


def _markdown(header: list[str], rows: list[list[str]]) -> str:
    headings = {key: heading for key, heading, _ in COMPARED}
    names = [headings.get(h, h) for h in header]
    lines = ["| " + " | ".join(names) + " |", "|" + "---|" * len(names)]
    lines += ["| " + " | ".join(cell or "n/a" for cell in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def _csv(header: list[str], rows: list[list[str]]) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(header)
    writer.writerows(rows)
    return buf.getvalue()


def compare_runs(folders: Sequence[str | Path], out: Optional[str | Path] = None, figures: bool = True,
                 progress: Optional[Callable[[float, float], None]] = None) -> tuple[str, list[Path]]:
    """Compare run folders (two or more) into ``out``; returns (the Markdown table, files written).

    ``progress(done, total)`` is told of each folder read and of the figure.  ConfigError for
    fewer than two folders, one named twice, an output folder that is one of them, a folder
    that holds no results or is in use.
    """
    paths = [Path(f) for f in folders]
    if len(paths) < 2:
        raise ConfigError("crane compare RUN_DIR RUN_DIR [...] needs two or more run folders "
                          "(without any it runs the paper's six cases)")
    resolved = [p.resolve() for p in paths]
    if len(set(resolved)) < len(resolved):
        raise ConfigError("crane compare: a run folder is named twice")
    target = Path(out) if out is not None else default_out(paths)
    if target.resolve() in resolved:
        raise ConfigError(f"crane compare: the output folder {target} is one of the compared runs; choose another --out")
    steps = len(paths) + (1 if figures else 0) + 1
    tick = progress or (lambda done, total: None)
    tick(0, steps)
    runs = []
    for i, path in enumerate(paths):
        runs.append(read_run(path))
        tick(i + 1, steps)
    labels = _unique_labels(runs)
    header, rows = compare_table(runs)
    table = _markdown(header, rows)
    with output.RunFolder(target) as folder:
        staged = {folder.file(TABLE_CSV): stage_text(folder.file(TABLE_CSV), _csv(header, rows)),
                  folder.file(TABLE_MD): stage_text(folder.file(TABLE_MD), table)}
        if figures:
            staged[folder.file(OVERLAY)] = overlay_figure(dict(zip(labels, (r.results for r in runs))),
                                                          folder.file(OVERLAY))
            tick(len(paths) + 1, steps)
        written = folder.commit(staged)
    tick(steps, steps)
    return table, written


def _unique_labels(runs: Sequence[ComparedRun]) -> list[str]:
    """The legend's labels: the folders' names, with their parents where two names are the same."""
    labels = [r.label for r in runs]
    if len(set(labels)) == len(labels):
        return labels
    return [f"{r.folder.parent.name}/{r.label}" for r in runs]
