"""The transitions of a run (the moves and the dwell after each), followed in one pass over its rows.

Sample alignment (see ``master``): row k+1 holds the planner's and controller's sample-k
outputs and the plant's state at t_k+1.

A transition comes from the planner's zones (``planner.zone``, ``planner.transition``) when they
are recorded, else from the reference velocity (``source`` ``"motion"``, :func:`find_transitions`).
:class:`TransitionStream` reads the rows in windows of any size and keeps, of each transition,
its extent, its zones' first and last samples and the few rows its per-transition metrics read
(the rows after the end of its decelerating zone, its dwell and its constant zone, and the first
row of its decelerating zone).  What it keeps grows with the number of transitions, never with
the number of steps; :class:`~orchestration.analysis.stream.MetricStream` builds on it.
"""
from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any, Optional

import numpy as np
import numpy.typing as npt

from orchestration.analysis.accumulator import known
from orchestration.analysis.columns import CAPTURED, VELOCITY_REF, ZONE_ACCEL, ZONE_CONST, ZONE_DECEL, ZONE_REST, ZONES
from orchestration.cosim.results import Results

__all__ = ["V_REST", "Transition", "Record", "Chunk", "TransitionStream", "find_transitions", "step_size",
           "feed_results"]

#: |v_ref| at or below this counts as rest when the transitions are found from the motion [m/s]
V_REST = 1e-9

#: the zones whose rows after their last sample the per-transition metrics read
_ZONE_ORDER = (ZONE_ACCEL, ZONE_CONST, ZONE_DECEL, ZONE_REST)
_ENDS_READ = (ZONE_CONST, ZONE_DECEL, ZONE_REST)
#: rows per window when a whole record is fed through a stream
_BATCH = 1 << 16


@dataclass(frozen=True)
class Transition:
    """One transition and the dwell after it, as sample indices k (plant row k is at t_k).

    ``end`` is the first sample at the goal (after the decelerating zone, or the first sample at
    rest) and the plant row of the end-of-transition error; None if the run stopped before.
    ``dwell`` is (first, last) sample of the rest after it, None if there is none.  ``zones``
    maps the planner's zones to their (first, last) samples; it is empty for transitions found
    from the motion."""

    index: int
    first: int
    last: int
    end: Optional[int]
    dwell: Optional[tuple[int, int]]
    zones: dict


class Record:
    """Which columns a record has, and where its transitions come from."""

    def __init__(self, columns: Iterable[str]):
        self.columns = list(columns)
        self._set = set(self.columns)
        if all(c in self._set for c in ZONES):
            self.source: Optional[str] = "zones"
        elif all(c in self._set for c in VELOCITY_REF.values()):
            self.source = "motion"
        else:
            self.source = None

    def has(self, column: str) -> bool:
        return column in self._set


class Chunk:
    """Samples ``k0 <= k < k1`` of the stream and the rows they read.

    ``prev(c)``: column ``c`` in row k of every sample; ``row(c)``: in row k+1; ``rows(c)``:
    every row once (row k+1 of each sample, and row 0 with sample 0).  ``moving``: per sample,
    is a transition moving (None without transitions).  ``blocks``: the runs of samples of one
    transition, ``(index or None, i0, i1, continues)`` over ``[i0, i1)`` of the chunk, where
    ``continues`` says that the run began in an earlier chunk."""

    def __init__(self, block: np.ndarray, first_row: int, index: dict[str, int], k0: int, k1: int,
                 moving: Optional[np.ndarray], blocks: list[tuple]):
        self._block, self._first, self._index = block, first_row, index
        self.k0, self.k1 = k0, k1
        self.moving = moving
        self.blocks = blocks

    def prev(self, column: str) -> np.ndarray:
        return self._block[self.k0 - self._first:self.k1 - self._first, self._index[column]]

    def row(self, column: str) -> np.ndarray:
        return self._block[self.k0 + 1 - self._first:self.k1 + 1 - self._first, self._index[column]]

    def rows(self, column: str) -> np.ndarray:
        start = self.k0 if self.k0 == 0 else self.k0 + 1
        return self._block[start - self._first:self.k1 + 1 - self._first, self._index[column]]


class _Kept:
    """What the stream keeps of one transition."""

    __slots__ = ("index", "first", "last", "zones", "rows")

    def __init__(self, index: int, first: int):
        self.index, self.first, self.last = index, first, first
        self.zones: dict[int, list[int]] = {}          # zone -> [first, last] sample
        self.rows: dict[object, dict[int, np.ndarray]] = {}   # what -> {row: values of CAPTURED}


def _span(first_last: list[int]) -> tuple[int, int]:
    """A zone's ``[first, last]`` sample as a tuple."""
    first, last = first_last
    return first, last


class TransitionStream:
    """The transitions of a run, followed from its rows as they come, in windows.

    ``feed(first_row, data, time)`` takes consecutive rows (``data[:, j]`` is ``columns[j]``,
    ``time`` their times), ``close()`` ends the stream and ``transitions()`` gives them.
    ``read`` names further columns the windows keep (for a subclass's :meth:`_read`), and
    ``capture`` makes it keep the rows of :data:`~orchestration.analysis.columns.CAPTURED` that
    the per-transition metrics read (:meth:`kept_value`).
    """

    def __init__(self, columns: Iterable[str], step_size: float = 0.01, v_rest: float = V_REST,
                 read: Sequence[str] = (), capture: bool = False):
        record = Record(columns)
        self.columns = record.columns
        self.source = record.source
        self.h, self.v_rest = float(step_size), v_rest
        labels: list[str] = []
        if self.source == "zones":
            labels += ZONES
        elif self.source == "motion":
            labels += VELOCITY_REF.values()
        self.captured = [c for c in CAPTURED if record.has(c)] if capture and self.source else []
        self.read = list(dict.fromkeys(labels + list(read) + self.captured))
        self.index = {c: i for i, c in enumerate(self.read)}
        self.positions = [self.columns.index(c) for c in self.read]
        self.captured_at = {c: i for i, c in enumerate(self.captured)}
        self._captured_idx = [self.index[c] for c in self.captured]
        # stream state
        self.rows_seen = 0
        self.next_sample = 0           # the first sample not yet handed over
        self.tail: Optional[np.ndarray] = None        # the last two rows (the read columns)
        self.t_first: Optional[float] = None
        self.t_last: Optional[float] = None
        self.closed = False
        # transitions
        self.kept: dict[int, _Kept] = {}
        # [transition or None, zone, first sample] of the current run
        self.open_run: Optional[list[Any]] = None
        self.motion_count = 0          # transitions found from the motion so far

    # -- input ----------------------------------------------------------------------------------
    def feed(self, first_row: int, data: np.ndarray, time: npt.ArrayLike) -> None:
        """Rows ``first_row``, ``first_row + 1``, ... (they must follow the rows fed before)."""
        if self.closed:
            raise ValueError("the stream is closed")
        if first_row != self.rows_seen:
            raise ValueError(f"rows must come in order: expected row {self.rows_seen}, got {first_row}")
        m = data.shape[0]
        if not m:
            return
        time = np.asarray(time, dtype=float)
        if self.rows_seen == 0:
            self.t_first = time[0]
        self.t_last = time[-1]
        new = np.asarray(data[:, self.positions], dtype=float)
        block = new if self.tail is None else np.concatenate([self.tail, new])
        first = self.rows_seen - (0 if self.tail is None else self.tail.shape[0])
        self.rows_seen += m
        # sample k is complete once row k+2 is in: its look-ahead (the next sample's zone or
        # velocity, the reference after the end of a zone) is known
        upto = self.rows_seen - 2
        if upto > self.next_sample:
            self._samples(block, first, self.next_sample, upto, final=False)
            self.next_sample = upto
        self.tail = block[-2:].copy()

    def close(self) -> None:
        """No more rows: hand the last samples over."""
        if self.closed:
            return
        self.closed = True
        n = self.rows_seen - 1
        if n >= 1 and self.next_sample < n:
            tail = known(self.tail)
            first = self.rows_seen - tail.shape[0]
            self._samples(tail, first, self.next_sample, n, final=True)
            self.next_sample = n

    def _read(self, chunk: Chunk) -> None:
        """What a subclass does with each window of samples (nothing here)."""

    # -- output ---------------------------------------------------------------------------------
    def transitions(self) -> list[Transition]:
        """The transitions seen so far (complete once the stream is closed)."""
        n = self.rows_seen - 1
        out = []
        for index in sorted(self.kept):
            k = self.kept[index]
            if self.source == "zones":
                seg = {z: _span(k.zones[z]) for z in _ZONE_ORDER if z in k.zones}
                end = seg[ZONE_DECEL][1] + 1 if ZONE_DECEL in seg else None
                out.append(Transition(index, k.first, k.last, end, seg.get(ZONE_REST), seg))
            else:                                      # "decelerating" marks the moving samples here
                moving, rest = k.zones.get(ZONE_DECEL), k.zones.get(ZONE_REST)
                end = moving[1] + 1 if moving is not None and moving[1] + 1 < n else None
                out.append(Transition(index, k.first, k.last, end, _span(rest) if rest else None, {}))
        return out

    def kept_value(self, index: int, column: str, row: int) -> Any:
        """The value of ``column`` in ``row``, one of the rows kept for transition ``index``."""
        for rows in self.kept[index].rows.values():
            if row in rows:
                return rows[row][self.captured_at[column]]
        raise KeyError(f"row {row} of transition {index} was not kept")

    def last_value(self, column: str) -> Any:
        """The value of ``column`` in the last row fed."""
        return known(self.tail)[-1, self.index[column]]

    # -- the samples ----------------------------------------------------------------------------
    def _samples(self, block: np.ndarray, first: int, k0: int, k1: int, final: bool) -> None:
        """Samples k0 <= k < k1; ``block`` holds rows ``first`` .. (k1 + 1, and k1 + 2 unless final)."""
        moving, blocks = None, []
        labels = self._labels(block, first, k0, k1, final)
        if labels is not None:
            transition, zone, moving = labels
            blocks = self._follow(block, first, k0, transition, zone)
            if final and self.open_run is not None:
                self._close_run(block, first, k1 - 1)
        self._read(Chunk(block, first, self.index, k0, k1, moving, blocks))

    def _labels(self, block: np.ndarray, first: int, k0: int, k1: int,
                final: bool) -> Optional[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """(transition, zone, moving) per sample; transition 0 is none (from the motion only)."""
        if self.source == "zones":
            rows = block[k0 + 1 - first:k1 + 1 - first]
            zone = rows[:, self.index[ZONES[0]]].astype(int)
            transition = rows[:, self.index[ZONES[1]]].astype(int)
            return transition, zone, zone != ZONE_REST
        if self.source == "motion":
            return self._motion_labels(block, first, k0, k1, final)
        return None

    def _motion_labels(self, block: np.ndarray, first: int, k0: int, k1: int,
                       final: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(transition, zone, moving) per sample from the reference velocity."""
        upto = k1 + 1 if final else k1 + 2                 # the look-ahead sample k1, unless final
        v = block[k0 + 1 - first:upto - first][:, [self.index[c] for c in VELOCITY_REF.values()]]
        fast = np.any(np.abs(v) > self.v_rest, axis=1)
        if final:
            fast = np.r_[fast, False]                       # no sample after the last
        now, after = fast[:-1], fast[1:]
        moving = now | after                                # a transition starts one sample early
        start = after & ~now
        if k0 == 0:
            start[0] |= now[0]
        transition = self.motion_count + np.cumsum(start)
        if transition.size:
            self.motion_count = int(transition[-1])
        zone = np.where(moving, ZONE_DECEL, ZONE_REST)
        return transition, zone, moving

    def _follow(self, block: np.ndarray, first: int, k0: int, transition: np.ndarray,
                zone: np.ndarray) -> list[tuple]:
        """Follow the runs of (transition, zone) of these samples; returns the chunk's blocks."""
        if not transition.size:
            return []
        change = np.flatnonzero((transition[1:] != transition[:-1]) | (zone[1:] != zone[:-1])) + 1
        starts = np.r_[0, change].tolist()
        stops = np.r_[change, transition.size].tolist()
        none = 0 if self.source == "motion" else None
        before = self.open_run[0] if self.open_run is not None else ()
        blocks: list[list] = []
        for i0, i1, t, z in zip(starts, stops, transition[starts].tolist(), zone[starts].tolist()):
            t = None if t == none else t
            s, e = k0 + i0, k0 + i1 - 1
            run = self.open_run
            if i0 == 0 and run is not None and run[0] == t and run[1] == z:
                self._extend(t, z, e)
            else:
                if run is not None:
                    self._close_run(block, first, s - 1)
                self._start_run(block, first, t, z, s, e)
            if blocks and blocks[-1][0] == t:
                blocks[-1][2] = i1
            else:
                blocks.append([t, i0, i1, i0 == 0 and before == t])
        return [tuple(b) for b in blocks]

    def _start_run(self, block: np.ndarray, first: int, t: Optional[int], z: int, s: int, e: int) -> None:
        self.open_run = [t, z, s]
        if t is None:
            return
        kept = self.kept.get(t)
        if kept is None:
            kept = self.kept[t] = _Kept(t, s)
        kept.last = e
        if z not in _ZONE_ORDER:
            return
        if z in kept.zones:
            kept.zones[z][1] = e
            return
        kept.zones[z] = [s, e]
        if z == ZONE_DECEL and self.source == "zones" and self.captured:
            kept.rows["decelerating zone starts"] = {s + 1: self._row(block, first, s + 1)}

    def _extend(self, t: Optional[int], z: int, e: int) -> None:
        if t is None:
            return
        kept = self.kept[t]
        kept.last = e
        if z in kept.zones:
            kept.zones[z][1] = e

    def _close_run(self, block: np.ndarray, first: int, e: int) -> None:
        """The current run ended at sample e: keep the rows after it that the metrics read."""
        t, z, _ = known(self.open_run)
        self.open_run = None
        if t is None or not self.captured or z not in _ENDS_READ:
            return
        rows = {e + 1: self._row(block, first, e + 1)}
        if e + 2 - first < block.shape[0]:
            rows[e + 2] = self._row(block, first, e + 2)
        self.kept[t].rows[z] = rows

    def _row(self, block: np.ndarray, first: int, row: int) -> np.ndarray:
        return block[row - first, self._captured_idx].copy()


def step_size(results: Results) -> float:
    """The communication step of a run's results [s] (0.01 when its meta does not say)."""
    return float(results.meta.get("step_size", 0.01))


def feed_results(stream: TransitionStream, results: Results) -> None:
    """Feed a whole record through ``stream``, in windows of :data:`_BATCH` rows."""
    rows = results.data.shape[0]
    for first in range(0, rows, _BATCH):
        stream.feed(first, results.data[first:first + _BATCH], results.time[first:first + _BATCH])


def find_transitions(results: Results, v_rest: float = V_REST) -> tuple[list[Transition], Optional[str]]:
    """The transitions of a run and where they come from: ``(list of Transition, source)``.

    ``source`` is ``"zones"`` (from ``planner.zone`` and ``planner.transition``), ``"motion"``
    (from the reference velocity, when those are missing) or None (neither is recorded: the list
    is empty).  From the zones, a transition is every sample carrying its number, in the order
    of the numbers, and a zone's (first, last) are its first and last sample in the transition.
    From the motion, the reference moves while any of |v_x_ref|, |v_y_ref|, |v_l_ref|
    exceeds ``v_rest``.  A transition is a moving stretch, beginning one sample before its
    velocity leaves zero (the sample whose acceleration starts it, as the planner's accelerating
    zone does); it ends at its first sample at rest, and the rest until the next transition is
    its dwell.  There are no accelerating, constant and decelerating zones then.
    """
    stream = TransitionStream(results.columns, step_size(results), v_rest=v_rest)
    if stream.source is None:
        return [], None
    feed_results(stream, results)
    stream.close()
    return stream.transitions(), stream.source
