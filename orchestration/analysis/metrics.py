"""The metrics of a closed-loop run as data, comparable with the paper's section 6.

Sample alignment (see ``master``): row k+1 holds the planner's and controller's sample-k
outputs and the plant's state at t_k+1.  So the tracking error of sample k is the
reference of row k+1 against the plant of row k, and the swing observer's prediction for
t_k+1 (row k+1) is compared with the plant's angle of the same row.

**Graceful degradation.**  A third-party FMU needs to declare only the contract's required
signals, so any other column may be missing from the results.  Every metric of
:data:`METRICS` declares the columns it reads (named through :mod:`cranefmi.contract`) and is
computed only when they are all there; otherwise it is left out and listed in the
``omitted`` entry of :func:`~orchestration.analysis.stream.compute`'s dict as
``{"metric": name, "missing": [columns]}`` (:func:`plan`).  Two kinds of stand-in replace a
metric whose signals are missing:

* **transitions from the motion** (``transitions_from_motion``): without ``planner.zone`` and
  ``planner.transition`` the transitions are found from the reference velocity (see
  :func:`~orchestration.analysis.transitions.find_transitions`).  Zone-based metrics
  (re-planning, swing at the end of the constant-velocity zone) need the real zones and are
  left out.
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
"""
from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from functools import partial
from typing import Callable, Optional

from orchestration.analysis.accumulator import Accumulator
from orchestration.analysis.columns import (
    OMEGA,
    OMEGA_EST,
    POSITION,
    POSITION_MEAS,
    REFERENCE,
    REPLAN_BRANCH,
    REPLAN_COUNT,
    ROPE,
    T_B_REPLAN,
    THETA,
    THETA_EST,
    THETA_MEAS,
    VELOCITY_REF,
    VOLTAGE,
    ZONES,
    flat,
)
from orchestration.analysis.facts import Cost, ReplanCount, Replanning, RunFacts, TransitionList, Voltages
from orchestration.analysis.swing import ObserverError, PeakSwing, SwingAmplitudeEndConstant, TransitionPeakSwing
from orchestration.analysis.tracking import DwellError, EndError, Tracking, TrackingMoving
from orchestration.analysis.transitions import Record

__all__ = ["Metric", "METRICS", "needs", "plan"]


@dataclass(frozen=True)
class Metric:
    """One metric: its name (as in ``omitted``), the columns it needs, what it computes.

    ``accumulator()`` makes the object that reads the rows and writes the metric's keys.
    ``transitions`` is None (not needed), ``"any"`` (from the zones or from the motion) or
    ``"zones"`` (only the planner's zones will do).  ``replaces`` names the metric it stands in
    for: it is computed only when that one was left out."""

    name: str
    needs: tuple[str, ...]
    accumulator: Callable[[], Accumulator]
    transitions: Optional[str] = None
    replaces: Optional[str] = None
    description: str = ""


_REFS = flat(REFERENCE)

#: every metric, in the order of its keys in ``compute``'s dict; a stand-in follows its original
METRICS: tuple[Metric, ...] = (
    Metric("run", (), RunFacts, description="simulated time, steps, complete"),
    Metric("peak_swing", flat(THETA), partial(PeakSwing, THETA), description="peak |theta| overall and per axis"),
    Metric("peak_swing_meas", flat(THETA_MEAS), partial(PeakSwing, THETA_MEAS, True), replaces="peak_swing",
           description="peak swing from the angle encoders"),
    Metric("tracking", _REFS + flat(POSITION), partial(Tracking, POSITION), description="RMS tracking error"),
    Metric("tracking_meas", _REFS + flat(POSITION_MEAS), partial(Tracking, POSITION_MEAS, True),
           replaces="tracking", description="RMS tracking error against the encoders"),
    Metric("tracking_moving", _REFS + flat(POSITION), partial(TrackingMoving, POSITION), transitions="any",
           description="RMS and max tracking error while a transition moves"),
    Metric("tracking_moving_meas", _REFS + flat(POSITION_MEAS), partial(TrackingMoving, POSITION_MEAS, True),
           transitions="any", replaces="tracking_moving",
           description="RMS and max tracking error while moving, against the encoders"),
    Metric("voltages", flat(VOLTAGE), Voltages, description="max |u| per axis"),
    Metric("swing_observer", flat(THETA_EST, THETA),
           partial(ObserverError, "max_swing_observer_error_deg", THETA_EST, THETA),
           description="swing observer angle error against the true angle"),
    Metric("swing_observer_vs_encoder", flat(THETA_EST, THETA_MEAS),
           partial(ObserverError, "max_swing_observer_error_vs_encoder_deg", THETA_EST, THETA_MEAS),
           description="swing observer angle error against the encoder"),
    Metric("swing_observer_rate", flat(OMEGA_EST, OMEGA),
           partial(ObserverError, "max_swing_rate_observer_error_deg_s", OMEGA_EST, OMEGA),
           description="swing observer rate error against the true rate"),
    Metric("transitions", ZONES, TransitionList, description="the transitions, from the planner's zones"),
    Metric("transitions_from_motion", flat(VELOCITY_REF), TransitionList, replaces="transitions",
           description="the transitions, from the reference velocity"),
    Metric("transition_peak_swing", flat(THETA), partial(TransitionPeakSwing, THETA), transitions="any",
           description="peak swing per transition and its dwell"),
    Metric("transition_peak_swing_meas", flat(THETA_MEAS), partial(TransitionPeakSwing, THETA_MEAS, True),
           transitions="any", replaces="transition_peak_swing",
           description="peak swing per transition from the angle encoders"),
    Metric("end_error", _REFS + flat(POSITION), partial(EndError, POSITION), transitions="any",
           description="error at the end of every transition"),
    Metric("end_error_meas", _REFS + flat(POSITION_MEAS), partial(EndError, POSITION_MEAS, True),
           transitions="any", replaces="end_error",
           description="error at the end of every transition, by the encoders"),
    Metric("replanning", (T_B_REPLAN, REPLAN_BRANCH), Replanning, transitions="zones",
           description="t_b' and the Fig. 6 branch of every decelerating zone"),
    Metric("dwell_error", _REFS + flat(POSITION), partial(DwellError, POSITION), transitions="any",
           description="error at the end of every dwell"),
    Metric("dwell_error_meas", _REFS + flat(POSITION_MEAS), partial(DwellError, POSITION_MEAS, True),
           transitions="any", replaces="dwell_error", description="error at the end of every dwell, by the encoders"),
    Metric("swing_amplitude", flat(THETA, OMEGA) + (ROPE,), SwingAmplitudeEndConstant, transitions="zones",
           description="swing amplitude at the end of every constant-velocity zone"),
    Metric("replan_count", (REPLAN_COUNT,), ReplanCount, description="decelerating zones re-planned"),
    Metric("cost", (), Cost, description="wall time, start-up, us per step, real-time factor"),
)


def _transition_columns(metric: Metric) -> tuple[str, ...]:
    """The columns the transitions a metric relies on are found from."""
    if metric.transitions == "zones":
        return ZONES
    if metric.transitions == "any":
        return ZONES + flat(VELOCITY_REF)
    return ()


def needs(metric: Metric) -> tuple[str, ...]:
    """Every column a metric can read: its own and those of the transitions it relies on."""
    return metric.needs + tuple(c for c in _transition_columns(metric) if c not in metric.needs)


def _missing(metric: Metric, record: Record) -> list[str]:
    missing = [c for c in metric.needs if not record.has(c)]
    if metric.transitions == "zones" and record.source != "zones":
        missing += [c for c in ZONES if not record.has(c) and c not in missing]
    elif metric.transitions == "any" and record.source is None:
        missing += [c for c in ZONES + flat(VELOCITY_REF) if not record.has(c) and c not in missing]
    return missing


def plan(columns: Iterable[str]) -> tuple[list[Metric], list[dict]]:
    """The metrics a record of ``columns`` gives, and the ``omitted`` list (see ``compute``).

    It depends on the columns alone, so it is known before the first row."""
    record = Record(columns)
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
