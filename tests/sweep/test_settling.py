"""The settling time of ``orchestration.analysis.settling``, one definition for the sweep (from the end of
the decelerating zone) and the benchmark (from the start of the move): on hand-made records and on two runs."""
import math

import numpy as np
import pytest

from orchestration.analysis import ZONE_CONST, ZONE_DECEL, ZONE_REST, settled_after, settling, settling_time
from orchestration.cosim.master import Master
from orchestration.cosim.results import Results
from orchestration.crane.scenarios import paper_case

H = 0.01


def record(err_mm, theta_deg=0.0, l=0.5, decel=20):
    """One transition: a constant-zone sample, ``decel - 1`` decelerating ones, then a dwell of
    len(err_mm) - 1 samples.

    Row r of the plant is at t_r; the end of the decelerating zone is row ``decel`` and the end
    of the dwell row n; ``err_mm[j]`` is the X error of plant row decel + j against the goal
    (the reference).  The swing is a still pendulum at ``theta_deg`` (amplitude theta_deg)."""
    n = decel + len(err_mm) - 1               # samples 0..n-1 -> rows 0..n
    zone = np.array([ZONE_CONST] + [ZONE_DECEL] * (decel - 1) + [ZONE_REST] * (n - decel))
    rows = n + 1
    x = np.zeros(rows)
    x[decel:decel + len(err_mm)] = 1e-3 * np.asarray(err_mm, float)
    theta = np.full(rows, math.radians(theta_deg))
    cols = {"planner.zone": np.r_[0, zone], "planner.transition": np.ones(rows), "plant.x": x,
            "plant.y": np.zeros(rows), "planner.x_ref": np.zeros(rows), "planner.y_ref": np.zeros(rows),
            "plant.l": np.full(rows, l), "plant.theta_x": theta, "plant.omega_x": np.zeros(rows),
            "plant.theta_y": np.zeros(rows), "plant.omega_y": np.zeros(rows)}
    return Results(time=H * np.arange(rows), columns=list(cols), data=np.column_stack(list(cols.values())),
                   complete=True, wall_time=0.0, steps=rows - 1, meta={"step_size": H})


def test_time_until_the_error_stays_within_the_band():
    # above 1 mm for the first 3 samples, back in, out once more at sample 6, then in for good
    err = [3.0, 2.0, 1.5, 0.5, 0.2, 0.9, 1.2, 0.8, 0.1, 0.1, 0.1]
    s = settling(record(err))
    assert s["per_transition"] == [pytest.approx(7 * H)]
    assert s["settling_time_s"] == pytest.approx(7 * H)
    assert settling(record([0.5] * 11))["settling_time_s"] == 0.0       # at the goal on time
    assert settling(record(err), position_mm=2.5)["settling_time_s"] == pytest.approx(1 * H)


def test_never_settled_when_the_last_dwell_sample_is_outside():
    s = settling(record([0.1] * 10 + [1.5]))
    assert s["per_transition"] == [None] and s["settling_time_s"] is None


def test_swing_band_is_optional_and_the_residual_swing_is_reported():
    s = settling(record([0.1] * 11, theta_deg=0.7))
    assert s["settling_time_s"] == 0.0
    assert s["residual_swing_deg"] == pytest.approx(0.7)
    assert settling(record([0.1] * 11, theta_deg=0.7), swing_deg=0.5)["settling_time_s"] is None
    assert settling(record([0.1] * 11, theta_deg=0.3), swing_deg=0.5)["settling_time_s"] == 0.0


def test_settled_after_counts_the_rows_before_the_last_time_out():
    assert settled_after(np.array([True, True]), H) == 0.0
    assert settled_after(np.array([False, True, False, True, True]), 0.5) == 1.5     # out last at row 2
    assert settled_after(np.array([True, True, False]), H) is None                  # out at the last row


def test_one_definition_from_any_start():
    err = [3.0, 2.0, 1.5, 0.5, 0.2, 0.9, 1.2, 0.8, 0.1, 0.1, 0.1]
    r = record(err, decel=20)
    last = 20 + len(err) - 1
    # from the end of the decelerating zone (row 20), as settling() measures it: out last at row 26
    assert settling_time(r, 20, last, 1.0) == pytest.approx(7 * H)
    # from an earlier row (the benchmark counts from the move's start): the rows before 20 are at
    # the goal, so the same last time out is 7 + 20 - 5 rows later
    assert settling_time(r, 5, last, 1.0) == pytest.approx(22 * H)
    assert settling_time(r, 27, last, 1.0) == 0.0
    assert settling_time(record(err + [1.5]), 20, last + 1, 1.0) is None


def test_the_swing_band_needs_the_amplitude():
    r = record([0.1] * 11, theta_deg=0.7)
    amp = np.full(r.data.shape[0], 0.7)
    amp[:25] = 0.9                             # the swing decays into the band at row 25
    assert settling_time(r, 20, 30, 1.0, swing_deg=0.8, amplitude_deg=amp) == pytest.approx(5 * H)
    assert settling_time(r, 20, 30, 1.0, swing_deg=0.6, amplitude_deg=amp) is None
    with pytest.raises(ValueError):
        settling_time(r, 20, 30, 1.0, swing_deg=0.8)


@pytest.fixture(scope="module")
def runs(fmus):
    out = {}
    for scenario in ("I", "III"):
        cfg = paper_case("fast", scenario, fmus=fmus)
        cfg.parameters = {"planner": {"repetitions": 1}}
        out[scenario] = Master(cfg).run()
    return out


def test_paper_cases(runs):
    # III lands within 0.1 mm and stays; I sticks 1.4-1.6 mm away (friction left to the feedback)
    s = settling(runs["III"])
    assert s["per_transition"] == [0.0, 0.0] and s["settling_time_s"] == 0.0
    assert 0.5 < s["residual_swing_deg"] < 2.0
    assert settling(runs["I"])["settling_time_s"] is None
    assert settling(runs["I"], position_mm=2.0)["settling_time_s"] == 0.0
