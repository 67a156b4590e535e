"""The metrics in one pass over the rows, in any number of windows: :class:`MetricStream`, :func:`compute`.

Every metric of :data:`~orchestration.analysis.metrics.METRICS` is an accumulator that reads the
rows in order, so a run of any length is measured at full rate in bounded memory, while it runs
(``orchestration.store.recorder``).  :func:`compute` feeds a whole record through the same
accumulators, so streamed and batch metrics are the same numbers whatever the windows:

* maxima are running maxima (NaN propagates as in numpy);
* an RMS is the square root of the mean of the squares, the mean being the correctly rounded
  quotient of their *exact* sum (:class:`~orchestration.analysis.exact.ExactSum`), which does
  not depend on how the rows are grouped;
* the transitions are followed as their samples arrive
  (:class:`~orchestration.analysis.transitions.TransitionStream`); of each transition the
  stream keeps its extent, its zones' first and last samples, the few rows its per-transition
  metrics read and its peak swing, and computes the per-transition values from them at the end.
"""
from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np

from orchestration.analysis.accumulator import RunContext
from orchestration.analysis.metrics import plan
from orchestration.analysis.transitions import V_REST, Chunk, TransitionStream, feed_results, step_size
from orchestration.cosim.results import Results
from orchestration.crane.signals import G

__all__ = ["MetricStream", "compute"]


class MetricStream(TransitionStream):
    """The metrics of a run, computed from its rows as they come, in windows.

    ``feed(first_row, data, time)`` takes consecutive rows (``data[:, j]`` is ``columns[j]``,
    ``time`` their times); ``metrics(results)`` ends the stream and returns the dict of
    :func:`compute`, taking the run's facts (steps, complete, wall time, start-up) from
    ``results``, whose rows it does not read.  The memory is a few rows of the columns the
    metrics read, plus a few values per transition.

    It can also take the rows of a run as they come (``Master.run(observers=[RowSink(stream)])``; then the
    times are ``start_time + k h``).
    """

    def __init__(self, columns: Iterable[str], step_size: float = 0.01, g: float = G, v_rest: float = V_REST,
                 metrics: bool = True, start_time: float = 0.0):
        columns = list(columns)
        chosen, self.omitted = plan(columns) if metrics else ([], [])
        super().__init__(columns, step_size, v_rest, read=[c for m in chosen for c in m.needs],
                         capture=bool(chosen))
        self.g, self.t0 = g, start_time
        self.accumulators = [(m, m.accumulator()) for m in chosen]

    def __call__(self, first_row: int, columns: Sequence[str], data: np.ndarray) -> None:
        if list(columns) != self.columns:
            raise ValueError("the columns changed between windows")
        self.feed(first_row, data, self.t0 + self.h * np.arange(first_row, first_row + data.shape[0]))

    def _read(self, chunk: Chunk) -> None:
        for _metric, accumulator in self.accumulators:
            accumulator.rows(chunk)

    def metrics(self, results: Results) -> dict:
        """The metrics (see :func:`compute`); ``results`` gives steps, complete, wall time, meta."""
        self.close()
        if self.rows_seen < 2:
            raise ValueError("the metrics need at least one step (two rows)")
        run = RunContext(self, results)
        out: dict = {}
        for _metric, accumulator in self.accumulators:
            accumulator.finish(run, out)
        out["omitted"] = [{k: list(v) if isinstance(v, list) else v for k, v in e.items()} for e in self.omitted]
        return out


def compute(results: Results, g: float = G) -> dict:
    """Metrics of a run of the crane system: swing, positioning, tracking, voltages, observer.

    Each metric of :data:`~orchestration.analysis.metrics.METRICS` is computed if its columns are
    recorded; the ``omitted`` list at the end names every other one with the columns it missed
    (and its stand-in, if any).  The record goes through :class:`MetricStream`, as the rows of a
    streamed run do."""
    stream = MetricStream(results.columns, step_size(results), g)
    feed_results(stream, results)
    return stream.metrics(results)
