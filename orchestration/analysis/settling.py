"""Settling: when the trolley stays within a band (and the swing within another).

One rule (:func:`settling_time`): from a given plant row, the time until the trolley's XY
position error stays within ``position_mm`` -- and, if a swing band is given, the swing
amplitude within ``swing_deg`` -- at every row through a last row; None if the last row is
outside the band.  The error is taken against the reference of each row, or against a fixed
goal (``goal_row``: the reference of that row).  :func:`settling` (``crane sweep``) measures the
step response of each move: from its first sample until the trolley stays within
``position_mm`` of the move's goal through the end of its dwell.  The benchmark measures the
tracking from the start of each move (the error against the moving reference).
"""
from __future__ import annotations

from typing import Any, Optional

import numpy as np

from orchestration.analysis.columns import OMEGA, POSITION, REFERENCE, ROPE, THETA, VELOCITY_REF, ZONES, flat
from orchestration.analysis.swing import largest_swing_amplitude_deg
from orchestration.analysis.transitions import Transition, find_transitions, step_size
from orchestration.cosim.results import Results
from orchestration.crane.signals import G

__all__ = ["position_error_mm", "settled_after", "settling_time", "settling"]

_POSITION = (POSITION["x"], POSITION["y"], REFERENCE["x"], REFERENCE["y"])
_SWING = flat(THETA, OMEGA) + (ROPE,)


def position_error_mm(results: Results, rows: np.ndarray, goal_row: Optional[int] = None) -> np.ndarray:
    """The trolley's XY distance from the reference at plant ``rows`` [mm] (sample k's reference
    is row k+1; the last row's is its own), or from the reference of plant row ``goal_row``."""
    n = results.data.shape[0] - 1
    x, y, x_ref, y_ref = (results[c] for c in _POSITION)
    ref_rows = np.minimum(rows + 1, n) if goal_row is None else np.full_like(rows, min(goal_row + 1, n))
    return 1e3 * np.hypot(x[rows] - x_ref[ref_rows], y[rows] - y_ref[ref_rows])


def settled_after(ok: np.ndarray, h: float) -> Optional[float]:
    """Time [s] from the first row (rows ``h`` apart) until ``ok`` holds at every row through the
    last; None if it does not hold at the last."""
    if not ok[-1]:
        return None
    bad = np.flatnonzero(~ok)
    return float((bad[-1] + 1) * h) if bad.size else 0.0


def settling_time(results: Results, first: int, last: int, position_mm: float, swing_deg: Optional[float] = None,
                  amplitude_deg: Optional[np.ndarray] = None, goal_row: Optional[int] = None) -> Optional[float]:
    """Time [s] from plant row ``first`` until the trolley stays within ``position_mm`` of the
    reference (of each row, or of plant row ``goal_row``: a fixed goal), and, if ``swing_deg`` is
    given, the swing amplitude ``amplitude_deg`` per row within ``swing_deg``, at every row through
    ``last``; None if it is outside at ``last``."""
    rows = np.arange(first, last + 1)
    ok = position_error_mm(results, rows, goal_row) <= position_mm
    if swing_deg is not None:
        if amplitude_deg is None:
            raise ValueError("a swing band needs the swing amplitude of every row")
        ok &= amplitude_deg[rows] <= swing_deg
    return settled_after(ok, step_size(results))


def _settling_transitions(transitions: list[Transition]) -> list[Transition]:
    """Transitions with an end and a dwell that does not begin before their last moving sample."""
    return [t for t in transitions if t.end is not None and t.dwell is not None and t.dwell[0] >= t.end - 1]


def _measured_rows(t: Transition) -> tuple[int, int]:
    """(start, dwell end) of a transition :func:`_settling_transitions` chose: the plant rows of its
    first sample and after the last sample of its dwell."""
    assert t.end is not None and t.dwell is not None    # the chosen transitions have both
    return t.first, t.dwell[1] + 1


def settling(results: Results, position_mm: float = 1.0, swing_deg: float | None = None, g: float = G) -> dict:
    """Settling after each transition (used by ``crane sweep``).

    For every transition that has a decelerating zone and a dwell after it, the settling time
    is :func:`settling_time` from its first sample until the trolley stays within
    ``position_mm`` of the transition's goal (the reference at the end of its dwell) through the
    end of the dwell, the step response of the move (so it is never shorter than the time the
    trolley takes to come within the band of the goal), with the swing
    amplitude ``max over X, Y of sqrt(theta^2 + (omega/w)^2)``, ``w = sqrt(g/L)``
    (:func:`~orchestration.analysis.swing.largest_swing_amplitude_deg`) if ``swing_deg`` is given.
    A transition whose last dwell sample is outside the band has not settled (None).

    Returns ``settling_time_s`` (the maximum over transitions; None if any transition did not
    settle or none has a dwell), ``per_transition`` (list of seconds or None) and
    ``residual_swing_deg``: the largest swing amplitude at the end of a dwell.  The dwell has
    no swing damping (the trolley stands still), so the residual amplitude is what the
    decelerating zone left; it is reported beside the settling time instead of inside it.

    Degraded records: without the planner's zones the transitions come from the motion (see
    :func:`~orchestration.analysis.transitions.find_transitions`; a transition's end is its first
    sample at rest).  ``missing`` lists the columns that were needed and not recorded: without the
    true trolley position (``plant.x``, ``plant.y``) there is no settling time (None, no
    transitions); without the true swing (``plant.theta_*``, ``plant.omega_*``, ``plant.l``) there
    is no residual swing, nor a settling time if ``swing_deg`` is given.
    """
    r = results
    transitions, source = find_transitions(r)
    missing = [c for c in _POSITION + _SWING if not r.has(c)]
    if source is None:
        missing += [c for c in ZONES + flat(VELOCITY_REF) if not r.has(c)]
    out: dict[str, Any] = {"settling_time_s": None, "per_transition": [], "residual_swing_deg": None,
                           "missing": missing}
    if r.data.shape[0] < 2 or source is None:
        return out
    chosen = _settling_transitions(transitions)
    amp: Optional[np.ndarray] = None
    if all(r.has(c) for c in _SWING):
        amp = largest_swing_amplitude_deg(r, g)
        residual = [float(amp[_measured_rows(t)[1]]) for t in chosen]
        out["residual_swing_deg"] = max(residual) if residual else None
    if not all(r.has(c) for c in _POSITION) or (swing_deg is not None and amp is None):
        return out
    per = [settling_time(r, *_measured_rows(t), position_mm, swing_deg, amp, goal_row=_measured_rows(t)[1] - 1)
           for t in chosen]
    times = [t for t in per if t is not None]
    out["settling_time_s"] = max(times) if per and len(times) == len(per) else None
    out["per_transition"] = per
    return out

