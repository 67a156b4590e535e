"""The outputs of a sweep: ``runs.csv``, ``failures.csv``, ``summary.json``, the figures, and
the folder they go into.

Every file is staged under a temporary name; :class:`SweepFolder` (an
:class:`orchestration.store.folder.RunFolder`: one ``fcntl`` lock per folder) commits them all at
once, removing the earlier sweep's files first, or leaves ``runs.partial.csv`` and
``error.txt`` beside the earlier complete sweep's files (:meth:`SweepFolder.fail_sweep`).  The
columns and the summary are described in ``docs/sweeps.md``.
"""
from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Callable, Iterable, Optional

import numpy as np

from orchestration.store.files import (
    commit,
    commit_all,
    discard,
    remove_temporaries,
    stage_text,
    staged_file,
    staged_path,
)
from orchestration.store.folder import RunFolder
from orchestration.studies.sweep.cluster import SweepRun
from orchestration.studies.sweep.figures import SUMMARISED, draw_figures
from orchestration.studies.sweep.figures import value_of as _value
from orchestration.studies.sweep.spec import SweepSpec
from orchestration.studies.sweep.worker import METRICS, Row

RUNS_CSV, FAILURES_CSV, SUMMARY_JSON, SWEEP_TOML = "runs.csv", "failures.csv", "summary.json", "sweep.toml"
PARTIAL_CSV, ERROR_TXT = "runs.partial.csv", "error.txt"
#: every file a sweep writes, and the globs of its figures
SWEEP_FILES = (RUNS_CSV, FAILURES_CSV, SUMMARY_JSON, SWEEP_TOML, PARTIAL_CSV, ERROR_TXT)
FIGURE_GLOBS = ("hist_*.png", "scatter_*.png")

# -- the rows ----------------------------------------------------------------------------------------
def judge(row: Row, bounds: dict) -> tuple[Optional[bool], str]:
    """(within_bounds, missed) of a row: None and "" unless it is complete."""
    if row.status != "complete":
        return None, ""
    missed = []
    err = _value(row, "max_end_of_transition_error_mm")
    if not err <= bounds["end_error_mm"]:
        missed.append(f"end-of-transition error {err:.3f} mm > {bounds['end_error_mm']:g} mm"
                      if math.isfinite(err) else "no transition ended")
    u = _value(row, "max_abs_u_V")
    if not u < bounds["u_V"] - 1e-9:
        missed.append(f"max |u| {u:.2f} V reached the {bounds['u_V']:g} V limit")
    return not missed, "; ".join(missed)


def flat_rows(spec: SweepSpec, rows: list[Row]) -> tuple[list[str], list[dict]]:
    """(header, rows) of runs.csv."""
    header = ["index", "status", *spec.columns, *METRICS, "within_bounds", "missed", "cause"]
    out = []
    for row in rows:
        within, missed = judge(row, spec.bounds)
        flat = {"index": row.index, "status": row.status}
        flat.update({c: row.parameters.get(c) for c in spec.columns})
        flat.update(row.metrics())
        flat.update({"within_bounds": within, "missed": missed, "cause": row.cause})
        out.append(flat)
    return header, out


def _cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return "" if math.isnan(value) else repr(value)
    return str(value)


def _write_csv(path: Path, header: list[str], rows: list[dict]) -> Path:
    """The CSV staged beside ``path`` (:mod:`orchestration.store.files`); returns the staged file."""
    with staged_file(path, newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for row in rows:
            w.writerow([_cell(row[h]) for h in header])
    return staged_path(path)


# -- the summary -------------------------------------------------------------------------------------
def percentiles(values: Iterable[Optional[float]]) -> dict:
    """n, p50, p95, max of the finite values (numpy's linear percentiles); None when empty."""
    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], float)
    if not v.size:
        return {"n": 0, "p50": None, "p95": None, "max": None}
    return {"n": int(v.size), "p50": float(np.percentile(v, 50)), "p95": float(np.percentile(v, 95)),
            "max": float(v.max())}


def summarize(spec: SweepSpec, flat: list[dict], run: Optional[SweepRun] = None) -> dict:
    """The content of summary.json, from the rows of :func:`flat_rows`."""
    complete = [r for r in flat if r["status"] == "complete"]
    counts = {
        "runs": len(flat),
        "complete": len(complete),
        "failed": sum(r["status"] == "failed" for r in flat),
        "crashed": sum(r["status"] == "crashed" for r in flat),
        "within_bounds": sum(bool(r["within_bounds"]) for r in complete),
        "missed_bounds": sum(not r["within_bounds"] for r in complete),
        "end_error_over_bound": sum(not _value(r, "max_end_of_transition_error_mm") <= spec.bounds["end_error_mm"]
                                    for r in complete),
        "u_at_limit": sum(not _value(r, "max_abs_u_V") < spec.bounds["u_V"] - 1e-9 for r in complete),
        "not_settled": sum(not math.isfinite(_value(r, "settling_time_s")) for r in complete),
    }
    out = {
        "name": spec.name,
        "sweep_file": str(spec.path),
        "runs": spec.runs,
        "seed": spec.seed,
        "parameters": spec.columns,
        "counts": counts,
        "bounds": spec.bounds,
        "settling": {**spec.settling, "definition": "per transition: time from its start until the trolley's XY "
                     "distance from its goal stays within position_mm (and the swing amplitude within swing_deg, "
                     "if set) through the end of its dwell; max over transitions; empty if one never settles"},
        "metrics": {m: percentiles(_value(r, m) for r in complete) for m in SUMMARISED},
    }
    if run is not None:
        out["cluster"] = {"scheduler": run.scheduler, "workers": run.workers,
                          "startup_s": round(run.startup_s, 3), "run_s": round(run.run_s, 3),
                          "runs_per_s": round(len(flat) / run.run_s, 3) if run.run_s > 0 else None}
    return out


# -- the figures -------------------------------------------------------------------------------------
def figures(spec: SweepSpec, flat: list[dict], out: Path) -> dict[Path, Path]:
    """``hist_metrics.png`` and ``scatter_<metric>.png`` (:mod:`.figures`), staged: {final: temporary}."""
    return draw_figures(spec, flat, summarize(spec, flat)["counts"], out)


# -- staging -----------------------------------------------------------------------------------------
def stage_outputs(spec: SweepSpec, rows: list[Row], out: Path, run: Optional[SweepRun] = None,
                  on_output: Optional[Callable[[Path], None]] = None,
                  check: Optional[Callable[[], None]] = None) -> dict[Path, Path]:
    """Every output of a complete sweep under a temporary name: {final: temporary}, runs.csv last.

    After each file, ``on_output(final)`` and ``check()`` are called (the command checks for a
    signal there).  If anything raises, every temporary file is removed before it propagates.
    """
    out = Path(out)
    header, flat = flat_rows(spec, rows)
    staged: dict[Path, Path] = {}

    def add(final: Path, tmp: Path) -> None:
        staged[final] = tmp
        if on_output is not None:
            on_output(final)
        if check is not None:
            check()

    try:
        add(out / FAILURES_CSV, _write_csv(out / FAILURES_CSV, header, [
            r for r in flat if r["status"] != "complete" or not r["within_bounds"]]))
        add(out / SUMMARY_JSON, stage_text(out / SUMMARY_JSON, json.dumps(summarize(spec, flat, run), indent=2)
                                           + "\n"))
        add(out / SWEEP_TOML, stage_text(out / SWEEP_TOML, spec.text))
        for final, tmp in figures(spec, flat, out).items():
            add(final, tmp)
        add(out / RUNS_CSV, _write_csv(out / RUNS_CSV, header, flat))
    except BaseException:
        discard(staged)
        remove_temporaries(out)
        raise
    return staged


# -- the folder --------------------------------------------------------------------------------------
class SweepFolder(RunFolder):
    """The output folder of a sweep, locked while the sweep goes on (a context manager).

    The lock is :class:`~orchestration.store.folder.RunFolder`'s: a second sweep (or run) into the
    folder is a ConfigError at once, ``... is in use by another crane run (pid N)``.
    """

    def __enter__(self) -> "SweepFolder":
        super().__enter__()
        return self

    def earlier_complete_run(self) -> bool:
        """True if the folder holds an earlier sweep's complete outputs."""
        return (self.path / RUNS_CSV).exists()

    def remove_earlier_run(self) -> None:
        """Remove every file of earlier sweeps (outputs, figures, partial results, errors)."""
        for name in SWEEP_FILES:
            (self.path / name).unlink(missing_ok=True)
        for pattern in FIGURE_GLOBS:
            for old in self.path.glob(pattern):
                old.unlink()

    def commit(self, staged: dict[Path, Path]) -> list[Path]:
        """Remove the earlier sweep's files, then rename every staged file into place (runs.csv
        last, so that it is there only when everything else is)."""
        self.remove_earlier_run()
        return commit_all({final: staged[final] for final in sorted(staged, key=lambda p: p.name == RUNS_CSV)})

    def fail_sweep(self, spec: SweepSpec, rows: list[Row], message: str) -> list[Path]:
        """What an interrupted or failed sweep leaves: the rows so far as ``runs.partial.csv``
        (its header alone if there are none) and ``error.txt``.  The earlier complete sweep's
        files stay as they are, and ``error.txt`` says so."""
        header, flat = flat_rows(spec, rows)
        partial = self.path / PARTIAL_CSV
        commit(_write_csv(partial, header, flat), partial)
        note = (f"\n{RUNS_CSV} and the other files beside it are those of the previous complete sweep"
                if self.earlier_complete_run() else "")
        error = self.path / ERROR_TXT
        commit(stage_text(error, message + note + "\n"), error)
        self._clean_temporaries()
        return [partial, error]


# -- the same, one call each (they take the folder's lock themselves) --------------------------------
def write_outputs(spec: SweepSpec, rows: list[Row], out: Path, run: Optional[SweepRun] = None) -> list[Path]:
    """Stage and commit every output of a complete sweep into ``out``; returns the files, runs.csv last."""
    with SweepFolder(out) as folder:
        return folder.commit(stage_outputs(spec, rows, folder.path, run))


def write_interrupted(spec: SweepSpec, rows: list[Row], out: Path, message: str) -> list[Path]:
    """What an interrupted sweep leaves in ``out``: runs.partial.csv and error.txt."""
    with SweepFolder(out) as folder:
        return folder.fail_sweep(spec, rows, message)


def prepare(out: Path) -> Path:
    """Create ``out`` and remove what an earlier sweep left there (without taking the lock; the
    command itself removes them only when a complete sweep commits its files)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    folder = SweepFolder(out)
    folder.remove_earlier_run()
    remove_temporaries(out)
    return out
