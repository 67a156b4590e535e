"""Figures of merit of a closed-loop run, comparable with the paper's section 6.

Sample alignment (see ``master``): row k+1 holds the planner's and controller's sample-k
outputs and the plant's state at t_k+1.  So the tracking error of sample k is the
reference of row k+1 against the plant of row k, and the swing observer's prediction for
t_k+1 (row k+1) is compared with the plant's angle of the same row.

**Graceful degradation.**  A third-party FMU needs to declare only the contract's required
signals, so any other column may be missing from the results.  Every metric of
:data:`METRICS` declares the columns it reads (named through :mod:`cranefmi.contract`) and is
computed only when they are all there; otherwise it is left out and listed in the
``omitted`` entry of :func:`compute`'s dict as ``{"metric": name, "missing": [columns]}``.
Two kinds of stand-in replace a metric whose signals are missing:

* **transitions from the motion** (``transitions_from_motion``): without ``planner.zone`` and
  ``planner.transition`` the transitions are found from the reference velocity (see
  :func:`find_transitions`).  Zone-based metrics (re-planning, swing at the end of the
  constant-velocity zone) need the real zones and are left out.
* **encoder instead of the true state** (``*_meas``): without the plant's true position or
  swing angle, swing, tracking and positioning are computed from the encoder readings
  ``plant.*_meas`` under names carrying ``_meas`` before the unit (``peak_swing_meas_deg``,
  ``max_end_of_transition_error_meas_mm``, ...).  They are not the same quantities: the
  encoder counts whole pulses (one count is 2 pi R / ppr) and the feedback drives the
  *measured* error to zero, so a ``_meas`` error reads smaller than the true one.  A
  metric that needs the true swing rate (observer rate error, swing amplitude) has no
  stand-in.

A replaced metric is still listed in ``omitted``, with ``"replaced_by": <stand-in>``.  For a
system that records every signal (ours) nothing changes: the same keys, values and order, and
an empty ``omitted`` list.

**One pass over the rows, in any number of windows.**  Every metric is an accumulator that
reads the rows in order (:class:`MetricStream`), so a run of any length is measured at full
rate in bounded memory, while it runs (``orchestration.store.recorder``).  :func:`compute` feeds a
whole record through the same accumulators, so streamed and batch metrics are the same numbers
whatever the windows:

* maxima are running maxima (NaN propagates as in numpy);
* an RMS is the square root of the mean of the squares, the mean being the correctly rounded
  quotient of their *exact* sum (:class:`ExactSum`), which does not depend on how the rows
  are grouped;
* the transitions are followed as their samples arrive; of each transition the stream keeps
  its extent, its zones' first and last samples, the few rows its per-transition metrics read
  (the rows after the end of its decelerating zone, its dwell and its constant zone, and the
  first row of its decelerating zone) and its peak swing, and computes the per-transition
  values from them at the end.  What it keeps grows with the number of transitions (like the
  ``transitions`` list of the result), never with the number of steps.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import partial
from typing import Any, Callable, Iterable, Optional, TypeVar

import numpy as np
import numpy.typing as npt

from cranefmi import contract
from orchestration.cosim.master import Results

ZONE_REST, ZONE_ACCEL, ZONE_CONST, ZONE_DECEL = 0, 1, 2, 3
AXES = ("x", "y", "l")
SWING_AXES = ("x", "y")

#: |v_ref| at or below this counts as rest when the transitions are found from the motion [m/s]
V_REST = 1e-9


def _columns(template: str, axes=AXES) -> dict[str, str]:
    """{axis: results column} of the contract signals ``template.format(axis)``."""
    return {a: contract.column(template.format(a)) for a in axes}


# -- the signals, as results columns ---------------------------------------------------------------
POSITION = _columns("{}")                               # plant.x, plant.y, plant.l: true state
POSITION_MEAS = _columns("{}_meas")                     # plant.x_meas, ...: encoder readings
REFERENCE = _columns("{}_ref")                          # planner.x_ref, ...
VELOCITY_REF = _columns("v_{}_ref")                     # planner.v_x_ref, ...
VOLTAGE = _columns("u_{}")                              # controller.u_x, ...
THETA = _columns("theta_{}", SWING_AXES)                # plant.theta_x, plant.theta_y: true
OMEGA = _columns("omega_{}", SWING_AXES)                # plant.omega_x, plant.omega_y: true
THETA_MEAS = _columns("theta_{}_meas", SWING_AXES)      # plant.theta_x_meas, ...: encoder
THETA_EST = _columns("theta_{}_est", SWING_AXES)        # controller.theta_x_est, ...
OMEGA_EST = _columns("omega_{}_est", SWING_AXES)        # controller.omega_x_est, ...
ROPE = contract.column("l")                             # plant.l: the rope's length
LOAD = _columns("load_{}", ("x", "y", "z"))             # plant.load_x, ...: the load's centre of mass
ZONES = (contract.column("zone"), contract.column("transition"))
T_B_REPLAN = contract.column("t_b_replan")
REPLAN_BRANCH = contract.column("replan_branch")
REPLAN_COUNT = contract.column("replan_count")


def _v(*groups) -> tuple[str, ...]:
    """The columns of some {axis: column} groups, in order."""
    return tuple(c for g in groups for c in (g.values() if isinstance(g, dict) else g))


#: the columns whose values the per-transition metrics read at a transition's particular rows
_CAPTURED = tuple(dict.fromkeys(_v(REFERENCE, POSITION, POSITION_MEAS, THETA, OMEGA, LOAD)
                                + (ROPE, T_B_REPLAN, REPLAN_BRANCH)))
#: what the pendulum length is computed from when all of it is recorded (see pendulum_length)
_PENDULUM = (POSITION["x"], POSITION["y"], *LOAD.values())


def pendulum_length(x: npt.ArrayLike, y: npt.ArrayLike, l: npt.ArrayLike, load_x: Optional[npt.ArrayLike] = None,
                    load_y: Optional[npt.ArrayLike] = None, load_z: Optional[npt.ArrayLike] = None) -> Any:
    r"""The pendulum's length :math:`L` [m]: from the trolley to the load's centre of mass.

    With the load's position recorded, :math:`L = \sqrt{(p_x - x)^2 + (p_y - y)^2 + p_z^2}`
    (the trolley at :math:`z = 0`), which is ``l + l_hook`` for our plant and whatever geometry
    a stranger's plant has; without it the rope's length ``l``.  Scalars or arrays.
    """
    if load_x is None or load_y is None or load_z is None:
        return l
    dx, dy = np.subtract(load_x, x), np.subtract(load_y, y)
    return np.sqrt(dx * dx + dy * dy + np.square(load_z))


def pendulum_lengths(results: Results, rope: Optional[np.ndarray] = None) -> np.ndarray:
    """:func:`pendulum_length` of every row of ``results`` [m].

    From the load's position where it is recorded with the trolley's, else ``rope`` (default the
    column ``plant.l``).
    """
    rope = results[ROPE] if rope is None else rope
    if all(results.has(c) for c in _PENDULUM):
        x, y, load_x, load_y, load_z = (results[c] for c in _PENDULUM)
        return pendulum_length(x, y, rope, load_x, load_y, load_z)
    return rope


#: the zones whose rows after their last sample the per-transition metrics read
_ZONE_ORDER = (ZONE_ACCEL, ZONE_CONST, ZONE_DECEL, ZONE_REST)
_ENDS_READ = (ZONE_CONST, ZONE_DECEL, ZONE_REST)


# -- exact sums ------------------------------------------------------------------------------------
class ExactSum:
    """The exact sum of a stream of float64 values; :meth:`mean` rounds once.

    A finite double is ``M * 2**(e - 53)`` with an integer mantissa ``|M| < 2**53`` (``frexp``),
    and ``e - 53 >= -1126``; the sum is kept as one Python integer in units of ``2**-1126``.  It
    is exact, so it does not depend on the order of the values nor on how they are split into
    windows.  Non-finite values are summed apart (an inf or a NaN makes the mean inf or NaN, as
    numpy's would be)."""

    _UNIT = 1126
    _CHUNK = 1 << 24          # per bincount: 2**24 values of |hi| <= 2**27 stay exact in a double

    def __init__(self):
        self.total = 0
        self.special = 0.0

    def add(self, values: npt.ArrayLike) -> None:
        v = np.asarray(values, dtype=float).ravel()
        if not v.size:
            return
        finite = np.isfinite(v)
        if not finite.all():
            with np.errstate(invalid="ignore"):
                self.special = float(self.special + np.sum(v[~finite]))
            v = v[finite]
        for i in range(0, v.size, self._CHUNK):
            self._add(v[i:i + self._CHUNK])

    def _add(self, v: np.ndarray) -> None:
        if not v.size:
            return
        fraction, exponent = np.frexp(v)
        mantissa = np.ldexp(fraction, 53).astype(np.int64)           # exact: |M| < 2**53
        hi, lo = mantissa >> 26, mantissa & ((1 << 26) - 1)           # M = hi * 2**26 + lo
        exponents, which = np.unique(exponent, return_inverse=True)
        which = which.ravel()
        his = np.bincount(which, weights=hi, minlength=exponents.size)
        los = np.bincount(which, weights=lo, minlength=exponents.size)
        total = self.total
        for e, h, low in zip(exponents.tolist(), his.tolist(), los.tolist()):
            total += ((int(h) << 26) + int(low)) << (e - 53 + self._UNIT)
        self.total = total

    def mean(self, count: int) -> float:
        """The sum divided by ``count``, correctly rounded."""
        if self.special != 0.0 or math.isnan(self.special):
            return self.special / count
        try:
            return self.total / (int(count) << self._UNIT)
        except OverflowError:
            return math.copysign(math.inf, self.total)


# -- transitions -----------------------------------------------------------------------------------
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
    stream = MetricStream(results.columns, _step(results), v_rest=v_rest, metrics=False)
    if stream.source is None:
        return [], None
    _feed(stream, results)
    stream.close()
    return stream.transitions(), stream.source


def _step(results: Results) -> float:
    return float(results.meta.get("step_size", 0.01))


#: rows per window when a whole record is fed through the stream
_BATCH = 1 << 16


def _feed(stream: "MetricStream", results: Results) -> None:
    rows = results.data.shape[0]
    for first in range(0, rows, _BATCH):
        stream.feed(first, results.data[first:first + _BATCH], results.time[first:first + _BATCH])


# -- the metrics as data ---------------------------------------------------------------------------
class _Accumulator:
    """One metric's state: ``rows`` reads each window of samples, ``finish`` writes the values.

    ``finish`` may be called more than once (it must not change the state)."""

    def rows(self, chunk: "_Chunk") -> None:
        pass

    def finish(self, run: "_Run", out: dict) -> None:
        raise NotImplementedError


@dataclass(frozen=True)
class Metric:
    """One metric: its name (as in ``omitted``), the columns it needs, what it computes.

    ``accumulator()`` makes the object that reads the rows and writes the metric's keys.
    ``transitions`` is None (not needed), ``"any"`` (from the zones or from the motion) or
    ``"zones"`` (only the planner's zones will do).  ``replaces`` names the metric it stands in
    for: it is computed only when that one was left out."""

    name: str
    needs: tuple[str, ...]
    accumulator: Callable[[], _Accumulator]
    transitions: Optional[str] = None
    replaces: Optional[str] = None
    description: str = ""


class _Chunk:
    """Samples ``k0 <= k < k1`` of the stream and the rows they read.

    ``prev(c)``: column ``c`` in row k of every sample; ``row(c)``: in row k+1; ``rows(c)``:
    every row once (row k+1 of each sample, and row 0 with sample 0).  ``moving``: per sample,
    is a transition moving (None without transitions).  ``blocks``: the runs of samples of one
    transition, ``(index or None, i0, i1, continues)`` over ``[i0, i1)`` of the chunk, where
    ``continues`` says that the run began in an earlier chunk."""

    def __init__(self, block, first_row, index, k0, k1, moving, blocks):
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


class _Run:
    """What the accumulators' ``finish`` share: the run's facts, the step, the transitions."""

    def __init__(self, stream: "MetricStream", results: Results):
        self.stream, self.results = stream, results
        self.g, self.h = stream.g, stream.h
        self.n = stream.rows_seen - 1                          # samples 0..n-1
        self.transitions = stream.transitions()
        self.items: list[dict] = []                            # metrics["transitions"]

    def at(self, transition: Transition, column: str, row: int):
        """The value of ``column`` in ``row``, one of the rows kept for ``transition``."""
        return self.stream._kept(transition.index, column, row)

    def last(self, column: str):
        """The value of ``column`` in the last row."""
        return self.stream._last(column)


def _meas(key: str, measured: bool) -> str:
    """``end_error_mm`` -> ``end_error_meas_mm`` for a metric from the encoder readings."""
    if not measured:
        return key
    stem, _, unit = key.rpartition("_")
    return f"{stem}_meas_{unit}"


def _running_max(old: Optional[float], chunk_values: np.ndarray) -> Optional[float]:
    """``max(old, max(chunk_values))``, NaN propagating as numpy's max does (old None: none yet)."""
    if not chunk_values.size:
        return old
    new = chunk_values.max()
    return new if old is None else np.maximum(old, new)


_T = TypeVar("_T")


def _known(value: Optional[_T]) -> _T:
    """``value``, set once the stream has read a sample (a running maximum, the first time, the
    last rows): the metrics need one, so the ValueError is for a caller that skipped the checks."""
    if value is None:
        raise ValueError("no sample has been read")
    return value


class _RunFacts(_Accumulator):
    def finish(self, run: _Run, out: dict):
        r, stream = run.results, run.stream
        out["simulated_time_s"] = float(_known(stream.t_last) - _known(stream.t_first))
        out["steps"] = int(r.steps)
        out["complete"] = bool(r.complete)


class _PeakSwing(_Accumulator):
    def __init__(self, theta, measured=False):
        self.theta, self.measured = theta, measured
        self.peak: dict[str, Optional[float]] = {a: None for a in SWING_AXES}

    def rows(self, chunk: _Chunk):
        for a in SWING_AXES:
            self.peak[a] = _running_max(self.peak[a], np.abs(chunk.rows(self.theta[a])))

    def finish(self, run: _Run, out: dict):
        both = np.maximum(_known(self.peak["x"]), _known(self.peak["y"]))
        out[_meas("peak_swing_deg", self.measured)] = float(np.degrees(both))
        for a in SWING_AXES:
            out[_meas(f"peak_swing_{a}_deg", self.measured)] = float(np.degrees(_known(self.peak[a])))


def _tracking_error(chunk: _Chunk, position: dict[str, str], a: str) -> np.ndarray:
    """d_ref(k) - d(t_k) on axis ``a``."""
    return chunk.row(REFERENCE[a]) - chunk.prev(position[a])


class _Tracking(_Accumulator):
    def __init__(self, position, measured=False):
        self.position, self.measured = position, measured
        self.squares = {a: ExactSum() for a in AXES}
        self.count = 0

    def rows(self, chunk: _Chunk):
        for a in AXES:
            self.squares[a].add(_tracking_error(chunk, self.position, a) ** 2)
        self.count += chunk.k1 - chunk.k0

    def finish(self, run: _Run, out: dict):
        out[_meas("rms_tracking_error_mm", self.measured)] = {
            a: float(1e3 * math.sqrt(self.squares[a].mean(self.count))) for a in AXES}


class _TrackingMoving(_Accumulator):
    def __init__(self, position, measured=False):
        self.position, self.measured = position, measured
        self.squares = {a: ExactSum() for a in AXES}
        self.largest: dict[str, Optional[float]] = {a: None for a in AXES}
        self.count = 0

    def rows(self, chunk: _Chunk):
        moving = chunk.moving
        for a in AXES:
            err = _tracking_error(chunk, self.position, a)[moving]
            self.squares[a].add(err ** 2)
            self.largest[a] = _running_max(self.largest[a], np.abs(err))
        self.count += int(np.count_nonzero(moving))

    def finish(self, run: _Run, out: dict):
        moved = self.count > 0
        out[_meas("rms_tracking_error_moving_mm", self.measured)] = {
            a: float(1e3 * math.sqrt(self.squares[a].mean(self.count))) if moved else 0.0 for a in AXES}
        out[_meas("max_tracking_error_moving_mm", self.measured)] = {
            a: float(1e3 * _known(self.largest[a])) if moved else 0.0 for a in AXES}


class _Voltages(_Accumulator):
    def __init__(self):
        self.largest: dict[str, Optional[float]] = {a: None for a in AXES}

    def rows(self, chunk: _Chunk):
        for a in AXES:
            self.largest[a] = _running_max(self.largest[a], np.abs(chunk.row(VOLTAGE[a])))

    def finish(self, run: _Run, out: dict):
        out["max_abs_u_V"] = {a: float(_known(self.largest[a])) for a in AXES}


class _Observer(_Accumulator):
    """max over X, Y of |prediction for t_k+1 - signal at t_k+1|, in degrees (or deg/s)."""

    def __init__(self, key, estimate, truth):
        self.key, self.estimate, self.truth = key, estimate, truth
        self.largest: dict[str, Optional[float]] = {a: None for a in SWING_AXES}

    def rows(self, chunk: _Chunk):
        for a in SWING_AXES:
            err = np.abs(chunk.row(self.estimate[a]) - chunk.row(self.truth[a]))
            self.largest[a] = _running_max(self.largest[a], err)

    def finish(self, run: _Run, out: dict):
        worst = max(_known(self.largest[a]) for a in SWING_AXES)
        out[self.key] = float(np.degrees(worst))


class _TransitionList(_Accumulator):
    def finish(self, run: _Run, out: dict):
        run.items = [{"transition": t.index, "start_s": t.first * run.h} for t in run.transitions]
        out["transitions"] = run.items


class _TransitionPeakSwing(_Accumulator):
    """Peak swing over the rows first..last+1 of every transition.

    Sample k reads rows k and k+1, so a transition's peak is the largest of its samples'
    ``max(swing(row k), swing(row k+1))``.  Should a transition number come back after others
    (never with our planner), the rows in between count as well: they are the rows of the
    blocks of samples between, whose maxima are kept."""

    def __init__(self, theta, measured=False):
        self.theta, self.measured = theta, measured
        self.peak: dict = {}
        self.blocks: list[list] = []           # [transition, max] of every block of samples, in order
        self.last_block: dict = {}             # transition -> index of its latest block

    def _swing(self, values: dict) -> np.ndarray:
        return np.maximum(np.abs(values["x"]), np.abs(values["y"]))

    def rows(self, chunk: _Chunk):
        pair = np.maximum(self._swing({a: chunk.prev(self.theta[a]) for a in SWING_AXES}),
                          self._swing({a: chunk.row(self.theta[a]) for a in SWING_AXES}))
        for index, i0, i1, continues in chunk.blocks:
            if index is None:
                continue
            block_max = pair[i0:i1].max()
            if continues:
                self.blocks[-1][1] = np.maximum(self.blocks[-1][1], block_max)
                self.peak[index] = np.maximum(self.peak[index], block_max)
                continue
            peak = block_max
            if index in self.last_block:           # back after other transitions
                peak = np.maximum(peak, self.peak[index])
                for _, between in self.blocks[self.last_block[index] + 1:]:
                    peak = np.maximum(peak, between)
            self.peak[index] = peak
            self.blocks.append([index, block_max])
            self.last_block[index] = len(self.blocks) - 1

    def finish(self, run: _Run, out: dict):
        key = _meas("peak_swing_deg", self.measured)
        for t, item in zip(run.transitions, run.items):
            item[key] = float(np.degrees(self.peak[t.index]))


class _EndError(_Accumulator):
    """Error at the first sample at the goal: the plant at t_end against the reference of sample end."""

    def __init__(self, position, measured=False):
        self.position, self.measured = position, measured

    def finish(self, run: _Run, out: dict):
        key, key_xy = _meas("end_error_mm", self.measured), _meas("end_error_xy_mm", self.measured)
        for t, item in zip(run.transitions, run.items):
            if t.end is None:
                continue
            end = t.end
            item["end_s"] = end * run.h
            item[key] = {a: float(1e3 * (run.at(t, self.position[a], end)
                                         - run.at(t, REFERENCE[a], min(end + 1, run.n)))) for a in AXES}
            item[key_xy] = math.hypot(item[key]["x"], item[key]["y"])
        ends = [item[key_xy] for item in run.items if key_xy in item]
        out[_meas("max_end_of_transition_error_mm", self.measured)] = float(max(ends)) if ends else None


class _Replanning(_Accumulator):
    def finish(self, run: _Run, out: dict):
        for t, item in zip(run.transitions, run.items):
            if ZONE_DECEL in t.zones:
                row = t.zones[ZONE_DECEL][0] + 1              # the decelerating zone's first sample
                item["t_b_replanned_s"] = float(run.at(t, T_B_REPLAN, row))
                item["replan_branch"] = int(run.at(t, REPLAN_BRANCH, row))


class _DwellError(_Accumulator):
    """Error at the end of the dwell: the plant after its last sample against the reference."""

    def __init__(self, position, measured=False):
        self.position, self.measured = position, measured

    def finish(self, run: _Run, out: dict):
        key, key_xy = _meas("dwell_end_error_mm", self.measured), _meas("dwell_end_error_xy_mm", self.measured)
        for t, item in zip(run.transitions, run.items):
            if t.dwell is None:
                continue
            end = t.dwell[1] + 1
            item["dwell_end_s"] = end * run.h
            item[key] = {a: float(1e3 * (run.at(t, self.position[a], end)
                                         - run.at(t, REFERENCE[a], min(end, run.n)))) for a in AXES}
            item[key_xy] = math.hypot(item[key]["x"], item[key]["y"])


class _SwingAmplitude(_Accumulator):
    """sqrt(theta^2 + (omega/w)^2), w = sqrt(g/L), at the end of every constant-velocity zone
    (L: :func:`pendulum_length`)."""

    def finish(self, run: _Run, out: dict):
        with_load = all(c in run.stream.captured_at for c in _PENDULUM)
        for t, item in zip(run.transitions, run.items):
            if ZONE_CONST in t.zones:
                row = t.zones[ZONE_CONST][1] + 1              # state at the end of the constant zone
                rope = run.at(t, ROPE, row)
                if with_load:
                    x, y, load_x, load_y, load_z = (run.at(t, c, row) for c in _PENDULUM)
                    rope = pendulum_length(x, y, rope, load_x, load_y, load_z)
                w = math.sqrt(run.g / float(rope))
                amp = [math.hypot(run.at(t, THETA[a], row), run.at(t, OMEGA[a], row) / w) for a in SWING_AXES]
                item["swing_amplitude_end_constant_deg"] = float(np.degrees(max(amp)))
        amps = [item["swing_amplitude_end_constant_deg"] for item in run.items
                if "swing_amplitude_end_constant_deg" in item]
        out["max_swing_amplitude_end_constant_deg"] = float(max(amps)) if amps else None


class _ReplanCount(_Accumulator):
    def finish(self, run: _Run, out: dict):
        out["replan_count"] = int(run.last(REPLAN_COUNT))


class _Cost(_Accumulator):
    def finish(self, run: _Run, out: dict):
        r = run.results
        out["wall_time_s"] = float(r.wall_time)
        startup = r.meta.get("startup_s")
        out["startup_s"] = float(startup) if startup is not None else None
        # the cost of stepping alone: loading and initializing the FMUs is paid once per run
        stepping = r.wall_time - (startup or 0.0)
        out["us_per_step"] = float(1e6 * stepping / max(1, r.steps))
        out["real_time_factor"] = float(out["simulated_time_s"] / r.wall_time) if r.wall_time > 0 else None


_REFS = _v(REFERENCE)

#: every metric, in the order of its keys in ``compute``'s dict; a stand-in follows its original
METRICS: tuple[Metric, ...] = (
    Metric("run", (), _RunFacts, description="simulated time, steps, complete"),
    Metric("peak_swing", _v(THETA), partial(_PeakSwing, THETA), description="peak |theta| overall and per axis"),
    Metric("peak_swing_meas", _v(THETA_MEAS), partial(_PeakSwing, THETA_MEAS, True), replaces="peak_swing",
           description="peak swing from the angle encoders"),
    Metric("tracking", _REFS + _v(POSITION), partial(_Tracking, POSITION), description="RMS tracking error"),
    Metric("tracking_meas", _REFS + _v(POSITION_MEAS), partial(_Tracking, POSITION_MEAS, True),
           replaces="tracking", description="RMS tracking error against the encoders"),
    Metric("tracking_moving", _REFS + _v(POSITION), partial(_TrackingMoving, POSITION), transitions="any",
           description="RMS and max tracking error while a transition moves"),
    Metric("tracking_moving_meas", _REFS + _v(POSITION_MEAS), partial(_TrackingMoving, POSITION_MEAS, True),
           transitions="any", replaces="tracking_moving",
           description="RMS and max tracking error while moving, against the encoders"),
    Metric("voltages", _v(VOLTAGE), _Voltages, description="max |u| per axis"),
    Metric("swing_observer", _v(THETA_EST, THETA),
           partial(_Observer, "max_swing_observer_error_deg", THETA_EST, THETA),
           description="swing observer angle error against the true angle"),
    Metric("swing_observer_vs_encoder", _v(THETA_EST, THETA_MEAS),
           partial(_Observer, "max_swing_observer_error_vs_encoder_deg", THETA_EST, THETA_MEAS),
           description="swing observer angle error against the encoder"),
    Metric("swing_observer_rate", _v(OMEGA_EST, OMEGA),
           partial(_Observer, "max_swing_rate_observer_error_deg_s", OMEGA_EST, OMEGA),
           description="swing observer rate error against the true rate"),
    Metric("transitions", ZONES, _TransitionList, description="the transitions, from the planner's zones"),
    Metric("transitions_from_motion", _v(VELOCITY_REF), _TransitionList, replaces="transitions",
           description="the transitions, from the reference velocity"),
    Metric("transition_peak_swing", _v(THETA), partial(_TransitionPeakSwing, THETA), transitions="any",
           description="peak swing per transition and its dwell"),
    Metric("transition_peak_swing_meas", _v(THETA_MEAS), partial(_TransitionPeakSwing, THETA_MEAS, True),
           transitions="any", replaces="transition_peak_swing",
           description="peak swing per transition from the angle encoders"),
    Metric("end_error", _REFS + _v(POSITION), partial(_EndError, POSITION), transitions="any",
           description="error at the end of every transition"),
    Metric("end_error_meas", _REFS + _v(POSITION_MEAS), partial(_EndError, POSITION_MEAS, True),
           transitions="any", replaces="end_error",
           description="error at the end of every transition, by the encoders"),
    Metric("replanning", (T_B_REPLAN, REPLAN_BRANCH), _Replanning, transitions="zones",
           description="t_b' and the Fig. 6 branch of every decelerating zone"),
    Metric("dwell_error", _REFS + _v(POSITION), partial(_DwellError, POSITION), transitions="any",
           description="error at the end of every dwell"),
    Metric("dwell_error_meas", _REFS + _v(POSITION_MEAS), partial(_DwellError, POSITION_MEAS, True),
           transitions="any", replaces="dwell_error", description="error at the end of every dwell, by the encoders"),
    Metric("swing_amplitude", _v(THETA, OMEGA) + (ROPE,), _SwingAmplitude, transitions="zones",
           description="swing amplitude at the end of every constant-velocity zone"),
    Metric("replan_count", (REPLAN_COUNT,), _ReplanCount, description="decelerating zones re-planned"),
    Metric("cost", (), _Cost, description="wall time, start-up, us per step, real-time factor"),
)


def needs(metric: Metric) -> tuple[str, ...]:
    """Every column a metric can read: its own and those of the transitions it relies on."""
    extra: tuple[str, ...]
    if metric.transitions == "zones":
        extra = ZONES
    elif metric.transitions == "any":
        extra = ZONES + _v(VELOCITY_REF)
    else:
        extra = ()
    return metric.needs + tuple(c for c in extra if c not in metric.needs)


class _Record:
    """Which columns a record has, and where its transitions come from."""

    def __init__(self, columns):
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


def _missing(metric: Metric, record: _Record) -> list[str]:
    missing = [c for c in metric.needs if not record.has(c)]
    if metric.transitions == "zones" and record.source != "zones":
        missing += [c for c in ZONES if not record.has(c) and c not in missing]
    elif metric.transitions == "any" and record.source is None:
        missing += [c for c in ZONES + _v(VELOCITY_REF) if not record.has(c) and c not in missing]
    return missing


def plan(columns: Iterable[str]) -> tuple[list[Metric], list[dict]]:
    """The metrics a record of ``columns`` gives, and the ``omitted`` list (see :func:`compute`).

    It depends on the columns alone, so it is known before the first row."""
    record = _Record(columns)
    chosen: list[Metric] = []
    omitted: list[dict] = []
    left_out: dict[str, dict] = {}
    for metric in METRICS:
        if metric.replaces is not None and metric.replaces not in left_out:
            continue                                   # the original is computed
        missing = _missing(metric, record)
        if missing:
            entry = {"metric": metric.name, "missing": missing}
            left_out[metric.name] = entry
            omitted.append(entry)
            continue
        chosen.append(metric)
        if metric.replaces is not None:
            left_out[metric.replaces]["replaced_by"] = metric.name
    return chosen, omitted


# -- the stream ------------------------------------------------------------------------------------
class _Kept:
    """What the stream keeps of one transition."""

    __slots__ = ("index", "first", "last", "zones", "rows")

    def __init__(self, index, first):
        self.index, self.first, self.last = index, first, first
        self.zones: dict[int, list[int]] = {}          # zone -> [first, last] sample
        self.rows: dict[object, dict[int, np.ndarray]] = {}   # what -> {row: values of _CAPTURED}


class MetricStream:
    """The metrics of a run, computed from its rows as they come, in windows.

    ``feed(first_row, data, time)`` takes consecutive rows (``data[:, j]`` is ``columns[j]``,
    ``time`` their times); ``metrics(results)`` ends the stream and returns the dict of
    :func:`compute`, taking the run's facts (steps, complete, wall time, start-up) from
    ``results``, whose rows it does not read.  The memory is a few rows of the columns the
    metrics read, plus a few values per transition.

    It is also a sink for ``Master.run(sink=...)`` (then the times are ``start_time + k h``).
    """

    def __init__(self, columns, step_size: float = 0.01, g: float = 9.81, v_rest: float = V_REST,
                 metrics: bool = True, start_time: float = 0.0):
        record = _Record(columns)
        self.columns = record.columns
        self.source = record.source
        self.h, self.g, self.v_rest, self.t0 = float(step_size), g, v_rest, start_time
        chosen, self.omitted = plan(self.columns) if metrics else ([], [])
        self.accumulators = [(m, m.accumulator()) for m in chosen]
        read: list[str] = []
        if self.source == "zones":
            read += ZONES
        elif self.source == "motion":
            read += _v(VELOCITY_REF)
        for m in chosen:
            read += m.needs
        self.captured = [c for c in _CAPTURED if record.has(c)] if chosen and self.source else []
        read += self.captured
        self.read = list(dict.fromkeys(read))
        self.index = {c: i for i, c in enumerate(self.read)}
        self.positions = [self.columns.index(c) for c in self.read]
        self.captured_at = {c: i for i, c in enumerate(self.captured)}
        self._captured_idx = [self.index[c] for c in self.captured]
        # stream state
        self.rows_seen = 0
        self.next_sample = 0           # the first sample not yet handed to the accumulators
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
    def __call__(self, first_row: int, columns, data):
        if list(columns) != self.columns:
            raise ValueError("the columns changed between windows")
        self.feed(first_row, data, self.t0 + self.h * np.arange(first_row, first_row + data.shape[0]))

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
            tail = _known(self.tail)
            first = self.rows_seen - tail.shape[0]
            self._samples(tail, first, self.next_sample, n, final=True)
            self.next_sample = n

    # -- output ---------------------------------------------------------------------------------
    def metrics(self, results: Results) -> dict:
        """The metrics (see :func:`compute`); ``results`` gives steps, complete, wall time, meta."""
        self.close()
        if self.rows_seen < 2:
            raise ValueError("the metrics need at least one step (two rows)")
        run = _Run(self, results)
        out: dict = {}
        for _metric, accumulator in self.accumulators:
            accumulator.finish(run, out)
        out["omitted"] = [{k: list(v) if isinstance(v, list) else v for k, v in e.items()} for e in self.omitted]
        return out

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

    def _kept(self, index: int, column: str, row: int):
        for rows in self.kept[index].rows.values():
            if row in rows:
                return rows[row][self.captured_at[column]]
        raise KeyError(f"row {row} of transition {index} was not kept")

    def _last(self, column: str):
        return _known(self.tail)[-1, self.index[column]]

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
        chunk = _Chunk(block, first, self.index, k0, k1, moving, blocks)
        for _metric, accumulator in self.accumulators:
            accumulator.rows(chunk)

    def _labels(self, block, first, k0, k1, final):
        """(transition, zone, moving) per sample; transition 0 is none (from the motion only)."""
        if self.source == "zones":
            rows = block[k0 + 1 - first:k1 + 1 - first]
            zone = rows[:, self.index[ZONES[0]]].astype(int)
            transition = rows[:, self.index[ZONES[1]]].astype(int)
            return transition, zone, zone != ZONE_REST
        if self.source == "motion":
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
        return None

    def _follow(self, block, first, k0, transition, zone) -> list:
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

    def _start_run(self, block, first, t, z, s, e):
        self.open_run = [t, z, s]
        if t is None:
            return
        kept = self.kept.get(t)
        if kept is None:
            kept = self.kept[t] = _Kept(t, s)
        kept.last = e
        if z in _ZONE_ORDER:
            if z in kept.zones:
                kept.zones[z][1] = e
            else:
                kept.zones[z] = [s, e]
                if z == ZONE_DECEL and self.source == "zones" and self.captured:
                    kept.rows["decelerating zone starts"] = {s + 1: self._row(block, first, s + 1)}

    def _extend(self, t, z, e):
        if t is None:
            return
        kept = self.kept[t]
        kept.last = e
        if z in kept.zones:
            kept.zones[z][1] = e

    def _close_run(self, block, first, e):
        """The current run ended at sample e: keep the rows after it that the metrics read."""
        t, z, _ = _known(self.open_run)
        self.open_run = None
        if t is None or not self.captured or z not in _ENDS_READ:
            return
        rows = {e + 1: self._row(block, first, e + 1)}
        if e + 2 - first < block.shape[0]:
            rows[e + 2] = self._row(block, first, e + 2)
        self.kept[t].rows[z] = rows

    def _row(self, block, first, row):
        return block[row - first, self._captured_idx].copy()


def _span(first_last: list[int]) -> tuple[int, int]:
    """A zone's ``[first, last]`` sample as a tuple."""
    first, last = first_last
    return first, last


def compute(results: Results, g: float = 9.81) -> dict:
    """Metrics of a run of the crane system: swing, positioning, tracking, voltages, observer.

    Each metric of :data:`METRICS` is computed if its columns are recorded; the ``omitted`` list
    at the end names every other one with the columns it missed (and its stand-in, if any).
    The record goes through :class:`MetricStream`, as the rows of a streamed run do."""
    stream = MetricStream(results.columns, _step(results), g)
    _feed(stream, results)
    return stream.metrics(results)


def settling(results: Results, position_mm: float = 1.0, swing_deg: float | None = None,
             g: float = 9.81) -> dict:
    """Settling after each transition (used by ``crane sweep``).

    For every transition that has a decelerating zone and a dwell after it, the settling time
    is the time from the end of the decelerating zone (its first sample at the goal, the
    sample of the end-of-transition error) until the trolley's XY position error
    ``|(x, y) - (x_ref, y_ref)|`` stays within ``position_mm`` -- and, if ``swing_deg`` is
    given, the swing amplitude ``max over X, Y of sqrt(theta^2 + (omega/w)^2)``, ``w =
    sqrt(g/L)`` (L: :func:`pendulum_length`), within ``swing_deg`` -- at every sample through the end of the dwell.  A
    transition whose last dwell sample is outside the band has not settled (None).

    Returns ``settling_time_s`` (the maximum over transitions; None if any transition did not
    settle or none has a dwell), ``per_transition`` (list of seconds or None) and
    ``residual_swing_deg``: the largest swing amplitude at the end of a dwell.  The dwell has
    no swing damping (the trolley stands still), so the residual amplitude is what the
    decelerating zone left; it is reported beside the settling time instead of inside it.

    Degraded records: without the planner's zones the transitions come from the motion (see
    :func:`find_transitions`; a transition's end is its first sample at rest).  ``missing``
    lists the columns that were needed and not recorded: without the true trolley position
    (``plant.x``, ``plant.y``) there is no settling time (None, no transitions); without the
    true swing (``plant.theta_*``, ``plant.omega_*``, ``plant.l``) there is no residual swing,
    nor a settling time if ``swing_deg`` is given.
    """
    r = results
    n = r.data.shape[0] - 1
    swing_cols = _v(THETA, OMEGA) + (ROPE,)
    position_cols = (POSITION["x"], POSITION["y"], REFERENCE["x"], REFERENCE["y"])
    transitions, source = find_transitions(r)
    missing = [c for c in position_cols + swing_cols if not r.has(c)]
    if source is None:
        missing += [c for c in ZONES + _v(VELOCITY_REF) if not r.has(c)]
    out: dict[str, Any] = {"settling_time_s": None, "per_transition": [], "residual_swing_deg": None,
                           "missing": missing}
    if n < 1 or source is None:
        return out
    h = float(r.meta.get("step_size", 0.01))
    chosen = _settling_transitions(transitions)
    amp: Optional[np.ndarray] = None
    if all(r.has(c) for c in swing_cols):
        w = np.sqrt(g / pendulum_lengths(r))
        amp = np.degrees(np.maximum(np.hypot(r[THETA["x"]], r[OMEGA["x"]] / w),
                                    np.hypot(r[THETA["y"]], r[OMEGA["y"]] / w)))
        residual = [float(amp[t.dwell[1] + 1]) for t in chosen]
        out["residual_swing_deg"] = max(residual) if residual else None
    if not all(r.has(c) for c in position_cols) or (swing_deg is not None and amp is None):
        return out
    x, y, x_ref, y_ref = r[POSITION["x"]], r[POSITION["y"]], r[REFERENCE["x"]], r[REFERENCE["y"]]
    per: list[Optional[float]] = []
    for t in chosen:
        start, end = t.end, t.dwell[1] + 1                             # plant rows
        rows = np.arange(start, end + 1)
        ref_rows = np.minimum(rows + 1, n)                              # sample k's reference is row k+1
        err_mm = 1e3 * np.hypot(x[rows] - x_ref[ref_rows], y[rows] - y_ref[ref_rows])
        ok = err_mm <= position_mm
        if swing_deg is not None and amp is not None:     # amp is known when swing_deg is given
            ok &= amp[rows] <= swing_deg
        if not ok[-1]:
            per.append(None)
            continue
        bad = np.flatnonzero(~ok)
        per.append(float((bad[-1] + 1) * h) if bad.size else 0.0)
    times = [t for t in per if t is not None]
    settled = bool(per) and len(times) == len(per)
    out["settling_time_s"] = max(times) if settled else None
    out["per_transition"] = per
    return out


def _settling_transitions(transitions: list[Transition]):
    """Transitions with an end and a dwell that does not begin before their last moving sample."""
    return [t for t in transitions if t.end is not None and t.dwell is not None and t.dwell[0] >= t.end - 1]


# -- the human summary -----------------------------------------------------------------------------
def summary_lines(metrics: dict) -> list[str]:
    """The summary of a run that ``crane run`` prints: what the metrics dict holds, in a few lines.

    For a run with every metric these are four lines; a metric that was left out drops its
    part, a stand-in from the encoders says "(encoder)", and a last line names what was left
    out (and the stand-ins used) with the missing columns."""
    m = metrics
    lines = []
    # run and cost
    head = f"{m.get('name', 'run')}:"
    facts = []
    if "steps" in m:
        facts.append(f"{m['steps']} steps")
    if "simulated_time_s" in m:
        sim = f"{m['simulated_time_s']:.2f} s simulated"
        if m.get("wall_time_s") is not None:
            sim += f" in {m['wall_time_s']:.2f} s"
        if m.get("startup_s") is not None:
            sim += f", {m['startup_s']:.2f} s of it loading the FMUs"
        facts.append(sim)
    cost = []
    if m.get("real_time_factor") is not None:
        cost.append(f"{m['real_time_factor']:.0f}x real time")
    if m.get("us_per_step") is not None:
        cost.append(f"{m['us_per_step']:.1f} us per step")
    if m.get("coupling"):
        cost.append(str(m["coupling"]))
    first = f"{head} {', '.join(facts)}" if facts else head
    lines.append(first + (f" ({', '.join(cost)})" if cost else ""))

    def axes(values: dict, fmt: str) -> str:
        return ", ".join(f"{a} {v:{fmt}}" for a, v in values.items())

    def pick(key: str):
        """(value, label) of a metric or of its encoder stand-in; (None, "") if neither."""
        if m.get(key) is not None:
            return m[key], ""
        alt = _meas(key, True)
        if m.get(alt) is not None:
            return m[alt], " (encoder)"
        return None, ""

    # swing
    parts = []
    peak, label = pick("peak_swing_deg")
    if peak is not None:
        x = m.get(_meas("peak_swing_x_deg", bool(label)))
        y = m.get(_meas("peak_swing_y_deg", bool(label)))
        each = f" (x {x:.2f}, y {y:.2f})" if x is not None and y is not None else ""
        parts.append(f"peak swing{label} {peak:.2f} deg{each}")
    if m.get("max_swing_amplitude_end_constant_deg") is not None:
        parts.append(f"swing amplitude at the end of constant zones <= "
                     f"{m['max_swing_amplitude_end_constant_deg']:.2f} deg")
    if parts:
        lines.append("  " + "; ".join(parts))
    # positioning and tracking
    parts = []
    end, label = pick("max_end_of_transition_error_mm")
    if end is not None:
        parts.append(f"end-of-transition error{label} <= {end:.3f} mm")
    rms, label = pick("rms_tracking_error_moving_mm")
    if rms is not None:
        parts.append(f"RMS tracking error{label} while moving {axes(rms, '.2f')} mm")
    else:
        rms, label = pick("rms_tracking_error_mm")
        if rms is not None:
            parts.append(f"RMS tracking error{label} {axes(rms, '.2f')} mm")
    if parts:
        lines.append("  " + "; ".join(parts))
    # voltages, observer, re-planning
    parts = []
    if m.get("max_abs_u_V") is not None:
        parts.append(f"max |u| {axes(m['max_abs_u_V'], '.1f')} V")
    observer = m.get("max_swing_observer_error_deg")
    encoder = m.get("max_swing_observer_error_vs_encoder_deg")
    if observer is not None:
        parts.append(f"swing observer error {observer:.3f} deg"
                     + (f" (vs encoder {encoder:.3f} deg)" if encoder is not None else ""))
    elif encoder is not None:
        parts.append(f"swing observer error vs encoder {encoder:.3f} deg")
    if m.get("replan_count") is not None:
        parts.append(f"re-planned zones {m['replan_count']}")
    if parts:
        lines.append("  " + "; ".join(parts))
    # what is missing
    omitted = m.get("omitted") or []
    gone = [e for e in omitted if "replaced_by" not in e]
    if gone:
        columns = list(dict.fromkeys(c for e in gone for c in e["missing"]))
        lines.append(f"  left out: {', '.join(e['metric'] for e in gone)} (not recorded: {', '.join(columns)})")
    replaced = [e for e in omitted if "replaced_by" in e]
    if replaced:
        columns = list(dict.fromkeys(c for e in replaced for c in e["missing"]))
        lines.append("  stand-ins: " + ", ".join(f"{e['replaced_by']} for {e['metric']}" for e in replaced)
                     + f" (not recorded: {', '.join(columns)})")
    return lines
