"""Figures of merit of a closed-loop run, comparable with the paper's section 6.

Sample alignment (see ``master``): row k+1 holds the planner's and controller's sample-k
outputs and the plant's state at t_k+1.  So the tracking error of sample k is the
reference of row k+1 against the plant of row k, and the swing observer's prediction for
t_k+1 (row k+1) is compared with the plant's angle of the same row.
"""
from __future__ import annotations

import math

import numpy as np

from .master import Results

ZONE_REST, ZONE_ACCEL, ZONE_CONST, ZONE_DECEL = 0, 1, 2, 3
AXES = ("x", "y", "l")


def _segments(zone: np.ndarray, transition: np.ndarray):
    """Per transition index: sample ranges of its zones and of the dwell after it."""
    out = {}
    for n in np.unique(transition):
        n = int(n)
        samples = np.where(transition == n)[0]
        zones = zone[samples]
        seg = {}
        for z in (ZONE_ACCEL, ZONE_CONST, ZONE_DECEL, ZONE_REST):
            idx = samples[zones == z]
            if idx.size:
                seg[z] = (int(idx[0]), int(idx[-1]))
        out[n] = (int(samples[0]), int(samples[-1]), seg)
    return out


def compute(results: Results, g: float = 9.81) -> dict:
    """Metrics of a run of the crane system: swing, positioning, tracking, voltages, observer."""
    r = results
    n = r.data.shape[0] - 1                               # samples 0..n-1
    h = float(r.meta.get("step_size", 0.01))
    zone = r["planner.zone"][1:].astype(int)              # zone of sample k
    transition = r["planner.transition"][1:].astype(int)
    plant = {a: r[f"plant.{a}"] for a in AXES}
    ref = {a: r[f"planner.{a}_ref"] for a in AXES}
    theta = {a: r[f"plant.theta_{a}"] for a in ("x", "y")}
    omega = {a: r[f"plant.omega_{a}"] for a in ("x", "y")}
    swing = np.maximum(np.abs(theta["x"]), np.abs(theta["y"]))
    moving = zone != ZONE_REST
    # tracking error of sample k: d_ref(k) - d(t_k)
    err = {a: ref[a][1:] - plant[a][:-1] for a in AXES}
    metrics: dict = {
        "simulated_time_s": float(r.time[-1] - r.time[0]),
        "steps": int(r.steps),
        "complete": bool(r.complete),
        "peak_swing_deg": float(np.degrees(swing.max())),
        "peak_swing_x_deg": float(np.degrees(np.abs(theta["x"]).max())),
        "peak_swing_y_deg": float(np.degrees(np.abs(theta["y"]).max())),
        "rms_tracking_error_mm": {a: float(1e3 * np.sqrt(np.mean(err[a] ** 2))) for a in AXES},
        "rms_tracking_error_moving_mm": {a: float(1e3 * np.sqrt(np.mean(err[a][moving] ** 2))) if moving.any()
                                         else 0.0 for a in AXES},
        "max_tracking_error_moving_mm": {a: float(1e3 * np.abs(err[a][moving]).max()) if moving.any()
                                         else 0.0 for a in AXES},
        "max_abs_u_V": {a: float(np.abs(r[f"controller.u_{a}"][1:]).max()) for a in AXES},
    }
    # swing observer: prediction for t_k+1 against the true and the encoder angle at t_k+1
    obs_true, obs_enc, obs_rate = [], [], []
    for a in ("x", "y"):
        est = r[f"controller.theta_{a}_est"][1:]
        obs_true.append(np.abs(est - theta[a][1:]).max())
        obs_enc.append(np.abs(est - r[f"plant.theta_{a}_meas"][1:]).max())
        obs_rate.append(np.abs(r[f"controller.omega_{a}_est"][1:] - omega[a][1:]).max())
    # skip the first samples: the observer starts from theta_meas(0) with zero rate
    metrics["max_swing_observer_error_deg"] = float(np.degrees(max(obs_true)))
    metrics["max_swing_observer_error_vs_encoder_deg"] = float(np.degrees(max(obs_enc)))
    metrics["max_swing_rate_observer_error_deg_s"] = float(np.degrees(max(obs_rate)))
    per = []
    l_now = plant["l"]
    for index, (first, last, seg) in sorted(_segments(zone, transition).items()):
        item = {"transition": index, "start_s": first * h}
        rows = slice(first, last + 2)
        item["peak_swing_deg"] = float(np.degrees(swing[rows].max()))
        if ZONE_DECEL in seg:
            end = seg[ZONE_DECEL][1] + 1                   # first sample after the zone: at the goal
            item["end_s"] = end * h
            item["end_error_mm"] = {a: float(1e3 * (plant[a][end] - ref[a][min(end + 1, n)])) for a in AXES}
            item["end_error_xy_mm"] = math.hypot(item["end_error_mm"]["x"], item["end_error_mm"]["y"])
            item["t_b_replanned_s"] = float(r["planner.t_b_replan"][seg[ZONE_DECEL][0] + 1])
            item["replan_branch"] = int(r["planner.replan_branch"][seg[ZONE_DECEL][0] + 1])
        if ZONE_REST in seg:
            end = seg[ZONE_REST][1] + 1
            item["dwell_end_s"] = end * h
            item["dwell_end_error_mm"] = {a: float(1e3 * (plant[a][end] - ref[a][min(end, n)])) for a in AXES}
            item["dwell_end_error_xy_mm"] = math.hypot(item["dwell_end_error_mm"]["x"],
                                                       item["dwell_end_error_mm"]["y"])
        if ZONE_CONST in seg:
            row = seg[ZONE_CONST][1] + 1                   # state at the end of the constant zone
            w = math.sqrt(g / l_now[row])
            amp = [math.hypot(theta[a][row], omega[a][row] / w) for a in ("x", "y")]
            item["swing_amplitude_end_constant_deg"] = float(np.degrees(max(amp)))
        per.append(item)
    metrics["transitions"] = per
    ends = [t["end_error_xy_mm"] for t in per if "end_error_xy_mm" in t]
    metrics["max_end_of_transition_error_mm"] = float(max(ends)) if ends else None
    amps = [t["swing_amplitude_end_constant_deg"] for t in per if "swing_amplitude_end_constant_deg" in t]
    metrics["max_swing_amplitude_end_constant_deg"] = float(max(amps)) if amps else None
    metrics["replan_count"] = int(r["planner.replan_count"][-1])
    metrics["wall_time_s"] = float(r.wall_time)
    startup = r.meta.get("startup_s")
    metrics["startup_s"] = float(startup) if startup is not None else None
    # the cost of stepping alone: loading and initializing the FMUs is paid once per run
    stepping = r.wall_time - (startup or 0.0)
    metrics["us_per_step"] = float(1e6 * stepping / max(1, r.steps))
    metrics["real_time_factor"] = float(metrics["simulated_time_s"] / r.wall_time) if r.wall_time > 0 else None
    return metrics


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
    """
    r = results
    n = r.data.shape[0] - 1
    if n < 1:
        return {"settling_time_s": None, "per_transition": [], "residual_swing_deg": None}
    h = float(r.meta.get("step_size", 0.01))
    zone = r["planner.zone"][1:].astype(int)
    transition = r["planner.transition"][1:].astype(int)
    w = np.sqrt(g / r["plant.l"])
    amp = np.degrees(np.maximum(np.hypot(r["plant.theta_x"], r["plant.omega_x"] / w),
                                np.hypot(r["plant.theta_y"], r["plant.omega_y"] / w)))
    x, y, x_ref, y_ref = r["plant.x"], r["plant.y"], r["planner.x_ref"], r["planner.y_ref"]
    per, residual = [], []
    for _index, (_first, _last, seg) in sorted(_segments(zone, transition).items()):
        if ZONE_DECEL not in seg or ZONE_REST not in seg or seg[ZONE_REST][0] < seg[ZONE_DECEL][1]:
            continue
        start, end = seg[ZONE_DECEL][1] + 1, seg[ZONE_REST][1] + 1      # plant rows
        rows = np.arange(start, end + 1)
        ref_rows = np.minimum(rows + 1, n)                              # sample k's reference is row k+1
        err_mm = 1e3 * np.hypot(x[rows] - x_ref[ref_rows], y[rows] - y_ref[ref_rows])
        ok = err_mm <= position_mm
        if swing_deg is not None:
            ok &= amp[rows] <= swing_deg
        residual.append(float(amp[end]))
        if not ok[-1]:
            per.append(None)
            continue
        bad = np.flatnonzero(~ok)
        per.append(float((bad[-1] + 1) * h) if bad.size else 0.0)
    settled = bool(per) and all(t is not None for t in per)
    return {"settling_time_s": max(per) if settled else None, "per_transition": per,
            "residual_swing_deg": max(residual) if residual else None}
