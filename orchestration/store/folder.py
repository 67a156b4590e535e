"""A run's output folder: one run at a time, files committed only when they are whole.

* **One run per folder.** :class:`RunFolder` takes an exclusive ``fcntl`` lock on
  ``<folder>/.crane.lock`` for the whole run; a second run into the folder is refused at once
  (exit code 2).  The kernel releases the lock when its process dies, so a killed run never
  blocks a later one.
* **Whole files only.** Every file is written under a temporary name and renamed into place.
  ``results.csv`` is committed as soon as the stepping has completed, before any metric or
  figure; committing it removes the files of earlier runs (metrics, figures, partial results),
  so the folder never mixes two runs' complete files.
* **One configuration per folder.** A run that knows its :class:`~orchestration.store.identity.RunIdentity`
  records it in ``<folder>/.crane-run.json`` beside its complete results.  A run of another
  configuration into a folder that holds one is refused at once (exit code 2) unless it may
  overwrite it; the same configuration replaces its own earlier run.
* **Nothing is lost.** A run that fails or is interrupted while stepping leaves
  ``results.partial.csv`` and ``error.txt``, and leaves the earlier complete run's files as they
  were; ``error.txt`` says so.  A refused run changes nothing.  No temporary file is ever left.
"""
from __future__ import annotations

import fcntl
import json
import os
from pathlib import Path
from typing import Any, Optional, Sequence, TextIO

import numpy as np

from orchestration.cosim.errors import ConfigError
from orchestration.cosim.results import Results
from orchestration.store.files import commit, commit_all, remove_temporaries, stage_text, staged_path, write_text
from orchestration.store.grid import format_rows, time_digits
from orchestration.store.identity import RunIdentity, describe

__all__ = ["RESULTS", "METRICS", "PARTIAL", "ERROR", "LOCK", "IDENTITY", "PARTIAL_FIGURE_PREFIX", "RunFolder",
           "commit_file", "write_csv", "write_json", "read_csv", "CsvSink"]

RESULTS = "results.csv"
METRICS = "metrics.json"
PARTIAL = "results.partial.csv"
ERROR = "error.txt"
LOCK = ".crane.lock"
#: the configuration of the complete run the folder holds (:class:`RunIdentity`)
IDENTITY = ".crane-run.json"
#: figures of a partial run, drawn by ``crane plot`` beside a complete run's
PARTIAL_FIGURE_PREFIX = "partial-"


class RunFolder:
    """The output folder of one run, locked while the run goes on (a context manager).

    With ``identity``, entering refuses (ConfigError) a folder whose complete run was made by
    another configuration, unless ``overwrite``; :meth:`record_identity` marks the folder as
    this run's once its results are committed.
    """

    def __init__(self, path: str | Path, identity: Optional[RunIdentity] = None, overwrite: bool = False):
        self.path = Path(path)
        self.identity, self.overwrite = identity, overwrite
        self._lock: Optional[int] = None

    def __enter__(self) -> "RunFolder":
        try:
            self.path.mkdir(parents=True, exist_ok=True)
            fd = os.open(self.path / LOCK, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as err:
            raise ConfigError(f"cannot use {self.path} as the output folder: {err.strerror}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "unknown"
            os.close(fd)
            raise ConfigError(f"{self.path} is in use by another crane run (pid {holder})") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        self._lock = fd
        try:
            self._check_identity()
        except ConfigError:
            os.close(fd)                # refused: the folder stays as it was, temporaries too
            self._lock = None
            raise
        self._clean_temporaries()       # left by a run that was killed: its lock is gone
        return self

    def earlier_identity(self) -> Optional[RunIdentity]:
        """The configuration of the complete run the folder holds, if it recorded one."""
        for name in (IDENTITY, METRICS):
            try:
                record = json.loads((self.path / name).read_text())
            except (OSError, ValueError):
                continue
            found = RunIdentity.from_record(record) if isinstance(record, dict) else None
            if found is not None:
                return found
        return None

    def _check_identity(self) -> None:
        """ConfigError if the folder's complete run is another configuration's (and may not be replaced)."""
        if self.identity is None or self.overwrite or not self.earlier_complete_run():
            return
        earlier = self.earlier_identity()
        if earlier is None or earlier.config_hash == self.identity.config_hash:
            return
        changed = self.identity.differences(earlier)
        what = f" ({describe(changed)} {'differs' if len(changed) == 1 else 'differ'})" if changed else ""
        by = f", made by `{earlier.command}`" if earlier.command else ""
        raise ConfigError(f"{self.path} holds the run of another configuration{what}{by}: choose another --out, "
                          "or add --overwrite to replace it")

    def record_identity(self) -> Optional[Path]:
        """Mark the folder as the run of :attr:`identity` (after its results were committed)."""
        if self.identity is None:
            return None
        return write_text(self.path / IDENTITY, json.dumps(self.identity.record(), indent=2) + "\n")

    def __exit__(self, *exc) -> None:
        self._clean_temporaries()
        if self._lock is not None:
            os.close(self._lock)        # releases the lock; the file stays for the next run
            self._lock = None

    def _clean_temporaries(self) -> None:
        remove_temporaries(self.path)

    def file(self, name: str) -> Path:
        return self.path / name

    def earlier_complete_run(self) -> bool:
        """True if the folder holds an earlier run's complete results."""
        return (self.path / RESULTS).exists()

    def remove_earlier_run(self) -> None:
        """Remove every file of earlier runs (results, metrics, figures, animations, partial
        results, errors): called just before a complete run's results are renamed into place."""
        for name in (RESULTS, METRICS, PARTIAL, ERROR):
            (self.path / name).unlink(missing_ok=True)
        for pattern in ("fig*.png", f"{PARTIAL_FIGURE_PREFIX}fig*.png", "animation.*",
                        f"{PARTIAL_FIGURE_PREFIX}animation.*"):
            for old in self.path.glob(pattern):
                old.unlink()

    def commit_results(self, staged: Path) -> Path:
        """Rename the staged results into place, after removing every file of earlier runs."""
        self.remove_earlier_run()
        return commit_file(staged, self.path / RESULTS)

    def commit(self, staged: dict[Path, Path]) -> list[Path]:
        """Rename every staged temporary file to its final name."""
        return commit_all(staged)

    def fail(self, message: str, partial: Optional[Results] = None, keep_partial: bool = False,
             earlier_note: bool = True) -> list[Path]:
        """What a failed or interrupted run leaves: its partial rows and ``error.txt``.

        ``partial`` holds the rows in memory; ``keep_partial`` says that a streamed recording
        already left them as ``results.partial.csv``.  The earlier complete run's files stay as
        they are, and ``error.txt`` says so (``earlier_note``).
        """
        written = []
        final = self.path / PARTIAL
        if keep_partial:
            written.append(final)
        elif partial is not None and partial.data.shape[0]:
            commit(write_csv(partial, final), final)
            written.append(final)
        else:
            final.unlink(missing_ok=True)
        note = (f"\n{RESULTS} and the other files beside it are those of the previous complete run"
                if earlier_note and self.earlier_complete_run() else "")
        written.append(commit(stage_text(self.path / ERROR, message + note + "\n"), self.path / ERROR))
        self._clean_temporaries()
        return written


def commit_file(staged: Path, final: Path) -> Path:
    """Rename a staged temporary file to its final name; returns the final name."""
    return commit(staged, final)


def write_csv(results: Results, path: Path) -> Path:
    """``time`` (its grid point, :mod:`orchestration.store.grid`) plus every recorded output as
    ``<component>.<variable>`` at full precision."""
    path = Path(path)
    step = float(results.meta.get("step_size", 0.0) or 0.0)
    digits = time_digits(step, float(results.time[0])) if step > 0 and len(results.time) else 17
    tmp = staged_path(path)
    with open(tmp, "w") as f:
        f.write(",".join(["time"] + results.columns) + "\n")
        f.write(format_rows(results.time, results.data, digits))
    return tmp


def write_json(obj: Any, path: Path) -> Path:
    """``obj`` as indented JSON in the staged file of ``path``; returns the staged file."""
    return stage_text(path, json.dumps(obj, indent=2, sort_keys=False) + "\n")


def read_csv(path: Path) -> Results:
    """Read a results.csv (or a results.partial.csv, marked incomplete) back, e.g. for ``crane plot``."""
    path = Path(path)
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    time = data[:, 0]
    step = float(time[1] - time[0]) if len(time) > 1 else 0.01
    return Results(time=time, columns=header[1:], data=data[:, 1:], complete=path.name != PARTIAL, wall_time=0.0,
                   steps=len(time) - 1, meta={"step_size": round(step, 12)})


class CsvSink:
    """Streams a run's rows into a CSV under a temporary name (wrapped as an observer, :class:`orchestration.cosim.observers.RowSink`).

    ``finish()`` renames it to its final name; an unfinished stream never looks complete.
    """

    def __init__(self, path: str | Path, step_size: float, start_time: float = 0.0):
        self.path = Path(path)
        self.tmp = staged_path(self.path)
        self.h, self.t0 = step_size, start_time
        self.file: Optional[TextIO] = None
        self.rows = 0

    def __call__(self, first_row: int, columns: Sequence[str], data: np.ndarray) -> None:
        if self.file is None:
            self.file = open(self.tmp, "w")
            self.file.write(",".join(["time"] + list(columns)) + "\n")
        time = self.t0 + self.h * np.arange(first_row, first_row + data.shape[0])
        self.file.write(format_rows(time, data, time_digits(self.h, self.t0)))
        self.rows += data.shape[0]

    def finish(self) -> Path:
        if self.file is None:
            raise ValueError("no row was streamed")
        self.file.close()
        return commit(self.tmp, self.path)

    def abandon(self) -> None:
        if self.file is not None:
            self.file.close()
        self.tmp.unlink(missing_ok=True)
