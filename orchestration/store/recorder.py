"""Recording a run in constant memory: what goes to disk, what is measured on the way.

A :class:`Recorder` is an observer of the run (``master.run(observers=[recorder])``, see
:mod:`orchestration.cosim.observers`): the stepping does not know what is recorded.  Every row
of the run reaches it, in windows, and it

* **writes** ``time`` and the selected columns to a CSV under a temporary name, the values at
  full precision (``%.17g``), the time as its grid point (:mod:`orchestration.store.grid`):
  row 0 (the state after initialization), then every n-th step (rows n, 2n, ...;
  n = ``output_interval`` / step size) and **always the last step**, whatever its number,
  so the file ends with the state the run ended in.  :meth:`Recorder.finish` renames it into
  place; :meth:`Recorder.abandon` renames what was written to the partial name (or removes it
  if no row was written).  Neither leaves a temporary file behind.
* **measures** the run from every row, whatever the output interval
  (:class:`orchestration.analysis.metrics.MetricStream`): :meth:`Recorder.metrics` equals
  ``metrics.compute`` of the whole run.
* **keeps a copy for the figures** in memory, of at most ``max_figure_rows`` rows (8 000 by
  default) of every column (:class:`orchestration.store.extremes.FigureCopy`): every row while
  they fit, then every row where the run changes (its moves and the seconds after them) and,
  where it is steady, per block of k steps (k a power of two, doubled whenever the copy is full),
  the block's last row and the rows where each column, and each signal the figures derive (the
  tracking error, the observer's errors, the swing amplitude), is lowest and highest; a run that
  changes throughout thins its changing part the same way, in blocks of m <= k steps.  Every
  kept row is one whole step, so a figure computes from it what it computes from every step, and
  no extreme of a block is lost.  The copy ends with the run's last row.
  :meth:`Recorder.figure_results` returns it; when k > 1 its ``meta["decimated"]`` is
  ``{"every": k, "steps": N, "extremes": True, "changing_every": m}`` (N steps in the run) and
  its ``meta["step_size"]`` is the blocks' length, k times the run's step.

``record`` selects the columns by globs over ``<component>.<variable>`` (``fnmatch``, case
sensitive; a list, or one string of patterns separated by commas), all of them by default; the
CSV keeps the master's column order.  ``time`` is always the first column.  A pattern that
matches no column is refused: :meth:`Recorder.check` validates the patterns against the column
names before the run starts (:func:`recorded_columns` gives them for an engine).

Memory: one window of the master, a few rows for the metrics, a few values per transition,
the figure copy.  Nothing grows with the number of steps.
"""
from __future__ import annotations

import math
from fnmatch import fnmatchcase
from pathlib import Path
from typing import Optional, Sequence, TextIO

import numpy as np

from orchestration.analysis import MetricStream
from orchestration.cosim.engine import Engine
from orchestration.cosim.errors import ConfigError
from orchestration.cosim.observers import Observer
from orchestration.cosim.results import Results
from orchestration.crane.signals import G
from orchestration.store import files
from orchestration.store.extremes import FigureCopy
from orchestration.store.grid import format_rows, time_digits

#: at most this many rows in the copy kept for the figures
MAX_FIGURE_ROWS = 8_000

#: an output interval must be a whole multiple of the step size within this relative tolerance
INTERVAL_TOLERANCE = 1e-9

#: rows formatted per write
_WRITE_ROWS = 256


def output_every(output_interval: object, step_size: float) -> int:
    """n, the number of steps per recorded row, of ``output_interval`` [s] (None: every step).

    ConfigError unless it is a finite number of seconds > 0 that is a whole multiple of the step
    size (within 1e-9 relative)."""
    if output_interval is None:
        return 1
    h = float(step_size)
    valid = f"a whole multiple n x {h:g} s of the step size, n >= 1 ({h:g}, {2 * h:g}, {3 * h:g}, ... s)"
    value = output_interval.item() if isinstance(output_interval, np.generic) else output_interval
    if (isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value)
            or value <= 0):
        raise ConfigError(f"output_interval = {output_interval!r} is outside its valid range: {valid}")
    n = round(value / h)
    if n < 1 or abs(value - n * h) > INTERVAL_TOLERANCE * value:
        raise ConfigError(f"output_interval = {value:g} s is not {valid}")
    return int(n)


def parse_record(text: str) -> list[str]:
    """The patterns of ``--record PATTERN[,PATTERN...]``."""
    patterns = [p.strip() for p in str(text).split(",")]
    if not all(patterns):
        raise ConfigError(f"record = {text!r}: an empty pattern; give globs over <component>.<variable>, "
                          "separated by commas, e.g. plant.*,controller.u_*")
    return patterns


def _patterns(record: object) -> Optional[tuple[str, ...]]:
    if record is None:
        return None
    items = parse_record(record) if isinstance(record, str) else record
    if not isinstance(items, (list, tuple)) or not items or not all(isinstance(p, str) and p for p in items):
        raise ConfigError(f"record = {record!r} must be a non-empty list of patterns over "
                          "<component>.<variable> (globs such as plant.*)")
    return tuple(dict.fromkeys(items))


def recorded_columns(engine: Engine) -> list[str]:
    """The columns an engine (:class:`~orchestration.cosim.engine.Engine`) records, known before its run.

    Every Real, Integer and Boolean output of every component, as ``<component>.<variable>``
    (the same names as the rows the recorder will get; their order may differ)."""
    return list(engine.columns())


class Recorder(Observer):
    """An observer of a run: CSV rows every ``output_interval``, metrics of every row, figure copy.

    Parameters
    ----------
    path : the CSV's final name; it is written as ``.<name>.tmp`` in the same folder.
    step_size, start_time : the run's step h and t_0 [s]; row k is at t_0 + k h.
    output_interval : seconds between recorded rows, a whole multiple of h (None: every step).
    record : patterns over ``<component>.<variable>`` (None: every column).
    g : gravity for the swing amplitude in the metrics [m/s2].
    figures : keep the copy for the figures (False: no copy).
    max_figure_rows : the copy's size at most.
    window : the most steps per hand-over of rows it asks the master for (None: the master's default).
    """

    records = True

    def __init__(self, path: str | Path, step_size: float, start_time: float = 0.0,
                 output_interval: Optional[float] = None,
                 record: Optional[Sequence[str]] = None, g: float = G, figures: bool = True,
                 max_figure_rows: int = MAX_FIGURE_ROWS, window: Optional[int] = None):
        self.path = Path(path)
        self.window = window
        self.tmp = files.staged_path(self.path)
        self.h, self.t0, self.g = float(step_size), float(start_time), g
        self.every = output_every(output_interval, self.h)
        self.digits = time_digits(self.h, self.t0)
        self.patterns = _patterns(record)
        self.keep_figures, self.max_figure_rows = figures, max_figure_rows
        self.selected: Optional[list[str]] = None      # the CSV's columns after time
        self.columns: Optional[list[str]] = None       # every column of the run
        self.stream: Optional[MetricStream] = None
        self.figure_copy: Optional[FigureCopy] = None
        self.file: Optional[TextIO] = None
        self.rows_seen = 0                               # rows received
        self.rows_written = 0                            # rows in the CSV
        # (row, time, selected values) of the last row
        self._last: Optional[tuple[int, np.ndarray, np.ndarray]] = None
        self._last_written = -1                          # number of the last row in the CSV
        self.failed = False
        self.done = False

    # -- columns --------------------------------------------------------------------------------
    def check(self, columns: Sequence[str]) -> list[str]:
        """The columns the CSV will hold (after ``time``) of a run recording ``columns``.

        ConfigError naming every pattern that matches none of them."""
        columns = list(columns)
        if self.patterns is None:
            return columns
        unmatched = [p for p in self.patterns if not fnmatchcase("time", p)
                     and not any(fnmatchcase(c, p) for c in columns)]
        if unmatched:
            components = list(dict.fromkeys(c.partition(".")[0] for c in columns))
            example = f", e.g. {columns[0]}" if columns else ""
            raise ConfigError([f"record pattern {p!r} matches no recorded column (the columns are "
                               f"<component>.<variable> of {', '.join(components) or 'no component'}{example})"
                               for p in unmatched])
        return [c for c in columns if any(fnmatchcase(c, p) for p in self.patterns)]

    def _start(self, columns: list[str]) -> None:
        self.selected = self.check(columns)
        self.columns = columns
        self._where = [columns.index(c) for c in self.selected]
        self.stream = MetricStream(columns, self.h, self.g, start_time=self.t0)
        if self.keep_figures:
            self.figure_copy = FigureCopy(columns, self.max_figure_rows)
        self.file = open(self.tmp, "w")
        self.file.write(",".join(["time"] + self.selected) + "\n")

    # -- the observer ---------------------------------------------------------------------------
    def rows(self, first_row: int, columns: Sequence[str], data: np.ndarray) -> None:
        """Rows ``first_row``, ``first_row + 1``, ... of the run, as the master hands them over.

        A window that repeats rows already received is taken from the first new row on."""
        if self.failed or self.done:
            return
        try:
            columns = list(columns)
            if self.columns is None:
                self._start(columns)
            elif columns != self.columns:
                raise ValueError("the columns changed between windows")
            if first_row > self.rows_seen:
                raise ValueError(f"rows {self.rows_seen} to {first_row - 1} never arrived")
            skip = self.rows_seen - first_row
            if skip >= data.shape[0]:
                return
            data = np.asarray(data[skip:], dtype=float)
            first = first_row + skip
            rows = np.arange(first, first + data.shape[0])
            time = self.t0 + self.h * rows
            assert self.stream is not None                  # _start made it
            self.stream.feed(first, data, time)
            if self.figure_copy is not None:
                self.figure_copy.add(first, data)
            chosen = np.flatnonzero(rows % self.every == 0)
            self._write(time[chosen], data[chosen][:, self._where])
            if chosen.size:
                self._last_written = int(rows[chosen[-1]])
            self._last = (int(rows[-1]), time[-1:], data[-1:, self._where].copy())
            self.rows_seen = first + data.shape[0]
        except BaseException:
            self.failed = True
            raise

    def _write(self, time: np.ndarray, values: np.ndarray) -> None:
        assert self.file is not None                        # _start opened it
        for i in range(0, time.shape[0], _WRITE_ROWS):
            block = time[i:i + _WRITE_ROWS]
            self.file.write(format_rows(block, values[i:i + _WRITE_ROWS], self.digits))
            self.rows_written += block.shape[0]

    def _write_last(self) -> None:
        """The last row received, unless it is in the file already."""
        if self._last is not None and self._last[0] != self._last_written:
            row, time, values = self._last
            self._write(time, values)
            self._last_written = row

    # -- the end --------------------------------------------------------------------------------
    def finish(self, final_path: Optional[str | Path] = None) -> Path:
        """Write the last row (if not recorded yet), close the CSV and rename it to ``final_path``
        (default: ``path``).  ValueError (and nothing left on disk) if it failed or got no row."""
        if self.failed or self.file is None:
            self.abandon(None)
            raise ValueError("the recording failed; its file was removed" if self.failed
                             else "no row was recorded")
        final = Path(final_path) if final_path is not None else self.path
        try:
            self._write_last()
            self.file.close()
            files.commit(self.tmp, final)
        except BaseException:
            self.abandon(None)
            raise
        self.done = True
        if self.stream is not None:
            self.stream.close()
        return final

    def abandon(self, partial_path: Optional[str | Path] = None) -> Optional[Path]:
        """End a failed or interrupted recording.

        What was written, with the last row received, is renamed to ``partial_path``; if no row
        was written (or ``partial_path`` is None) the file is removed.  Returns the partial file
        or None; no temporary file is left in either case."""
        self.done = True
        try:
            if self.file is not None and not self.file.closed:
                try:
                    if not self.failed:
                        self._write_last()
                finally:
                    self.file.close()
            if partial_path is not None and self.rows_written and self.tmp.exists():
                files.commit(self.tmp, partial_path)
                return Path(partial_path)
            return None
        finally:
            self.tmp.unlink(missing_ok=True)

    # -- what the run gives ---------------------------------------------------------------------
    def metrics(self, results: Results) -> dict:
        """``metrics.compute`` of the whole run, from the stream; ``results`` (what ``Master.run``
        returned) gives the steps, completeness, wall time and start-up time."""
        if self.stream is None:
            raise ValueError("no row was recorded")
        return self.stream.metrics(results)

    def figure_results(self, results: Results) -> Results:
        """The copy for the figures as Results (every column; see the module docstring)."""
        copy = self.figure_copy
        if copy is None or self.columns is None:    # _start sets columns before the copy
            raise ValueError("no copy for the figures was kept")
        copy.close()
        k = copy.every
        steps, rows = copy.kept()
        if not steps.size:
            raise ValueError("no copy for the figures was kept")
        meta = dict(results.meta)
        if k > 1:
            meta["step_size"] = self.h * k
            meta["decimated"] = {"every": k, "steps": self.rows_seen - 1, "extremes": True,
                                 "changing_every": copy.fine}
        return Results(time=self.t0 + self.h * steps, columns=list(self.columns), data=rows,
                       complete=results.complete, wall_time=results.wall_time, steps=results.steps,
                       error=results.error, meta=meta)
