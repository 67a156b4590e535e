"""The load's swing: the pendulum's length and swing amplitude of a record, and the swing metrics.

The amplitude is :func:`orchestration.crane.signals.swing_amplitude` with the pendulum's length
from the load's recorded position (:func:`pendulum_lengths`).  The metrics: the peak swing over
the run and per transition, the swing amplitude at the end of every constant-velocity zone, and
the swing observer's errors against the true (or encoder) angles.
"""
from __future__ import annotations

from typing import Any, Optional

import numpy as np

from orchestration.analysis.accumulator import Accumulator, RunContext, known, metric_key, running_max
from orchestration.analysis.columns import OMEGA, PENDULUM, ROPE, SWING_AXES, THETA, ZONE_CONST
from orchestration.analysis.transitions import Chunk
from orchestration.cosim.results import Results
from orchestration.crane.signals import G, pendulum_length, swing_amplitude

__all__ = ["pendulum_lengths", "largest_swing_amplitude_deg", "PeakSwing", "TransitionPeakSwing",
           "SwingAmplitudeEndConstant", "ObserverError"]


def pendulum_lengths(results: Results, rope: Optional[np.ndarray] = None) -> np.ndarray:
    """:func:`~orchestration.crane.signals.pendulum_length` of every row of ``results`` [m].

    From the load's position where it is recorded with the trolley's, else ``rope`` (default the
    column ``plant.l``).
    """
    rope = results[ROPE] if rope is None else rope
    if all(results.has(c) for c in PENDULUM):
        x, y, load_x, load_y, load_z = (results[c] for c in PENDULUM)
        return pendulum_length(x, y, rope, load_x, load_y, load_z)
    return rope


def largest_swing_amplitude_deg(results: Results, g: float = G) -> np.ndarray:
    """Per row: the larger of the X and Y swing amplitudes, in degrees, with the pendulum's length
    of :func:`pendulum_lengths` (the true swing ``plant.theta_*``, ``plant.omega_*``)."""
    length = pendulum_lengths(results)
    return np.degrees(np.maximum(swing_amplitude(results[THETA["x"]], results[OMEGA["x"]], length, g),
                                 swing_amplitude(results[THETA["y"]], results[OMEGA["y"]], length, g)))


class PeakSwing(Accumulator):
    """The largest |theta| over every row, overall and per axis."""

    def __init__(self, theta: dict[str, str], measured: bool = False):
        self.theta, self.measured = theta, measured
        self.peak: dict[str, Optional[float]] = {a: None for a in SWING_AXES}

    def rows(self, chunk: Chunk) -> None:
        for a in SWING_AXES:
            self.peak[a] = running_max(self.peak[a], np.abs(chunk.rows(self.theta[a])))

    def finish(self, run: RunContext, out: dict) -> None:
        both = np.maximum(known(self.peak["x"]), known(self.peak["y"]))
        out[metric_key("peak_swing_deg", self.measured)] = float(np.degrees(both))
        for a in SWING_AXES:
            out[metric_key(f"peak_swing_{a}_deg", self.measured)] = float(np.degrees(known(self.peak[a])))


class ObserverError(Accumulator):
    """max over X, Y of |prediction for t_k+1 - signal at t_k+1|, in degrees (or deg/s)."""

    def __init__(self, key: str, estimate: dict[str, str], truth: dict[str, str]):
        self.key, self.estimate, self.truth = key, estimate, truth
        self.largest: dict[str, Optional[float]] = {a: None for a in SWING_AXES}

    def rows(self, chunk: Chunk) -> None:
        for a in SWING_AXES:
            err = np.abs(chunk.row(self.estimate[a]) - chunk.row(self.truth[a]))
            self.largest[a] = running_max(self.largest[a], err)

    def finish(self, run: RunContext, out: dict) -> None:
        worst = max(known(self.largest[a]) for a in SWING_AXES)
        out[self.key] = float(np.degrees(worst))


class TransitionPeakSwing(Accumulator):
    """Peak swing over the rows first..last+1 of every transition.

    Sample k reads rows k and k+1, so a transition's peak is the largest of its samples'
    ``max(swing(row k), swing(row k+1))``.  Should a transition number come back after others
    (never with our planner), the rows in between count as well: they are the rows of the
    blocks of samples between, whose maxima are kept."""

    def __init__(self, theta: dict[str, str], measured: bool = False):
        self.theta, self.measured = theta, measured
        self.peak: dict[int, Any] = {}
        self.blocks: list[list] = []           # [transition, max] of every block of samples, in order
        self.last_block: dict[int, int] = {}   # transition -> index of its latest block

    def _swing(self, values: dict[str, np.ndarray]) -> np.ndarray:
        return np.maximum(np.abs(values["x"]), np.abs(values["y"]))

    def rows(self, chunk: Chunk) -> None:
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

    def finish(self, run: RunContext, out: dict) -> None:
        key = metric_key("peak_swing_deg", self.measured)
        for t, item in zip(run.transitions, run.items):
            item[key] = float(np.degrees(self.peak[t.index]))


class SwingAmplitudeEndConstant(Accumulator):
    """The swing amplitude (the larger of X and Y) at the end of every constant-velocity zone,
    with the pendulum's length from the load's position where it is recorded."""

    def finish(self, run: RunContext, out: dict) -> None:
        with_load = all(c in run.stream.captured_at for c in PENDULUM)
        for t, item in zip(run.transitions, run.items):
            if ZONE_CONST in t.zones:
                row = t.zones[ZONE_CONST][1] + 1              # state at the end of the constant zone
                length = run.at(t, ROPE, row)
                if with_load:
                    x, y, load_x, load_y, load_z = (run.at(t, c, row) for c in PENDULUM)
                    length = pendulum_length(x, y, length, load_x, load_y, load_z)
                amp = [swing_amplitude(run.at(t, THETA[a], row), run.at(t, OMEGA[a], row), float(length), run.g)
                       for a in SWING_AXES]
                item["swing_amplitude_end_constant_deg"] = float(np.degrees(max(amp)))
        amps = [item["swing_amplitude_end_constant_deg"] for item in run.items
                if "swing_amplitude_end_constant_deg" in item]
        out["max_swing_amplitude_end_constant_deg"] = float(max(amps)) if amps else None
