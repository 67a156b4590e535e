"""Faults as scenario inputs, end to end: a gust that forces re-planning, a frozen encoder."""
import pytest

from orchestration.analysis import compute
from orchestration.cosim.config import Schedule
from orchestration.cosim.master import Master
from orchestration.crane.scenarios import paper_case

BRANCH_VMAX = 1


def test_gust_in_the_accelerating_zone_forces_the_vmax_branch_and_the_load_still_lands(fmus):
    cfg = paper_case("fast", "III", fmus=fmus)
    # 4 N against the motion from 0.5 s to the end of the accelerating zone (2 s): the swing
    # control slows the reference so much that the planned decelerating time cannot cover the
    # remaining distance within v_max
    cfg.schedules = [Schedule("plant.f_wind_x", [0.5, 2.0], [-4.0, 0.0])]
    results = Master(cfg).run()
    m = compute(results)
    first = m["transitions"][0]
    assert first["replan_branch"] == BRANCH_VMAX and first["t_b_replanned_s"] > 2.0
    assert first["end_error_xy_mm"] <= 1.0
    assert abs(first["end_error_mm"]["l"]) <= 1.0                      # the hoist lands too
    assert results.complete and m["max_end_of_transition_error_mm"] <= 1.0
    # every later event moved by t_b' - t_b
    assert results.time[-1] == pytest.approx(54.0 + first["t_b_replanned_s"] - 2.0, abs=1e-9)
    assert m["replan_count"] >= 1


def test_an_encoder_freeze_window_is_a_plant_parameter_of_the_scenario(fmus):
    cfg = paper_case("fast", "III", fmus=fmus)
    cfg.parameters["plant"] = {"sensor_fault": 1, "sensor_fault_start": 1.0, "sensor_fault_end": 1.5}
    cfg.stop_when, cfg.stop_time = None, 4.0
    results = Master(cfg).run()
    x_meas, x = results["plant.x_meas"], results["plant.x"]
    window = (results.time >= 1.0 - 1e-9) & (results.time < 1.5 - 1e-9)
    assert len(set(x_meas[window])) == 1 and x[window].max() - x[window].min() > 0.01
    assert abs(x_meas[-1] - x[-1]) < 1e-4                              # resumed after the window
