"""The copy of a run kept for its figures: every row where it changes, whole rows with every block's extremes where it is steady.

A figure of a long run is drawn from a copy of bounded size.  Every n-th row alone would miss a
peak between kept rows; the copy keeps instead, per block of k steps (rows (j-1)k+1 .. jk),

* the block's last row (rows k, 2k, ...: the copy's regular grid), row 0 and the run's last row;
* for every column the figures draw (:data:`PLOTTED`), the row where it is lowest and the row
  where it is highest in the block;
* the same for the signals the figures derive across columns or rows (:func:`derived`): the
  tracking error d_ref(k) - d(t_k) of every axis (row k+1's reference against row k's plant, so
  row k+1 is kept beside row k), the swing observer's errors, the swing amplitude and the load's
  offset from the trolley;
* and, where the run **changes**, the same per block of m steps (m = 1 at first: every row, with
  the row after each): a figure zoomed to the moves of a long run draws them from every step.

The run changes in a span of :data:`SPAN` steps when any of those signals' lowest or highest
value in it differs from the previous span's by more than :data:`STEADY` (a tenth) of that
signal's range so far in the run.  A signal at rest, or swinging steadily with a period shorter
than a span, is steady; so is one that jitters within its envelope (an observer's error driven
by an encoder's steps, a swing's slow precession: a few hundredths of their range from span to
span), while a move shifts the extremes of its positions, speeds and voltages by far more.  The
:data:`AFTER` spans after a change count as changing too (the seconds after a move that a
zoomed figure shows).  Generic: no signal is singled out.

Every kept row is one whole step of the run, so a figure computes from the copy's rows what it
computes from a full-rate record, value for value; and a line drawn from them through
:mod:`orchestration.viz.decimate` reaches each block's lowest and highest, as the full record's
does.  k and m are powers of two.  When the copy is full the steady part's k doubles (the
extremes of a doubled block are among those of its halves) until it takes at most a sixteenth
of the copy; if the changing part alone leaves less than a sixteenth free, its m doubles too
(m <= k; at m = k the copy is that of blocks of k steps alone).  Memory: ``capacity`` rows of
every column and a flag per row, and the rows of a window or of :data:`BATCH` rows (the larger)
while they wait to be sorted.
"""
from __future__ import annotations

from typing import Callable, Optional

import numpy as np

from cranefmi import contract
from orchestration.analysis import pendulum_lengths
from orchestration.cosim.results import Results
from orchestration.crane.signals import G, swing_amplitude

__all__ = ["FigureCopy", "PLOTTED", "derived"]

#: columns of the extremes sorted at once (bounds the temporary arrays to a few MB)
_CHUNK = 16

#: rows queued before they are sorted: the cost of a sorting is mostly per call, and a paced
#: run hands its rows over a few dozen at a time
BATCH = 2048

#: steps per span judged changing or steady
SPAN = 256
#: a change of a span's extremes smaller than this fraction of a signal's range so far is steady
STEADY = 0.1
#: spans after a changing one that count as changing
AFTER = 3

Derive = Callable[[Results, np.ndarray], np.ndarray]


def _c(name: str) -> str:
    return contract.column(name)


def _tracking(ref: str, position: str) -> Derive:
    def error(r: Results, next_row: np.ndarray) -> np.ndarray:
        out = np.full(r.data.shape[0], np.nan)
        out[:-1] = np.where(next_row, r[ref][1:] - r[position][:-1], np.nan)
        return out
    return error


def _difference(estimate: str, true: str) -> Derive:
    return lambda r, _: r[estimate] - r[true]


def _amplitude(theta: str, omega: str, rope: str) -> Derive:
    return lambda r, _: swing_amplitude(r[theta], r[omega], pendulum_lengths(r, r[rope]), G)


#: the columns the figures draw over time or as paths (the trolley's and the load's)
PLOTTED = tuple(_c(n) for n in (
    "x_ref", "y_ref", "l_ref", "v_x_ref", "v_y_ref", "v_l_ref", "a_x_ref", "a_y_ref", "a_x_cmd", "a_y_cmd",
    "a_l_cmd", "u_x", "u_y", "u_l", "x", "y", "l", "x_meas", "y_meas", "l_meas", "theta_x", "theta_y",
    "theta_x_meas", "theta_y_meas", "load_x", "load_y", "load_z"))


def _offset(load: str, trolley: str) -> Derive:
    return lambda r, _: r[load] - r[trolley]


def _distance(r: Results, _: np.ndarray) -> np.ndarray:
    return np.hypot(r[_c("load_x")] - r[_c("x")], r[_c("load_y")] - r[_c("y")])


def derived(columns: list[str]) -> list[tuple[str, Derive, bool]]:
    """``[(name, compute(rows, next_row), across rows?)]`` of the signals the figures derive from
    ``columns`` (those whose columns are all there): the tracking errors, the observer's errors,
    the swing amplitudes, the load's offset from the trolley.

    ``compute`` takes the rows as Results and a mask, True at row i where row i+1 is the next
    step; a signal across rows (the tracking error, of the true position and of the encoder's)
    is NaN at a row without its next."""
    have = set(columns)
    out: list[tuple[str, Derive, bool]] = []
    for a in "xyl":
        for position in (_c(a), _c(f"{a}_meas")):
            if {_c(f"{a}_ref"), position} <= have:
                out.append((f"tracking error {position}", _tracking(_c(f"{a}_ref"), position), True))
    for a in "xy":
        for name in ("theta", "omega"):
            estimate, true = _c(f"{name}_{a}_est"), _c(f"{name}_{a}")
            if {estimate, true} <= have:
                out.append((f"{estimate} error", _difference(estimate, true), False))
    rope = next((r for r in (_c("l"), _c("l_meas")) if r in have), None)
    for a in "xy":
        theta, omega = _c(f"theta_{a}"), _c(f"omega_{a}")
        if rope is not None and {theta, omega} <= have:
            out.append((f"swing amplitude {a}", _amplitude(theta, omega, rope), False))
    if {_c("x"), _c("y"), _c("load_x"), _c("load_y")} <= have:          # the load's offset from the trolley
        out += [(f"load offset {a}", _offset(_c(f"load_{a}"), _c(a)), False) for a in "xy"]
        out.append(("load offset", _distance, False))
    return out


def _extreme_rows(steps: np.ndarray, values: np.ndarray, every: int,
                  across: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(kept: bool per row, rows whose next row is kept too) of rows ``steps`` (sorted, distinct)
    with ``values`` per signal, in blocks of ``every`` steps; ``across``: per signal, its extreme's
    next row is needed too."""
    n = steps.size
    block = np.where(steps == 0, -1, (steps - 1) // every)           # row 0: a block of its own
    starts = np.r_[0, np.flatnonzero(np.diff(block)) + 1]
    group = np.repeat(np.arange(starts.size), np.diff(np.r_[starts, n]))
    kept = steps % every == 0
    pairs = []
    order = np.arange(n)[:, None]
    for j in range(0, values.shape[1], _CHUNK):
        part = values[:, j:j + _CHUNK]
        nan = np.isnan(part)
        for sign in (1.0, -1.0):
            v = np.where(nan, np.inf, sign * part)
            low = np.minimum.reduceat(v, starts, axis=0)
            first = np.minimum.reduceat(np.where(v == low[group], order, n), starts, axis=0)
            kept[first.ravel()] = True
            pairs.append(first[:, across[j:j + _CHUNK]].ravel())
    return kept, np.concatenate(pairs) if pairs else np.empty(0, dtype=int)


def _spans(steps: np.ndarray, every: int) -> np.ndarray:
    """Index of the first row of each block of ``every`` steps among rows ``steps`` (row 0: its own)."""
    block = np.where(steps == 0, -1, (steps - 1) // every)
    return np.r_[0, np.flatnonzero(np.diff(block)) + 1]


class _Changes:
    """Which rows of a run lie where it changes (see the module's docstring), span after span."""

    def __init__(self, width: int):
        self.low, self.high = np.full(width, np.nan), np.full(width, np.nan)          # the run's so far
        self.last_low, self.last_high = np.full(width, np.nan), np.full(width, np.nan)  # the last span's
        self.since = AFTER + 1                  # spans since the last change

    def rows(self, steps: np.ndarray, values: np.ndarray) -> np.ndarray:
        """True per row of whole spans ``steps`` (the run's last may be partial) where the run changes."""
        starts = _spans(steps, SPAN)
        with np.errstate(invalid="ignore"):
            low, high = np.fmin.reduceat(values, starts, axis=0), np.fmax.reduceat(values, starts, axis=0)
            ref = (np.fmax.accumulate(np.vstack([self.high, high]))[1:]
                   - np.fmin.accumulate(np.vstack([self.low, low]))[1:])
            before_low = np.vstack([self.last_low, low[:-1]])
            before_high = np.vstack([self.last_high, high[:-1]])
            same = (((np.abs(low - before_low) <= STEADY * ref) | (np.isnan(low) & np.isnan(before_low)))
                    & ((np.abs(high - before_high) <= STEADY * ref) | (np.isnan(high) & np.isnan(before_high))))
        change = ~same.all(axis=1)
        span = np.arange(starts.size)
        last = np.maximum.accumulate(np.where(change, span, -1))
        since = np.where(last >= 0, span - last, self.since + span + 1)
        self.since = int(since[-1])
        self.low = np.fmin(self.low, np.fmin.reduce(low, axis=0))
        self.high = np.fmax(self.high, np.fmax.reduce(high, axis=0))
        self.last_low, self.last_high = low[-1], high[-1]
        return np.repeat(since <= AFTER, np.diff(np.r_[starts, steps.size]))


class FigureCopy:
    """The rows kept for the figures of a run of ``columns`` (see the module's docstring).

    Parameters
    ----------
    columns : the run's columns.
    capacity : rows kept at most (ValueError if too few for one block of every signal).
    """

    def __init__(self, columns: list[str], capacity: int):
        self.columns = list(columns)
        self.signals = derived(self.columns)
        self.plotted = [i for i, c in enumerate(self.columns) if c in PLOTTED]
        width = len(self.plotted) + len(self.signals)
        self.across = np.array([False] * len(self.plotted) + [a for _, _, a in self.signals], dtype=bool)
        # two blocks of their rows at most (a grid row, two extremes and a next row per signal), row 0, the last
        least = 2 * (1 + 2 * width + 2 * int(self.across.sum())) + 2
        if capacity < least:
            raise ValueError(f"the figure copy needs room for at least {least} rows for its {width} signals")
        self.capacity = capacity
        self.every = 1                       # k: steps per block where the run is steady
        self.fine = 1                        # m: steps per block where it changes
        self.steps = np.empty(0, dtype=np.int64)
        self.rows: Optional[np.ndarray] = None
        self.changing = np.empty(0, dtype=bool)     # per kept row: it lies where the run changes
        self.count = 0
        self._changes = _Changes(width)
        # rows not sorted yet, from row _queued_from on (the last span of them awaits the next rows)
        self._queue: list[np.ndarray] = []
        self._queued_from, self._queued = 0, 0
        self._keep_next = False              # the first queued row is the next row of a kept extreme
        self.last: Optional[tuple[int, np.ndarray]] = None          # the run's last row, once closed

    def add(self, first_row: int, data: np.ndarray) -> None:
        """Rows ``first_row``, ``first_row + 1``, ... (following the rows added before)."""
        if data.shape[0] == 0:
            return
        if not self._queue:
            self._queued_from = first_row
        self._queue.append(np.array(data, dtype=float))          # a copy: the master reuses its rows
        self._queued += data.shape[0]
        if self._queued > BATCH:
            self._flush(final=False)

    def close(self) -> None:
        """The last row added is the run's last (it is kept)."""
        if self._queued:
            self._flush(final=True)

    def _flush(self, final: bool) -> None:
        data = np.vstack(self._queue) if len(self._queue) > 1 else self._queue[0]
        steps = self._queued_from + np.arange(data.shape[0])
        # whole spans only, with the row after them (the next row of the last): the rest waits
        n = steps.size if final else int(_spans(steps, SPAN)[-1])
        if n == 0:
            return
        self._take(steps, data, n, final)
        if final:
            self.last, self._queue, self._queued = (int(steps[-1]), data[-1].copy()), [], 0
        else:
            self._queue, self._queued_from, self._queued = [data[n:].copy()], int(steps[n]), steps.size - n

    def _values(self, steps: np.ndarray, data: np.ndarray) -> np.ndarray:
        """Every column and derived signal per row (a signal across rows where the next row is there)."""
        plotted = data[:, self.plotted]
        if not self.signals:
            return plotted
        r = Results(time=steps.astype(float), columns=self.columns, data=data, complete=True, wall_time=0.0,
                    steps=int(steps.size))
        next_row = np.diff(steps) == 1
        return np.column_stack([plotted] + [compute(r, next_row) for _, compute, _ in self.signals])

    def _select(self, steps: np.ndarray, values: np.ndarray,
                changing: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(kept, rows whose next row is needed): blocks of :attr:`every` steps, and blocks of
        :attr:`fine` steps where the run changes."""
        kept, nexts = _extreme_rows(steps, values, self.every, self.across)
        where = np.flatnonzero(changing)
        if self.fine == 1 or where.size == 0:
            kept[where] = True
            return kept, np.r_[nexts, where]
        fine, fine_nexts = _extreme_rows(steps[where], values[where], self.fine, self.across)
        kept[where[fine]] = True
        return kept, np.r_[nexts, where[fine_nexts]]

    def _take(self, steps: np.ndarray, data: np.ndarray, n: int, final: bool) -> None:
        """Keep what the figures need of the first ``n`` rows ``steps`` (the rows after them give
        the next row of the last)."""
        values = self._values(steps[:n + 1], data[:n + 1])[:n]
        changing = self._changes.rows(steps[:n], values)
        if self.every == 1:
            kept, nexts = np.ones(n, dtype=bool), np.empty(0, dtype=int)
        else:
            kept, nexts = self._select(steps[:n], values, changing)
        kept[0] |= self._keep_next
        self._keep_next = bool((nexts + 1 >= n).any()) and not final
        kept[np.unique(nexts[nexts + 1 < n]) + 1] = True
        self._append(steps[:n][kept], data[:n][kept], changing[kept])

    def _append(self, steps: np.ndarray, data: np.ndarray, changing: np.ndarray) -> None:
        if self.rows is None:
            # untouched pages cost nothing: a short run never pays for the whole capacity
            self.rows = np.empty((self.capacity, data.shape[1]))
            self.steps = np.empty(self.capacity, dtype=np.int64)
            self.changing = np.empty(self.capacity, dtype=bool)
        if self.count + steps.size > self.capacity:
            steps, data, changing = self._shrink(np.r_[self.steps[:self.count], steps],
                                                 np.vstack([self.rows[:self.count], data]),
                                                 np.r_[self.changing[:self.count], changing])
            self.count = 0
        self.steps[self.count:self.count + steps.size] = steps
        self.rows[self.count:self.count + steps.size] = data
        self.changing[self.count:self.count + steps.size] = changing
        self.count += steps.size

    def _shrink(self, steps: np.ndarray, data: np.ndarray,
                changing: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The rows that fit with room to spare, doubling the blocks (see the module's docstring)."""
        while True:
            if self.every > 1:       # a block across two windows has more rows than it needs
                steps, data, changing = self._compact(steps, data, changing)
            size, steady = steps.size, int(steps.size - changing.sum())
            if size <= self.capacity // 2:
                return steps, data, changing
            if self.every == 1 or (steady > self.capacity // 16 and self.every < steps[-1]):
                self.every *= 2
            elif size <= self.capacity - self.capacity // 16:
                return steps, data, changing
            else:                    # at m = k both double: the blocks of k steps alone, as they fit
                self.fine *= 2
                self.every = max(self.every, self.fine)

    def _compact(self, steps: np.ndarray, data: np.ndarray,
                 changing: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The rows of ``steps`` that the blocks need (an extreme's next row with it)."""
        kept, nexts = self._select(steps, self._values(steps, data), changing)
        nexts = nexts[nexts + 1 < steps.size]
        kept[nexts[steps[nexts + 1] == steps[nexts] + 1] + 1] = True
        return steps[kept], data[kept], changing[kept]

    def kept(self) -> tuple[np.ndarray, np.ndarray]:
        """(row numbers, rows) kept, in order, the run's last row among them once closed."""
        steps = self.steps[:self.count]
        rows = self.rows[:self.count] if self.rows is not None else np.empty((0, len(self.columns)))
        if self.last is not None and (steps.size == 0 or steps[-1] != self.last[0]):
            steps, rows = np.r_[steps, self.last[0]], np.vstack([rows, self.last[1][None, :]])
        return steps, rows
