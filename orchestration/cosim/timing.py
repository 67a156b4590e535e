"""The wall time a run spends in each of its observers, apart from the stepping.

``master.run(observers=[Timed(recorder, "recording"), Timed(pacer, "pacing")])`` runs as
without the wrappers: a :class:`Timed` observer declares what the observer it wraps declares
(``records``, ``window``, ``per_step``) and hands every call on, adding the time each call
takes to its :attr:`Timed.seconds`.  :func:`spent` sums them per label, so the run's wall time
splits into start-up, the stepping itself and each observer's share (the pacer's share is
its waiting, the recorder's the writing of the CSV and the metrics on the way).
"""
from __future__ import annotations

import time
from typing import Sequence

import numpy as np

from orchestration.cosim.observers import Observer, RunInfo
from orchestration.cosim.results import Results

__all__ = ["Timed", "spent"]


class Timed(Observer):
    """``observer``, with the wall time [s] of every call it gets added up under ``label``."""

    def __init__(self, observer: Observer, label: str):
        self.observer, self.label = observer, label
        self.records = observer.records
        self.window = observer.window
        self.per_step = observer.per_step
        self.seconds = 0.0
        inner_before, inner_after = observer.before_step, observer.after_step
        clock = time.perf_counter

        # the per-step hooks are bound once: the loop calls them at every step
        def before_step(k: int) -> None:
            start = clock()
            try:
                inner_before(k)
            finally:
                self.seconds += clock() - start

        def after_step(k: int) -> None:
            start = clock()
            try:
                inner_after(k)
            finally:
                self.seconds += clock() - start

        self.before_step = before_step      # type: ignore[method-assign]
        self.after_step = after_step        # type: ignore[method-assign]

    def started(self, run: RunInfo) -> None:
        start = time.perf_counter()
        try:
            self.observer.started(run)
        finally:
            self.seconds += time.perf_counter() - start

    def rows(self, first_row: int, columns: Sequence[str], data: np.ndarray) -> None:
        start = time.perf_counter()
        try:
            self.observer.rows(first_row, columns, data)
        finally:
            self.seconds += time.perf_counter() - start

    def stepped(self, k: int, t: float) -> None:
        start = time.perf_counter()
        try:
            self.observer.stepped(k, t)
        finally:
            self.seconds += time.perf_counter() - start

    def finished(self, results: Results) -> None:
        # the end is after the master's clock stopped: its time is no part of the run's
        self.observer.finished(results)


def spent(observers: Sequence[Observer]) -> dict[str, float]:
    """{label: seconds} of the :class:`Timed` among ``observers`` (labels shared are added)."""
    out: dict[str, float] = {}
    for o in observers:
        if isinstance(o, Timed):
            out[o.label] = out.get(o.label, 0.0) + o.seconds
    return out
