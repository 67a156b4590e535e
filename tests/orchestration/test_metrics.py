"""``orchestration.analysis`` on hand-made records (:mod:`tests.helpers.results`): every metric from
the columns it needs, the stand-ins when signals are missing, the ``omitted`` list and the printed
summary."""
import math
from dataclasses import replace
from fractions import Fraction

import numpy as np
import pytest

from cranefmi import contract
from orchestration.analysis import METRICS, compute, find_transitions, needs, settling, summary_lines
from orchestration.cosim.master import Master
from orchestration.crane.scenarios import paper_case
from tests.helpers.results import (
    ESTIMATES,
    OFFSET,
    PLANNED,
    TRUE_STATE,
    ZONE,
    ZONES,
    G,
    H,
    N,
    c,
    full,
    record,
    reference,
    results,
    samples_to_rows,
)


def mm(metres):
    return 1e3 * metres


def deg(rad):
    return pytest.approx(math.degrees(rad), rel=1e-15)


# -- the full record ------------------------------------------------------------------------------
def test_full_record_exact_values():
    m = compute(full(), g=G)
    assert m["omitted"] == []
    assert m["simulated_time_s"] == pytest.approx(0.30, abs=1e-15) and m["steps"] == N and m["complete"] is True
    assert m["peak_swing_deg"] == deg(0.5)                          # row 0 counts for the swing
    assert m["peak_swing_x_deg"] == deg(0.5) and m["peak_swing_y_deg"] == deg(0.04)
    assert m["max_abs_u_V"] == {"x": 3.0, "y": 7.5, "l": 12.25}    # row 0's 99 V is not a sample
    assert m["max_swing_observer_error_deg"] == pytest.approx(math.degrees(0.002), rel=1e-12)
    assert m["max_swing_observer_error_vs_encoder_deg"] == pytest.approx(math.degrees(0.002), rel=1e-12)
    assert m["max_swing_rate_observer_error_deg_s"] == pytest.approx(math.degrees(0.05), rel=1e-12)
    # tracking error of sample k = -offset of plant row k (rows 0..29); moving: zones != 0, 17 samples
    for i, a in enumerate("xyl"):
        off = np.array([OFFSET.get(r, (0, 0, 0))[i] for r in range(N)])
        assert m["rms_tracking_error_mm"][a] == pytest.approx(mm(np.sqrt(np.mean(off ** 2))), rel=1e-14)
        assert m["rms_tracking_error_moving_mm"][a] == pytest.approx(mm(abs(off[15]) / math.sqrt(17)), rel=1e-14)
        assert m["max_tracking_error_moving_mm"][a] == mm(abs(off[15]))
    assert m["replan_count"] == 1
    assert m["wall_time_s"] == 0.25 and m["startup_s"] == 0.05
    assert m["us_per_step"] == pytest.approx(1e6 * 0.20 / N, rel=1e-12)
    assert m["real_time_factor"] == pytest.approx(0.30 / 0.25, rel=1e-12)


def test_rms_is_the_correctly_rounded_mean_of_the_squares():
    """The squares' exact sum, divided once: the same bits however the rows are grouped."""
    cols = record()
    rng = np.random.default_rng(7)
    for a in "xyl":
        cols[c(a)] = cols[c(a)] + rng.normal(0.0, 1e-4, N + 1)
    r = results(cols)
    m = compute(r, g=G)
    for a in "xyl":
        squares = (r[c(f"{a}_ref")][1:] - r[c(a)][:-1]) ** 2
        mean = float(sum(Fraction(v) for v in squares.tolist()) / N)
        assert m["rms_tracking_error_mm"][a] == float(1e3 * math.sqrt(mean))


def test_full_record_transitions():
    t1, t2 = compute(full(), g=G)["transitions"]
    assert list(t1) == ["transition", "start_s", "peak_swing_deg", "end_s", "end_error_mm", "end_error_xy_mm",
                        "t_b_replanned_s", "replan_branch", "dwell_end_s", "dwell_end_error_mm",
                        "dwell_end_error_xy_mm", "swing_amplitude_end_constant_deg"]
    assert (t1["transition"], t1["start_s"], t1["end_s"], t1["dwell_end_s"]) == (1, 0.0, 9 * H, 15 * H)
    assert (t2["transition"], t2["start_s"], t2["end_s"], t2["dwell_end_s"]) == (2, 15 * H, 23 * H, 30 * H)
    assert t1["end_error_mm"] == {"x": 0.9765625, "y": -0.244140625, "l": 0.1220703125}
    assert t1["end_error_xy_mm"] == math.hypot(0.9765625, 0.244140625)
    assert t1["dwell_end_error_mm"] == {"x": 0.48828125, "y": 0.244140625, "l": 0.0}
    assert t2["end_error_mm"] == {"x": -0.244140625, "y": 0.9765625, "l": 0.0}
    assert t2["dwell_end_error_mm"] == {"x": 0.0, "y": 0.48828125, "l": -0.244140625}
    assert (t1["t_b_replanned_s"], t1["replan_branch"]) == (2.0, 0)
    assert (t2["t_b_replanned_s"], t2["replan_branch"]) == (2.375, 1)
    # rows first..last+1: transition 1 holds row 0 (0.5 rad), transition 2 rows 15..30
    assert t1["peak_swing_deg"] == deg(0.5) and t2["peak_swing_deg"] == deg(0.04)
    # amplitude sqrt(theta^2 + (omega/w)^2), w = 2: hypot(0.03, 0.04) and hypot(0.04, 0.09)
    assert t1["swing_amplitude_end_constant_deg"] == pytest.approx(math.degrees(0.05), rel=1e-12)
    assert t2["swing_amplitude_end_constant_deg"] == pytest.approx(math.degrees(math.hypot(0.04, 0.09)), rel=1e-12)
    m = compute(full(), g=G)
    assert m["max_end_of_transition_error_mm"] == math.hypot(0.9765625, 0.244140625)
    assert m["max_swing_amplitude_end_constant_deg"] == pytest.approx(math.degrees(math.hypot(0.04, 0.09)), rel=1e-12)


def test_key_order_is_the_published_one():
    assert list(compute(full(), g=G)) == [
        "simulated_time_s", "steps", "complete", "peak_swing_deg", "peak_swing_x_deg", "peak_swing_y_deg",
        "rms_tracking_error_mm", "rms_tracking_error_moving_mm", "max_tracking_error_moving_mm", "max_abs_u_V",
        "max_swing_observer_error_deg", "max_swing_observer_error_vs_encoder_deg",
        "max_swing_rate_observer_error_deg_s", "transitions", "max_end_of_transition_error_mm",
        "max_swing_amplitude_end_constant_deg", "replan_count", "wall_time_s", "startup_s", "us_per_step",
        "real_time_factor", "omitted"]


def test_metric_needs_are_contract_columns():
    for metric in METRICS:
        for column in needs(metric):
            role, _, name = column.partition(".")
            assert contract.column(name) == column, (metric.name, column)
    names = [m.name for m in METRICS]
    assert len(names) == len(set(names))
    assert {m.replaces for m in METRICS if m.replaces} <= set(names)


# -- transitions from the motion --------------------------------------------------------------------
def spans(transitions):
    return [(t.index, t.first, t.last, t.end, t.dwell) for t in transitions]


def test_two_moves_give_two_transitions_with_known_ends():
    expected = [(1, 0, 14, 9, (9, 14)), (2, 15, 29, 23, (23, 29))]
    by_zone, source = find_transitions(full())
    assert source == "zones" and spans(by_zone) == expected
    by_motion, source = find_transitions(results(record(), drop=ZONES))
    assert source == "motion" and spans(by_motion) == expected
    assert all(t.zones == {} for t in by_motion) and by_zone[0].zones == {1: (0, 2), 2: (3, 5), 3: (6, 8), 0: (9, 14)}
    # one zone column is not enough for the zones
    assert find_transitions(results(record(), drop=ZONES[1:]))[1] == "motion"
    assert find_transitions(results(record(), drop=ZONES + [c("v_x_ref")])) == ([], None)


def test_the_hoist_counts_as_motion():
    # the hoist still moves for samples 23-24 after transition 2 stops, and alone for 11-12 in dwell 1
    v_l = np.zeros(N)
    v_l[[11, 12, 23, 24]] = -0.1
    found, _ = find_transitions(results(record(v_l=v_l), drop=ZONES))
    assert spans(found) == [(1, 0, 9, 9, (9, 9)), (2, 10, 14, 13, (13, 14)), (3, 15, 29, 25, (25, 29))]


def test_rounding_noise_is_rest_and_a_run_may_end_moving():
    v_x = reference()["vx"].copy()
    v_x[9:16] = 1e-12                          # a planner's rounding residue during the dwell
    v_x[28:] = 0.25                            # and a third move that the run does not finish
    found, _ = find_transitions(results(record(v_x=v_x), drop=ZONES))
    assert spans(found) == [(1, 0, 14, 9, (9, 14)), (2, 15, 26, 23, (23, 26)), (3, 27, 29, None, None)]
    m = compute(results(record(v_x=v_x), drop=ZONES), g=G)
    assert [("end_s" in t, "dwell_end_s" in t) for t in m["transitions"]] == [(True, True), (True, True),
                                                                             (False, False)]
    assert m["max_end_of_transition_error_mm"] == math.hypot(0.9765625, 0.244140625)


def test_without_zones_the_transitions_come_from_the_reference_velocity():
    m = compute(results(record(), drop=ZONES), g=G)
    full_m = compute(full(), g=G)
    assert m["omitted"] == [
        {"metric": "transitions", "missing": ZONES, "replaced_by": "transitions_from_motion"},
        {"metric": "replanning", "missing": ZONES},
        {"metric": "swing_amplitude", "missing": ZONES},
    ]
    assert "max_swing_amplitude_end_constant_deg" not in m
    # the same transitions: every value that does not need the zones is the same
    zone_only = {"t_b_replanned_s", "replan_branch", "swing_amplitude_end_constant_deg"}
    for got, want in zip(m["transitions"], full_m["transitions"]):
        assert got == {k: v for k, v in want.items() if k not in zone_only}
    for key in ("rms_tracking_error_moving_mm", "max_tracking_error_moving_mm", "max_end_of_transition_error_mm",
                "replan_count", "peak_swing_deg"):
        assert m[key] == full_m[key]


# -- missing signals --------------------------------------------------------------------------------
def test_without_the_true_state_the_encoders_stand_in():
    m = compute(results(record(), drop=TRUE_STATE), g=G)
    theta = [c("theta_x"), c("theta_y")]
    position = [c("x"), c("y"), c("l")]
    assert m["omitted"] == [
        {"metric": "peak_swing", "missing": theta, "replaced_by": "peak_swing_meas"},
        {"metric": "tracking", "missing": position, "replaced_by": "tracking_meas"},
        {"metric": "tracking_moving", "missing": position, "replaced_by": "tracking_moving_meas"},
        {"metric": "swing_observer", "missing": theta},
        {"metric": "swing_observer_rate", "missing": [c("omega_x"), c("omega_y")]},
        {"metric": "transition_peak_swing", "missing": theta, "replaced_by": "transition_peak_swing_meas"},
        {"metric": "end_error", "missing": position, "replaced_by": "end_error_meas"},
        {"metric": "dwell_error", "missing": position, "replaced_by": "dwell_error_meas"},
        {"metric": "swing_amplitude", "missing": theta + [c("omega_x"), c("omega_y"), c("l")]},
    ]
    for key in ("peak_swing_deg", "rms_tracking_error_mm", "max_swing_observer_error_deg",
                "max_swing_rate_observer_error_deg_s", "max_end_of_transition_error_mm",
                "max_swing_amplitude_end_constant_deg"):
        assert key not in m
    assert m["peak_swing_meas_deg"] == deg(0.5)
    assert m["peak_swing_y_meas_deg"] == deg(0.041)
    assert m["max_swing_observer_error_vs_encoder_deg"] == pytest.approx(math.degrees(0.002), rel=1e-12)
    t1, t2 = m["transitions"]
    assert t1["end_error_meas_mm"] == {"x": 0.48828125, "y": 0.0, "l": 0.0}
    assert t2["end_error_meas_mm"] == {"x": 0.0, "y": 0.48828125, "l": 0.0}
    assert t1["dwell_end_error_meas_mm"] == {"x": 0.0, "y": 0.0, "l": 0.0}
    assert m["max_end_of_transition_error_meas_mm"] == 0.48828125
    assert t2["peak_swing_meas_deg"] == deg(0.041)
    assert m["max_tracking_error_moving_meas_mm"] == {"x": 0.0, "y": 0.0, "l": 0.0}    # offsets at rows 9, 23
    assert m["rms_tracking_error_meas_mm"]["x"] == pytest.approx(mm(2 ** -11 / math.sqrt(N)), rel=1e-14)
    assert set(t1) == {"transition", "start_s", "peak_swing_meas_deg", "end_s", "end_error_meas_mm",
                       "end_error_xy_meas_mm", "t_b_replanned_s", "replan_branch", "dwell_end_s",
                       "dwell_end_error_meas_mm", "dwell_end_error_xy_meas_mm"}


def test_without_swing_estimates_the_observer_metrics_are_left_out():
    m = compute(results(record(), drop=ESTIMATES), g=G)
    assert m["omitted"] == [
        {"metric": "swing_observer", "missing": [c("theta_x_est"), c("theta_y_est")]},
        {"metric": "swing_observer_vs_encoder", "missing": [c("theta_x_est"), c("theta_y_est")]},
        {"metric": "swing_observer_rate", "missing": [c("omega_x_est"), c("omega_y_est")]},
    ]
    full_m = compute(full(), g=G)
    assert {k: v for k, v in full_m.items() if "observer" not in k and k != "omitted"} == \
           {k: v for k, v in m.items() if k != "omitted"}


def test_one_estimate_missing_is_enough_to_leave_the_metric_out():
    m = compute(results(record(), drop=[c("omega_y_est")]), g=G)
    assert m["omitted"] == [{"metric": "swing_observer_rate", "missing": [c("omega_y_est")]}]
    assert "max_swing_observer_error_deg" in m


def test_planned_accelerations_are_not_needed_by_any_metric():
    assert compute(results(record(), drop=PLANNED + [c(f"a_{a}_cmd") for a in "xyl"]), g=G) == compute(full(), g=G)


def test_without_the_replanning_outputs():
    m = compute(results(record(), drop=[c("t_b_replan"), c("replan_branch"), c("replan_count")]), g=G)
    assert m["omitted"] == [{"metric": "replanning", "missing": [c("t_b_replan"), c("replan_branch")]},
                            {"metric": "replan_count", "missing": [c("replan_count")]}]
    assert "replan_count" not in m and "t_b_replanned_s" not in m["transitions"][0]
    assert m["transitions"][1]["swing_amplitude_end_constant_deg"] > 0


def test_only_the_required_signals():
    required = {contract.column(s.name) for s in contract.SIGNALS if s.required}
    cols = record()
    m = compute(results(cols, drop=[k for k in cols if k not in required]), g=G)
    assert [e["metric"] for e in m["omitted"] if "replaced_by" not in e] == [
        "swing_observer", "swing_observer_vs_encoder", "swing_observer_rate", "replanning", "swing_amplitude",
        "replan_count"]
    assert [e["replaced_by"] for e in m["omitted"] if "replaced_by" in e] == [
        "peak_swing_meas", "tracking_meas", "tracking_moving_meas", "transitions_from_motion",
        "transition_peak_swing_meas", "end_error_meas", "dwell_error_meas"]
    assert [t["end_s"] for t in m["transitions"]] == [9 * H, 23 * H]
    assert m["max_end_of_transition_error_meas_mm"] == 0.48828125


def test_without_any_reference_velocity_or_zones_nothing_per_transition():
    drop = ZONES + [c(f"v_{a}_ref") for a in "xyl"]
    m = compute(results(record(), drop=drop), g=G)
    assert "transitions" not in m and "max_end_of_transition_error_mm" not in m
    entry = next(e for e in m["omitted"] if e["metric"] == "end_error")
    assert entry == {"metric": "end_error", "missing": drop}
    assert [e["metric"] for e in m["omitted"]] == [
        "tracking_moving", "tracking_moving_meas", "transitions", "transitions_from_motion", "transition_peak_swing",
        "transition_peak_swing_meas", "end_error", "end_error_meas", "replanning", "dwell_error", "dwell_error_meas",
        "swing_amplitude"]
    assert m["rms_tracking_error_mm"] == compute(full(), g=G)["rms_tracking_error_mm"]


def with_load(cols: dict, hook: float) -> dict:
    """``cols`` and the load's centre of mass at ``hook`` [m] below the rope's end (pendulum l + hook)."""
    out = dict(cols)
    L = cols[c("l")] + hook
    tx, ty = cols[c("theta_x")], cols[c("theta_y")]
    out[c("load_x")] = cols[c("x")] + L * np.sin(tx) * np.cos(ty)
    out[c("load_y")] = cols[c("y")] + L * np.sin(ty)
    out[c("load_z")] = -L * np.cos(tx) * np.cos(ty)
    return out


def test_swing_amplitude_takes_the_pendulum_length_from_the_load_position():
    # l = 2 m; the load 1.125 m below the rope's end: L = 3.125 m, w = sqrt(8 / 3.125) = 1.6 rad/s
    # (the rope alone would give w = 2): hypot(0.03, 0.08 / 1.6) and hypot(0.04, 0.18 / 1.6)
    m = compute(results(with_load(record(), 1.125)), g=G)
    t1, t2 = m["transitions"]
    assert t1["swing_amplitude_end_constant_deg"] == pytest.approx(math.degrees(math.hypot(0.03, 0.05)), rel=1e-12)
    assert t2["swing_amplitude_end_constant_deg"] == pytest.approx(math.degrees(math.hypot(0.04, 0.1125)),
                                                                   rel=1e-12)
    # no hook: the load's position gives the rope's length back
    plain = compute(results(with_load(record(), 0.0)), g=G)["transitions"][1]["swing_amplitude_end_constant_deg"]
    assert plain == pytest.approx(math.degrees(math.hypot(0.04, 0.09)), rel=1e-12)
    # the settling's residual swing reads the same length: a swing left at the end of dwell 2
    cols = record()
    end = find_transitions(full())[0][1].dwell[1] + 1
    cols[c("omega_y")] = cols[c("omega_y")].copy()
    cols[c("omega_y")][end] = 0.16
    l_end = cols[c("l")][end]                   # 2 m less the 0.244 mm offset of that row
    assert abs(l_end - 2.0) < 1e-3
    assert settling(results(cols), g=G)["residual_swing_deg"] == pytest.approx(
        math.degrees(0.16 / math.sqrt(G / l_end)), rel=1e-12)
    assert settling(results(with_load(cols, 1.125)), g=G)["residual_swing_deg"] == pytest.approx(
        math.degrees(0.16 / math.sqrt(G / (l_end + 1.125))), rel=1e-12)


# -- settling ---------------------------------------------------------------------------------------
def test_settling_with_and_without_zones():
    # the moves start at samples 0 and 15, 250 mm or more from their goals until rows 8 and 22; rows 9
    # and 23 (the ends) are hypot(0.977, 0.244) = 1.007 mm off, the next rows on the goal, the ends of
    # the dwells 0.546 and 0.488 mm off: settled after 10 and 9 rows, 9 and 8 in a band of 1.01 mm
    want = {"settling_time_s": 10 * H, "per_transition": [10 * H, 9 * H], "residual_swing_deg": 0.0, "missing": []}
    assert settling(full(), g=G) == want
    assert settling(results(record(), drop=ZONES), g=G) == want
    assert settling(full(), position_mm=1.01, g=G)["per_transition"] == pytest.approx([9 * H, 8 * H])
    # a 0.4 mm band: both dwells end outside it
    assert settling(full(), position_mm=0.4, g=G)["per_transition"] == [None, None]


def test_settling_without_the_true_position_or_swing():
    s = settling(results(record(), drop=[c("x")]), g=G)
    assert s == {"settling_time_s": None, "per_transition": [], "residual_swing_deg": 0.0, "missing": [c("x")]}
    s = settling(results(record(), drop=[c("omega_y")]), g=G)
    assert s == {"settling_time_s": 10 * H, "per_transition": [10 * H, 9 * H], "residual_swing_deg": None,
                 "missing": [c("omega_y")]}
    s = settling(results(record(), drop=[c("omega_y")]), swing_deg=1.0, g=G)
    assert s["settling_time_s"] is None and s["per_transition"] == []
    s = settling(results(record(), drop=ZONES + [c("v_y_ref")]), g=G)
    assert s["settling_time_s"] is None and s["missing"] == ZONES + [c("v_y_ref")]


# -- the summary ------------------------------------------------------------------------------------
FULL_SUMMARY = {
    "name": "fast-III", "coupling": "gauss-seidel", "steps": 5400, "simulated_time_s": 54.0, "wall_time_s": 0.5612,
    "startup_s": 0.1049, "us_per_step": 85.93, "real_time_factor": 96.22, "peak_swing_deg": 1.7901,
    "peak_swing_x_deg": 1.7436, "peak_swing_y_deg": 1.7901, "max_swing_amplitude_end_constant_deg": 0.5963,
    "max_end_of_transition_error_mm": 0.07641, "rms_tracking_error_moving_mm": {"x": 0.0626, "y": 0.0357, "l": 0.0503},
    "rms_tracking_error_mm": {"x": 0.0617, "y": 0.0349, "l": 0.0516},
    "max_abs_u_V": {"x": 13.12, "y": 13.008, "l": 19.778}, "max_swing_observer_error_deg": 0.09456,
    "max_swing_observer_error_vs_encoder_deg": 0.12959, "replan_count": 0, "omitted": [], "warnings": [],
}


def test_summary_of_a_full_run_is_the_four_published_lines():
    assert summary_lines(FULL_SUMMARY) == [
        "fast-III: 5400 steps, 54.00 s simulated in 0.56 s, 0.10 s of it loading the FMUs "
        "(96x real time, 85.9 us per step, gauss-seidel)",
        "  peak swing 1.79 deg (x 1.74, y 1.79); swing amplitude at the end of constant zones <= 0.60 deg",
        "  end-of-transition error <= 0.076 mm; RMS tracking error while moving x 0.06, y 0.04, l 0.05 mm",
        "  max |u| x 13.1, y 13.0, l 19.8 V; swing observer error 0.095 deg (vs encoder 0.130 deg); "
        "re-planned zones 0",
    ]


def test_summary_of_a_minimal_run():
    required = {contract.column(s.name) for s in contract.SIGNALS if s.required}
    cols = record()
    m = {"name": "zv", **compute(results(cols, drop=[k for k in cols if k not in required]), g=G)}
    lines = summary_lines(m)
    assert lines[:4] == [
        "zv: 30 steps, 0.30 s simulated in 0.25 s, 0.05 s of it loading the FMUs (1x real time, 6666.7 us per step)",
        "  peak swing (encoder) 28.65 deg (x 28.65, y 2.35)",
        "  end-of-transition error (encoder) <= 0.488 mm; RMS tracking error (encoder) while moving x 0.00, y 0.00, "
        "l 0.00 mm",
        "  max |u| x 3.0, y 7.5, l 12.2 V",
    ]
    assert lines[4] == ("  left out: swing_observer, swing_observer_vs_encoder, swing_observer_rate, replanning, "
                        "swing_amplitude, replan_count (not recorded: controller.theta_x_est, "
                        "controller.theta_y_est, plant.theta_x, plant.theta_y, controller.omega_x_est, "
                        "controller.omega_y_est, plant.omega_x, plant.omega_y, planner.t_b_replan, "
                        "planner.replan_branch, planner.zone, planner.transition, plant.l, planner.replan_count)")
    assert lines[5].startswith("  stand-ins: peak_swing_meas for peak_swing, tracking_meas for tracking, ")
    assert len(lines) == 6


def test_summary_drops_what_is_not_there():
    m = {"name": "x", "steps": 3, "simulated_time_s": 0.03, "max_swing_amplitude_end_constant_deg": None,
         "max_end_of_transition_error_mm": None, "real_time_factor": None,
         "max_swing_observer_error_vs_encoder_deg": 0.25}
    assert summary_lines(m) == ["x: 3 steps, 0.03 s simulated", "  swing observer error vs encoder 0.250 deg"]


def test_settling_skips_a_transition_whose_rest_begins_before_its_decelerating_zone():
    # transition 1 waits two samples before it accelerates: its rest samples 0-1 and 9-14 are one
    # range that begins before the decelerating zone, so only transition 2 is settled
    cols = record()
    zone = list(ZONE)
    zone[0:2] = [0, 0]
    cols[c("zone")] = samples_to_rows(zone)
    s = settling(results(cols), g=G)
    assert s["per_transition"] == [9 * H]                          # from sample 15, as above
    t1 = compute(results(cols), g=G)["transitions"][0]
    assert (t1["end_s"], t1["dwell_end_s"]) == (9 * H, 15 * H)     # the dwell still ends with its rest


# -- our own run ------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def fast_iii(fmus):
    return Master(paper_case("fast", "III", fmus=fmus)).run()


def test_our_run_from_the_motion_has_the_planner_s_transitions(fast_iii):
    """On our planner the fallback finds exactly the zones' transitions, ends and dwells."""
    by_zone, _ = find_transitions(fast_iii)
    no_zones = replace(fast_iii, columns=[k for k in fast_iii.columns if k not in ZONES],
                       data=fast_iii.data[:, [i for i, k in enumerate(fast_iii.columns) if k not in ZONES]])
    by_motion, source = find_transitions(no_zones)
    assert source == "motion" and len(by_zone) == 6
    assert spans(by_motion) == spans(by_zone)
    m, full_m = compute(no_zones), compute(fast_iii)
    assert full_m["omitted"] == []
    for key in ("rms_tracking_error_moving_mm", "max_tracking_error_moving_mm", "max_end_of_transition_error_mm"):
        assert m[key] == full_m[key]
    zone_only = {"t_b_replanned_s", "replan_branch", "swing_amplitude_end_constant_deg"}
    assert m["transitions"] == [{k: v for k, v in t.items() if k not in zone_only} for t in full_m["transitions"]]
    assert settling(no_zones) == settling(fast_iii)
