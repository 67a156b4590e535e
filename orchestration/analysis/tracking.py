"""Tracking and positioning: how far the trolley and the hoist are from the reference.

The tracking error of sample k is the reference of row k+1 against the plant of row k
(:func:`tracking_error`); its RMS over the run and while a transition moves, the largest while
moving, and the positioning error at the end of every transition and of every dwell.  Each
comes from the true state or, under a ``_meas`` key, from the encoder readings.
"""
from __future__ import annotations

import math
from typing import Optional

import numpy as np

from orchestration.analysis.accumulator import Accumulator, RunContext, known, metric_key, running_max
from orchestration.analysis.columns import AXES, REFERENCE
from orchestration.analysis.exact import ExactSum
from orchestration.analysis.transitions import Chunk

__all__ = ["tracking_error", "Tracking", "TrackingMoving", "EndError", "DwellError"]


def tracking_error(chunk: Chunk, position: dict[str, str], a: str) -> np.ndarray:
    """d_ref(k) - d(t_k) on axis ``a`` [m], per sample of ``chunk``."""
    return chunk.row(REFERENCE[a]) - chunk.prev(position[a])


class Tracking(Accumulator):
    """The RMS tracking error per axis over every sample [mm]."""

    def __init__(self, position: dict[str, str], measured: bool = False):
        self.position, self.measured = position, measured
        self.squares = {a: ExactSum() for a in AXES}
        self.count = 0

    def rows(self, chunk: Chunk) -> None:
        for a in AXES:
            self.squares[a].add(tracking_error(chunk, self.position, a) ** 2)
        self.count += chunk.k1 - chunk.k0

    def finish(self, run: RunContext, out: dict) -> None:
        out[metric_key("rms_tracking_error_mm", self.measured)] = {
            a: float(1e3 * math.sqrt(self.squares[a].mean(self.count))) for a in AXES}


class TrackingMoving(Accumulator):
    """The RMS and the largest tracking error per axis while a transition moves [mm]."""

    def __init__(self, position: dict[str, str], measured: bool = False):
        self.position, self.measured = position, measured
        self.squares = {a: ExactSum() for a in AXES}
        self.largest: dict[str, Optional[float]] = {a: None for a in AXES}
        self.count = 0

    def rows(self, chunk: Chunk) -> None:
        moving = chunk.moving
        assert moving is not None               # the metric is chosen only with transitions
        for a in AXES:
            err = tracking_error(chunk, self.position, a)[moving]
            self.squares[a].add(err ** 2)
            self.largest[a] = running_max(self.largest[a], np.abs(err))
        self.count += int(np.count_nonzero(moving))

    def finish(self, run: RunContext, out: dict) -> None:
        moved = self.count > 0
        out[metric_key("rms_tracking_error_moving_mm", self.measured)] = {
            a: float(1e3 * math.sqrt(self.squares[a].mean(self.count))) if moved else 0.0 for a in AXES}
        out[metric_key("max_tracking_error_moving_mm", self.measured)] = {
            a: float(1e3 * known(self.largest[a])) if moved else 0.0 for a in AXES}


class EndError(Accumulator):
    """Error at the first sample at the goal: the plant at t_end against the reference of sample end."""

    def __init__(self, position: dict[str, str], measured: bool = False):
        self.position, self.measured = position, measured

    def finish(self, run: RunContext, out: dict) -> None:
        key, key_xy = metric_key("end_error_mm", self.measured), metric_key("end_error_xy_mm", self.measured)
        for t, item in zip(run.transitions, run.items):
            if t.end is None:
                continue
            end = t.end
            item["end_s"] = end * run.h
            item[key] = {a: float(1e3 * (run.at(t, self.position[a], end)
                                         - run.at(t, REFERENCE[a], min(end + 1, run.n)))) for a in AXES}
            item[key_xy] = math.hypot(item[key]["x"], item[key]["y"])
        ends = [item[key_xy] for item in run.items if key_xy in item]
        out[metric_key("max_end_of_transition_error_mm", self.measured)] = float(max(ends)) if ends else None


class DwellError(Accumulator):
    """Error at the end of the dwell: the plant after its last sample against the reference."""

    def __init__(self, position: dict[str, str], measured: bool = False):
        self.position, self.measured = position, measured

    def finish(self, run: RunContext, out: dict) -> None:
        key = metric_key("dwell_end_error_mm", self.measured)
        key_xy = metric_key("dwell_end_error_xy_mm", self.measured)
        for t, item in zip(run.transitions, run.items):
            if t.dwell is None:
                continue
            end = t.dwell[1] + 1
            item["dwell_end_s"] = end * run.h
            item[key] = {a: float(1e3 * (run.at(t, self.position[a], end)
                                         - run.at(t, REFERENCE[a], min(end, run.n)))) for a in AXES}
            item[key_xy] = math.hypot(item[key]["x"], item[key]["y"])
