"""The settling time of ``orchestration.analysis.settling``: one rule (``settling_time``), measured by the
sweep as each move's step response (from its start, against its goal) and by the benchmark against the
moving reference: on hand-made records and on two runs."""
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


def move(err_mm, decel=8, track=True):
    """One move of len(err_mm) - 1 samples whose decelerating zone ends at sample ``decel``, then
    its dwell: ``err_mm[r]`` is the trolley's X distance from the goal (x = 0) at plant row r.  With
    ``track`` the reference follows the trolley until the dwell (a perfect tracking: the error
    against the moving reference is 0 throughout)."""
    r = record([0.0] * (len(err_mm) - decel), decel=decel)
    x = 1e-3 * np.asarray(err_mm, float)
    i = r.columns.index
    r.data[:, i("plant.x")] = x
    if track:
        r.data[1:decel + 1, i("planner.x_ref")] = x[:decel]      # sample k's reference is row k+1
    return r


def test_a_move_settles_when_it_stays_within_the_band_of_its_goal():
    # the trolley comes in from 100 mm, is in the band at row 5, out at row 6 (overshoot), in for good at 7
    err = [100.0, 80.0, 50.0, 20.0, 5.0, 0.5, 1.5, 0.8, 0.2, 0.1, 0.1, 0.1]
    s = settling(move(err))
    assert s["per_transition"] == [pytest.approx(7 * H)]
    assert s["settling_time_s"] == pytest.approx(7 * H)
    # the moving reference is tracked perfectly: against it the error is 0 from the first row
    assert settling_time(move(err), 0, len(err) - 1, 1.0) == 0.0
    assert settling(move(err), position_mm=2.0)["settling_time_s"] == pytest.approx(5 * H)
    assert settling(move(err), position_mm=0.15)["settling_time_s"] == pytest.approx(9 * H)


def test_never_settled_when_the_last_dwell_sample_is_outside():
    s = settling(move([100.0, 50.0, 10.0, 1.0, 0.5, 0.2, 0.1, 0.1, 0.1, 1.5]))
    assert s["per_transition"] == [None] and s["settling_time_s"] is None


def test_a_move_that_never_leaves_the_band_has_settled_at_once():
    assert settling(move([0.5] * 12))["settling_time_s"] == 0.0


def test_swing_band_is_optional_and_the_residual_swing_is_reported():
    err = [100.0, 80.0, 50.0, 20.0, 5.0, 0.5, 0.5, 0.5, 0.1, 0.1, 0.1]
    r = move(err)
    r.data[:, r.columns.index("plant.theta_x")] = math.radians(0.7)
    s = settling(r)
    assert s["settling_time_s"] == pytest.approx(5 * H)
    assert s["residual_swing_deg"] == pytest.approx(0.7)
    assert settling(r, swing_deg=0.5)["settling_time_s"] is None
    assert settling(r, swing_deg=0.8)["settling_time_s"] == pytest.approx(5 * H)
    # the swing decays into its band after the trolley: the swing sets the time
    theta = np.full(len(err), 0.3)
    theta[:9] = 0.9
    r.data[:, r.columns.index("plant.theta_x")] = np.radians(theta)
    assert settling(r, swing_deg=0.5)["settling_time_s"] == pytest.approx(9 * H)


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
    # III comes within 1 mm of the goal late in the decelerating zone (the move takes t_f = 5 s) and
    # stays; I sticks 1.4-1.6 mm away (friction left to the feedback)
    s = settling(runs["III"])
    assert all(4.0 < t < 5.0 for t in s["per_transition"]) and s["settling_time_s"] == max(s["per_transition"])
    assert settling(runs["III"], position_mm=10.0)["settling_time_s"] < s["settling_time_s"]
    assert 0.5 < s["residual_swing_deg"] < 2.0
    assert settling(runs["I"])["settling_time_s"] is None
    assert 4.0 < settling(runs["I"], position_mm=2.0)["settling_time_s"] < 9.0
