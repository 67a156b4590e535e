"""Writing a run's files so that a failed or interrupted run never looks complete.

Every file is written under a temporary name in the output folder and renamed into place
only when the whole run has succeeded.  Before a run starts, the previous run's files in
that folder are removed; a failed run leaves ``results.partial.csv`` and ``error.txt`` and
nothing else.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from .master import Results

RESULTS = "results.csv"
METRICS = "metrics.json"
PARTIAL = "results.partial.csv"
ERROR = "error.txt"


def prepare(out_dir: Path) -> Path:
    """Create ``out_dir`` and clear the files an earlier run of this tool left there."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    for name in (RESULTS, METRICS, PARTIAL, ERROR):
        (out / name).unlink(missing_ok=True)
    for png in out.glob("fig*.png"):
        png.unlink()
    for tmp in out.glob(".*.tmp"):
        tmp.unlink()
    return out


def _tmp(path: Path) -> Path:
    return path.with_name(f".{path.name}.tmp")


def write_csv(results: Results, path: Path) -> Path:
    """``time`` plus every recorded output as ``<component>.<variable>``, full precision."""
    path = Path(path)
    data = np.column_stack([results.time, results.data])
    tmp = _tmp(path)
    with open(tmp, "w") as f:
        f.write(",".join(["time"] + results.columns) + "\n")
        np.savetxt(f, data, delimiter=",", fmt="%.17g")
    return tmp


def write_json(obj, path: Path) -> Path:
    tmp = _tmp(Path(path))
    tmp.write_text(json.dumps(obj, indent=2, sort_keys=False) + "\n")
    return tmp


def commit(staged: dict[Path, Path]) -> list[Path]:
    """Rename every staged temporary file to its final name; results.csv goes last."""
    order = sorted(staged, key=lambda p: p.name == RESULTS)
    for final in order:
        os.replace(staged[final], final)
    return order


def write_failure(results: Results | None, out_dir: Path, message: str) -> list[Path]:
    """What a failed run leaves: the partial data (clearly named) and the error."""
    out = Path(out_dir)
    written = []
    if results is not None and results.data.shape[0]:
        tmp = write_csv(results, out / PARTIAL)
        os.replace(tmp, out / PARTIAL)
        written.append(out / PARTIAL)
    (out / ERROR).write_text(message + "\n")
    written.append(out / ERROR)
    return written


def read_csv(path: Path) -> Results:
    """Read a results.csv back (for ``crane plot``)."""
    path = Path(path)
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    time = data[:, 0]
    step = float(time[1] - time[0]) if len(time) > 1 else 0.01
    return Results(time=time, columns=header[1:], data=data[:, 1:], complete=True, wall_time=0.0,
                   steps=len(time) - 1, meta={"step_size": round(step, 12)})


class CsvSink:
    """Streams a run's rows into a CSV under a temporary name (``Master.run(sink=...)``).

    ``finish()`` renames it to its final name; an unfinished stream never looks complete.
    """

    def __init__(self, path, step_size: float, start_time: float = 0.0):
        self.path = Path(path)
        self.tmp = _tmp(self.path)
        self.h, self.t0 = step_size, start_time
        self.file = None
        self.rows = 0

    def __call__(self, first_row: int, columns, data):
        if self.file is None:
            self.file = open(self.tmp, "w")
            self.file.write(",".join(["time"] + list(columns)) + "\n")
        time = self.t0 + self.h * np.arange(first_row, first_row + data.shape[0])
        np.savetxt(self.file, np.column_stack([time, data]), delimiter=",", fmt="%.17g")
        self.rows += data.shape[0]

    def finish(self) -> Path:
        self.file.close()
        os.replace(self.tmp, self.path)
        return self.path

    def abandon(self):
        if self.file is not None:
            self.file.close()
        self.tmp.unlink(missing_ok=True)
