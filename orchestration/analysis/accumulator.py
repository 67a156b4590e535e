"""What every metric is: an accumulator that reads the samples in windows and writes its keys at the end.

:class:`Accumulator` is the protocol (``rows`` per window of samples, ``finish`` once the run is
over), :class:`RunContext` what ``finish`` is given, and the small rules every metric shares: the key
of a metric from the encoders (:func:`metric_key`), a running maximum that propagates NaN as
numpy does (:func:`running_max`), and a value the stream sets with its first sample
(:func:`known`).
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Any, Optional, TypeVar

import numpy as np

from orchestration.cosim.results import Results

if TYPE_CHECKING:                       # for the annotations only: these modules import this one
    from orchestration.analysis.stream import MetricStream
    from orchestration.analysis.transitions import Chunk, Transition

__all__ = ["Accumulator", "RunContext", "metric_key", "running_max", "known"]

_T = TypeVar("_T")


def known(value: Optional[_T]) -> _T:
    """``value``, set once the stream has read a sample (a running maximum, the first time, the
    last rows): the metrics need one, so the ValueError is for a caller that skipped the checks."""
    if value is None:
        raise ValueError("no sample has been read")
    return value


def metric_key(key: str, measured: bool) -> str:
    """``end_error_mm`` -> ``end_error_meas_mm`` for a metric from the encoder readings."""
    if not measured:
        return key
    stem, _, unit = key.rpartition("_")
    return f"{stem}_meas_{unit}"


def running_max(old: Optional[Any], chunk_values: np.ndarray) -> Optional[Any]:
    """``max(old, max(chunk_values))``, NaN propagating as numpy's max does (old None: none yet)."""
    if not chunk_values.size:
        return old
    new = chunk_values.max()
    return new if old is None else np.maximum(old, new)


class RunContext:
    """What the accumulators' ``finish`` share: the run's facts, the step, the transitions."""

    def __init__(self, stream: MetricStream, results: Results):
        self.stream, self.results = stream, results
        self.g, self.h = stream.g, stream.h
        self.n = stream.rows_seen - 1                          # samples 0..n-1
        self.transitions = stream.transitions()
        self.items: list[dict] = []                            # metrics["transitions"]

    def at(self, transition: Transition, column: str, row: int) -> Any:
        """The value of ``column`` in ``row``, one of the rows kept for ``transition``."""
        return self.stream.kept_value(transition.index, column, row)

    def last(self, column: str) -> Any:
        """The value of ``column`` in the last row."""
        return self.stream.last_value(column)


class Accumulator:
    """One metric's state: ``rows`` reads each window of samples, ``finish`` writes the values.

    ``finish`` may be called more than once (it must not change the state)."""

    def rows(self, chunk: Chunk) -> None:
        """Read the samples of one window (most metrics read none: they finish from kept rows)."""

    def finish(self, run: RunContext, out: dict) -> None:
        """Write the metric's keys into ``out``."""
        raise NotImplementedError
