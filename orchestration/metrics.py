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
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from cranefmi import contract

from .master import Results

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
ROPE = contract.column("l")                             # plant.l (the pendulum length)
ZONES = (contract.column("zone"), contract.column("transition"))
T_B_REPLAN = contract.column("t_b_replan")
REPLAN_BRANCH = contract.column("replan_branch")
REPLAN_COUNT = contract.column("replan_count")


def _v(*groups) -> tuple[str, ...]:
    """The columns of some {axis: column} groups, in order."""
    return tuple(c for g in groups for c in (g.values() if isinstance(g, dict) else g))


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


def _from_zones(zone: np.ndarray, transition: np.ndarray) -> list[Transition]:
    out = []
    for n in np.unique(transition):
        samples = np.where(transition == n)[0]
        zones = zone[samples]
        seg = {}
        for z in (ZONE_ACCEL, ZONE_CONST, ZONE_DECEL, ZONE_REST):
            idx = samples[zones == z]
            if idx.size:
                seg[z] = (int(idx[0]), int(idx[-1]))
        end = seg[ZONE_DECEL][1] + 1 if ZONE_DECEL in seg else None    # first sample after the zone
        out.append(Transition(int(n), int(samples[0]), int(samples[-1]), end, seg.get(ZONE_REST), seg))
    return out


def _from_motion(moving: np.ndarray) -> list[Transition]:
    """Moving stretches of the reference; each starts at the sample whose acceleration starts it."""
    n = moving.size
    edges = np.flatnonzero(np.diff(np.r_[False, moving, False].astype(np.int8)))
    runs = list(zip(edges[0::2], edges[1::2]))          # [start, stop) of every moving stretch
    out = []
    for i, (start, stop) in enumerate(runs):
        first = max(int(start) - 1, 0)                   # v_ref(k+1) = v_ref(k) + h a(k): sample k starts it
        nxt = max(int(runs[i + 1][0]) - 1, 0) if i + 1 < len(runs) else n   # the next one's first sample
        end = int(stop) if stop < n else None             # first sample at rest
        dwell = (end, nxt - 1) if end is not None and nxt - 1 >= end else None
        out.append(Transition(i + 1, first, max(nxt - 1, int(stop) - 1), end, dwell, {}))
    return out


def find_transitions(results: Results, v_rest: float = V_REST):
    """The transitions of a run and where they come from: ``(list of Transition, source)``.

    ``source`` is ``"zones"`` (from ``planner.zone`` and ``planner.transition``), ``"motion"``
    (from the reference velocity, when those are missing) or None (neither is recorded: the list
    is empty).  From the motion, the reference moves while any of |v_x_ref|, |v_y_ref|, |v_l_ref|
    exceeds ``v_rest``.  A transition is a moving stretch, beginning one sample before its
    velocity leaves zero (the sample whose acceleration starts it, as the planner's accelerating
    zone does); it ends at its first sample at rest, and the rest until the next transition is
    its dwell.  There are no accelerating, constant and decelerating zones then.
    """
    r = results
    if all(r.has(c) for c in ZONES):
        return _from_zones(r[ZONES[0]][1:].astype(int), r[ZONES[1]][1:].astype(int)), "zones"
    if all(r.has(c) for c in VELOCITY_REF.values()):
        return _from_motion(_moving_reference(r, v_rest)), "motion"
    return [], None


def _moving_reference(r: Results, v_rest: float = V_REST) -> np.ndarray:
    """Per sample k: is any reference velocity of sample k (row k+1) above ``v_rest``?"""
    return np.any([np.abs(r[c][1:]) > v_rest for c in VELOCITY_REF.values()], axis=0)


# -- the metrics as data ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Metric:
    """One metric: its name (as in ``omitted``), the columns it needs, what it computes.

    ``transitions`` is None (not needed), ``"any"`` (from the zones or from the motion) or
    ``"zones"`` (only the planner's zones will do).  ``replaces`` names the metric it stands in
    for: it is computed only when that one was left out."""

    name: str
    needs: tuple[str, ...]
    compute: Callable[["_Run", dict], None]
    transitions: Optional[str] = None
    replaces: Optional[str] = None
    description: str = ""


class _Run:
    """What the metric functions share: the results, the step, the transitions."""

    def __init__(self, results: Results, g: float):
        self.r, self.g = results, g
        self.n = results.data.shape[0] - 1                    # samples 0..n-1
        self.h = float(results.meta.get("step_size", 0.01))
        self.transitions, self.source = find_transitions(results)
        self.items: list[dict] = []                            # metrics["transitions"]
        if self.source == "zones":
            self.moving = results[ZONES[0]][1:].astype(int) != ZONE_REST
        elif self.source == "motion":
            self.moving = np.zeros(self.n, dtype=bool)
            for t in self.transitions:
                self.moving[t.first:(t.end if t.end is not None else t.last + 1)] = True
        else:
            self.moving = None

    def get(self, columns: dict[str, str]) -> dict[str, np.ndarray]:
        return {a: self.r[c] for a, c in columns.items()}

    def swing(self, theta: dict[str, str]) -> np.ndarray:
        th = self.get(theta)
        return np.maximum(np.abs(th["x"]), np.abs(th["y"]))

    def tracking_error(self, position: dict[str, str]) -> dict[str, np.ndarray]:
        """d_ref(k) - d(t_k) per axis."""
        return {a: self.r[REFERENCE[a]][1:] - self.r[position[a]][:-1] for a in AXES}


def _meas(key: str, measured: bool) -> str:
    """``end_error_mm`` -> ``end_error_meas_mm`` for a metric from the encoder readings."""
    if not measured:
        return key
    stem, _, unit = key.rpartition("_")
    return f"{stem}_meas_{unit}"


def _run_facts(run: _Run, out: dict):
    r = run.r
    out["simulated_time_s"] = float(r.time[-1] - r.time[0])
    out["steps"] = int(r.steps)
    out["complete"] = bool(r.complete)


def _peak_swing(theta, measured=False):
    def compute(run: _Run, out: dict):
        th = run.get(theta)
        out[_meas("peak_swing_deg", measured)] = float(np.degrees(run.swing(theta).max()))
        for a in SWING_AXES:
            out[_meas(f"peak_swing_{a}_deg", measured)] = float(np.degrees(np.abs(th[a]).max()))
    return compute


def _tracking(position, measured=False):
    def compute(run: _Run, out: dict):
        err = run.tracking_error(position)
        out[_meas("rms_tracking_error_mm", measured)] = {a: float(1e3 * np.sqrt(np.mean(err[a] ** 2)))
                                                         for a in AXES}
    return compute


def _tracking_moving(position, measured=False):
    def compute(run: _Run, out: dict):
        err, moving = run.tracking_error(position), run.moving
        out[_meas("rms_tracking_error_moving_mm", measured)] = {
            a: float(1e3 * np.sqrt(np.mean(err[a][moving] ** 2))) if moving.any() else 0.0 for a in AXES}
        out[_meas("max_tracking_error_moving_mm", measured)] = {
            a: float(1e3 * np.abs(err[a][moving]).max()) if moving.any() else 0.0 for a in AXES}
    return compute


def _voltages(run: _Run, out: dict):
    out["max_abs_u_V"] = {a: float(np.abs(run.r[VOLTAGE[a]][1:]).max()) for a in AXES}


def _observer(key, estimate, truth):
    """max over X, Y of |prediction for t_k+1 - signal at t_k+1|, in degrees (or deg/s)."""
    def compute(run: _Run, out: dict):
        r = run.r
        worst = max(np.abs(r[estimate[a]][1:] - r[truth[a]][1:]).max() for a in SWING_AXES)
        out[key] = float(np.degrees(worst))
    return compute


def _transition_list(run: _Run, out: dict):
    run.items = [{"transition": t.index, "start_s": t.first * run.h} for t in run.transitions]
    out["transitions"] = run.items


def _transition_peak_swing(theta, measured=False):
    def compute(run: _Run, out: dict):
        swing = run.swing(theta)
        for t, item in zip(run.transitions, run.items):
            item[_meas("peak_swing_deg", measured)] = float(np.degrees(swing[t.first:t.last + 2].max()))
    return compute


def _end_error(position, measured=False):
    """Error at the first sample at the goal: the plant at t_end against the reference of sample end."""
    def compute(run: _Run, out: dict):
        plant, ref, n = run.get(position), run.get(REFERENCE), run.n
        key, key_xy = _meas("end_error_mm", measured), _meas("end_error_xy_mm", measured)
        for t, item in zip(run.transitions, run.items):
            if t.end is None:
                continue
            end = t.end
            item["end_s"] = end * run.h
            item[key] = {a: float(1e3 * (plant[a][end] - ref[a][min(end + 1, n)])) for a in AXES}
            item[key_xy] = math.hypot(item[key]["x"], item[key]["y"])
        ends = [item[key_xy] for item in run.items if key_xy in item]
        out[_meas("max_end_of_transition_error_mm", measured)] = float(max(ends)) if ends else None
    return compute


def _replanning(run: _Run, out: dict):
    r = run.r
    for t, item in zip(run.transitions, run.items):
        if ZONE_DECEL in t.zones:
            row = t.zones[ZONE_DECEL][0] + 1                  # the decelerating zone's first sample
            item["t_b_replanned_s"] = float(r[T_B_REPLAN][row])
            item["replan_branch"] = int(r[REPLAN_BRANCH][row])


def _dwell_error(position, measured=False):
    """Error at the end of the dwell: the plant after its last sample against the reference."""
    def compute(run: _Run, out: dict):
        plant, ref, n = run.get(position), run.get(REFERENCE), run.n
        key, key_xy = _meas("dwell_end_error_mm", measured), _meas("dwell_end_error_xy_mm", measured)
        for t, item in zip(run.transitions, run.items):
            if t.dwell is None:
                continue
            end = t.dwell[1] + 1
            item["dwell_end_s"] = end * run.h
            item[key] = {a: float(1e3 * (plant[a][end] - ref[a][min(end, n)])) for a in AXES}
            item[key_xy] = math.hypot(item[key]["x"], item[key]["y"])
    return compute


def _swing_amplitude(run: _Run, out: dict):
    """sqrt(theta^2 + (omega/w)^2), w = sqrt(g/l), at the end of every constant-velocity zone."""
    r = run.r
    theta, omega, rope = run.get(THETA), run.get(OMEGA), r[ROPE]
    for t, item in zip(run.transitions, run.items):
        if ZONE_CONST in t.zones:
            row = t.zones[ZONE_CONST][1] + 1                  # state at the end of the constant zone
            w = math.sqrt(run.g / rope[row])
            amp = [math.hypot(theta[a][row], omega[a][row] / w) for a in SWING_AXES]
            item["swing_amplitude_end_constant_deg"] = float(np.degrees(max(amp)))
    amps = [item["swing_amplitude_end_constant_deg"] for item in run.items
            if "swing_amplitude_end_constant_deg" in item]
    out["max_swing_amplitude_end_constant_deg"] = float(max(amps)) if amps else None


def _replan_count(run: _Run, out: dict):
    out["replan_count"] = int(run.r[REPLAN_COUNT][-1])


def _cost(run: _Run, out: dict):
    r = run.r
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
    Metric("run", (), _run_facts, description="simulated time, steps, complete"),
    Metric("peak_swing", _v(THETA), _peak_swing(THETA), description="peak |theta| overall and per axis"),
    Metric("peak_swing_meas", _v(THETA_MEAS), _peak_swing(THETA_MEAS, True), replaces="peak_swing",
           description="peak swing from the angle encoders"),
    Metric("tracking", _REFS + _v(POSITION), _tracking(POSITION), description="RMS tracking error"),
    Metric("tracking_meas", _REFS + _v(POSITION_MEAS), _tracking(POSITION_MEAS, True), replaces="tracking",
           description="RMS tracking error against the encoders"),
    Metric("tracking_moving", _REFS + _v(POSITION), _tracking_moving(POSITION), transitions="any",
           description="RMS and max tracking error while a transition moves"),
    Metric("tracking_moving_meas", _REFS + _v(POSITION_MEAS), _tracking_moving(POSITION_MEAS, True),
           transitions="any", replaces="tracking_moving",
           description="RMS and max tracking error while moving, against the encoders"),
    Metric("voltages", _v(VOLTAGE), _voltages, description="max |u| per axis"),
    Metric("swing_observer", _v(THETA_EST, THETA), _observer("max_swing_observer_error_deg", THETA_EST, THETA),
           description="swing observer angle error against the true angle"),
    Metric("swing_observer_vs_encoder", _v(THETA_EST, THETA_MEAS),
           _observer("max_swing_observer_error_vs_encoder_deg", THETA_EST, THETA_MEAS),
           description="swing observer angle error against the encoder"),
    Metric("swing_observer_rate", _v(OMEGA_EST, OMEGA),
           _observer("max_swing_rate_observer_error_deg_s", OMEGA_EST, OMEGA),
           description="swing observer rate error against the true rate"),
    Metric("transitions", ZONES, _transition_list, description="the transitions, from the planner's zones"),
    Metric("transitions_from_motion", _v(VELOCITY_REF), _transition_list, replaces="transitions",
           description="the transitions, from the reference velocity"),
    Metric("transition_peak_swing", _v(THETA), _transition_peak_swing(THETA), transitions="any",
           description="peak swing per transition and its dwell"),
    Metric("transition_peak_swing_meas", _v(THETA_MEAS), _transition_peak_swing(THETA_MEAS, True),
           transitions="any", replaces="transition_peak_swing",
           description="peak swing per transition from the angle encoders"),
    Metric("end_error", _REFS + _v(POSITION), _end_error(POSITION), transitions="any",
           description="error at the end of every transition"),
    Metric("end_error_meas", _REFS + _v(POSITION_MEAS), _end_error(POSITION_MEAS, True), transitions="any",
           replaces="end_error", description="error at the end of every transition, by the encoders"),
    Metric("replanning", (T_B_REPLAN, REPLAN_BRANCH), _replanning, transitions="zones",
           description="t_b' and the Fig. 6 branch of every decelerating zone"),
    Metric("dwell_error", _REFS + _v(POSITION), _dwell_error(POSITION), transitions="any",
           description="error at the end of every dwell"),
    Metric("dwell_error_meas", _REFS + _v(POSITION_MEAS), _dwell_error(POSITION_MEAS, True),
           transitions="any", replaces="dwell_error", description="error at the end of every dwell, by the encoders"),
    Metric("swing_amplitude", _v(THETA, OMEGA) + (ROPE,), _swing_amplitude, transitions="zones",
           description="swing amplitude at the end of every constant-velocity zone"),
    Metric("replan_count", (REPLAN_COUNT,), _replan_count, description="decelerating zones re-planned"),
    Metric("cost", (), _cost, description="wall time, start-up, us per step, real-time factor"),
)


def needs(metric: Metric) -> tuple[str, ...]:
    """Every column a metric can read: its own and those of the transitions it relies on."""
    if metric.transitions == "zones":
        extra = ZONES
    elif metric.transitions == "any":
        extra = ZONES + _v(VELOCITY_REF)
    else:
        extra = ()
    return metric.needs + tuple(c for c in extra if c not in metric.needs)


def _missing(metric: Metric, run: _Run) -> list[str]:
    missing = [c for c in metric.needs if not run.r.has(c)]
    if metric.transitions == "zones" and run.source != "zones":
        missing += [c for c in ZONES if not run.r.has(c) and c not in missing]
    elif metric.transitions == "any" and run.source is None:
        missing += [c for c in ZONES + _v(VELOCITY_REF) if not run.r.has(c) and c not in missing]
    return missing


def compute(results: Results, g: float = 9.81) -> dict:
    """Metrics of a run of the crane system: swing, positioning, tracking, voltages, observer.

    Each metric of :data:`METRICS` is computed if its columns are recorded; the ``omitted`` list
    at the end names every other one with the columns it missed (and its stand-in, if any)."""
    run = _Run(results, g)
    out: dict = {}
    omitted: list[dict] = []
    left_out: dict[str, dict] = {}
    for metric in METRICS:
        if metric.replaces is not None and metric.replaces not in left_out:
            continue                                   # the original was computed
        missing = _missing(metric, run)
        if missing:
            entry = {"metric": metric.name, "missing": missing}
            left_out[metric.name] = entry
            omitted.append(entry)
            continue
        metric.compute(run, out)
        if metric.replaces is not None:
            left_out[metric.replaces]["replaced_by"] = metric.name
    out["omitted"] = omitted
    return out


def settling(results: Results, position_mm: float = 1.0, swing_deg: float | None = None,
             g: float = 9.81) -> dict:
    """Settling after each transition (used by ``crane sweep``).

    For every transition that has a decelerating zone and a dwell after it, the settling time
    is the time from the end of the decelerating zone (its first sample at the goal, the
    sample of the end-of-transition error) until the trolley's XY position error
    ``|(x, y) - (x_ref, y_ref)|`` stays within ``position_mm`` -- and, if ``swing_deg`` is
    given, the swing amplitude ``max over X, Y of sqrt(theta^2 + (omega/w)^2)``, ``w =
    sqrt(g/l)``, within ``swing_deg`` -- at every sample through the end of the dwell.  A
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
    out = {"settling_time_s": None, "per_transition": [], "residual_swing_deg": None, "missing": missing}
    if n < 1 or source is None:
        return out
    h = float(r.meta.get("step_size", 0.01))
    chosen = _settling_transitions(transitions)
    amp = None
    if all(r.has(c) for c in swing_cols):
        w = np.sqrt(g / r[ROPE])
        amp = np.degrees(np.maximum(np.hypot(r[THETA["x"]], r[OMEGA["x"]] / w),
                                    np.hypot(r[THETA["y"]], r[OMEGA["y"]] / w)))
        residual = [float(amp[t.dwell[1] + 1]) for t in chosen]
        out["residual_swing_deg"] = max(residual) if residual else None
    if not all(r.has(c) for c in position_cols) or (swing_deg is not None and amp is None):
        return out
    x, y, x_ref, y_ref = r[POSITION["x"]], r[POSITION["y"]], r[REFERENCE["x"]], r[REFERENCE["y"]]
    per = []
    for t in chosen:
        start, end = t.end, t.dwell[1] + 1                             # plant rows
        rows = np.arange(start, end + 1)
        ref_rows = np.minimum(rows + 1, n)                              # sample k's reference is row k+1
        err_mm = 1e3 * np.hypot(x[rows] - x_ref[ref_rows], y[rows] - y_ref[ref_rows])
        ok = err_mm <= position_mm
        if swing_deg is not None:
            ok &= amp[rows] <= swing_deg
        if not ok[-1]:
            per.append(None)
            continue
        bad = np.flatnonzero(~ok)
        per.append(float((bad[-1] + 1) * h) if bad.size else 0.0)
    settled = bool(per) and all(t is not None for t in per)
    out["settling_time_s"] = max(per) if settled else None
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
