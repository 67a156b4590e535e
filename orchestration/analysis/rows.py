"""The row convention of a run's results, and the signals of one sample read from its rows.

Row 0 is the state after initialization at t0; row k+1 holds the outputs after the step
[t_k, t_k+1]: the plant's state at t_k+1 and the planner's and the controller's sample-k
values, held over the step.  So a held value of row m belongs to the time t_m - h, and the
tracking error of sample k, d_ref(k) - d(t_k), is the reference of row k+1 against the plant
of row k.

A thinned record (every n-th step, n > 1: ``--output-interval``, or the copy of blocks of n steps
the recorder keeps for the figures) lacks row k+1 beside row k.  Its rows m hold d_ref(m-1),
v_ref(m-1) and d(t_m); the reference model (24) gives d_ref(m) = d_ref(m-1) + h v_ref(m-1), so
the error of sample m is ``ref + h v_ref - d`` of the same row, exact when the planner samples
once per step.  Where a thinned record holds a row's next step beside it (the recorder's copy
does at every extreme of the tracking error), the error of that row is row m+1's reference
against row m's plant, as in a record of every step.  :func:`tracking_error` does either, as
the rows allow.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from orchestration.cosim.results import Results

__all__ = ["Rows", "rows_of", "held_time", "tracking_error", "mark_thinned"]


@dataclass(frozen=True)
class Rows:
    """How the rows of a record sit on the run's steps.

    h : the run's step [s]; every : steps per row (1: every step); steps : the run's steps, if known.
    """

    h: float
    every: int = 1
    steps: Optional[int] = None

    @property
    def thinned(self) -> bool:
        """True if the rows are not every step."""
        return self.every > 1


def rows_of(results: Results) -> Rows:
    """The :class:`Rows` of ``results``: ``meta["decimated"] = {"every": n, "steps": N}`` marks a
    thinned record, ``meta["step_size"]`` is the spacing of its rows (n h)."""
    spacing = float(results.meta.get("step_size", 0.01))
    thinned = results.meta.get("decimated")
    if thinned:
        every = int(thinned["every"])
        return Rows(spacing / every, every, thinned.get("steps"))
    return Rows(spacing, 1, None)


def held_time(results: Results, rows: Rows) -> np.ndarray:
    """The time of the sample each row 1.. holds (t_m - h) [s]: where a planner's or a
    controller's output is drawn."""
    t = results.time
    return t[:-1] if not rows.thinned else t[1:] - rows.h


def tracking_error(results: Results, rows: Rows, reference: str, position: np.ndarray,
                   velocity: Optional[str] = None) -> tuple[np.ndarray, np.ndarray, str]:
    """``(t_k, d_ref(k) - d(t_k) [m], how)`` of every sample the rows give.

    ``reference``, ``velocity``: the planner's columns (d_ref, v_ref); ``position``: the plant's
    d per row.  ``how`` is ``"same sample"``, or for a thinned record without ``velocity``,
    ``"reference one step behind"`` (d_ref(m-1) against d(t_m): off by h v_ref) at the rows
    whose next step is not beside them.
    """
    t, ref = results.time, results[reference]
    if not rows.thinned:
        return t[:-1], ref[1:] - position[:-1], "same sample"
    model = velocity is not None and results.has(velocity)
    err = np.full(t.size, np.nan)
    if velocity is not None and model:
        err[1:] = ref[1:] + rows.h * results[velocity][1:] - position[1:]
    else:
        err[1:] = ref[1:] - position[1:]
    paired = np.abs(np.diff(t) - rows.h) <= 1e-6 * rows.h        # row m+1 is the step after row m
    err[:-1] = np.where(paired, ref[1:] - position[:-1], err[:-1])
    shown = np.r_[paired[:1], np.ones(t.size - 1, dtype=bool)] if t.size else np.zeros(0, dtype=bool)
    return t[shown], err[shown], "same sample" if model else "reference one step behind"


def mark_thinned(results: Results, h: float, steps: Optional[int] = None) -> Results:
    """``results`` with ``meta["decimated"]`` set when its rows are every n-th step (n > 1) of a run
    of step ``h`` [s] (e.g. a results.csv recorded with an output interval; ``steps``: the run's).

    The rows' spacing is that of the first two rows (the last one may be closer: it is always
    the run's last step); a spacing that is not a whole multiple of ``h`` leaves ``results`` as it is.
    """
    t = results.time
    if t.size < 2 or h <= 0 or results.meta.get("decimated"):
        return results
    every = (t[1] - t[0]) / h
    n = int(round(every))
    if n <= 1 or abs(every - n) > 1e-6 * n:
        return results
    results.meta.update(step_size=n * h, decimated={"every": n, "steps": steps})
    return results
