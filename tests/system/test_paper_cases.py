"""The paper's experiments end to end on the built FMUs: what section 6.2 reports, as bounds."""
import math

import numpy as np
import pytest

from controller_fmu.design import ControllerParameters
from controller_fmu.model import ControllerModel
from controller_fmu.variables import INPUTS as CONTROLLER_INPUTS
from controller_fmu.variables import OUTPUTS as CONTROLLER_OUTPUTS
from orchestration.cosim.master import Master
from orchestration.crane.scenarios import paper_case

CASES = [(t, s) for t in ("slow", "fast") for s in ("I", "II", "III")]


@pytest.mark.parametrize("trajectory", ["slow", "fast"])
def test_swing_control_cuts_the_swing_where_it_acts(runs, trajectory):
    ii = runs[(trajectory, "II")][1]["max_swing_amplitude_end_constant_deg"]
    iii = runs[(trajectory, "III")][1]["max_swing_amplitude_end_constant_deg"]
    assert iii <= 0.4 * ii, (iii, ii)


def test_fast_peak_swing_of_iii_is_below_i_and_ii(runs):
    peak = {s: runs[("fast", s)][1]["peak_swing_deg"] for s in ("I", "II", "III")}
    assert peak["III"] < peak["I"] and peak["III"] < peak["II"], peak


@pytest.mark.parametrize("trajectory", ["slow", "fast"])
def test_feedforward_positions_within_a_millimetre(runs, trajectory):
    for scenario in ("II", "III"):
        m = runs[(trajectory, scenario)][1]
        assert len(m["transitions"]) == 6
        for t in m["transitions"]:
            assert t["end_error_xy_mm"] <= 1.0, (scenario, t["transition"], t["end_error_xy_mm"])
    # scenario I, reported beside it, is worse: friction is left to the feedback alone
    worst_i = runs[(trajectory, "I")][1]["max_end_of_transition_error_mm"]
    assert worst_i > runs[(trajectory, "II")][1]["max_end_of_transition_error_mm"]


@pytest.mark.parametrize("case", CASES + [("fast", "III", "jacobi")])
def test_voltages_and_swing_observer(runs, case):
    results, m = runs[case]
    assert results.complete
    for axis in "xyl":
        assert np.abs(results[f"controller.u_{axis}"]).max() <= 24.0
    assert m["max_swing_observer_error_deg"] <= 0.2


def test_jacobi_coupling_is_stable_and_positions(runs):
    m = runs[("fast", "III", "jacobi")][1]
    assert m["complete"] and m["max_end_of_transition_error_mm"] <= 1.5


def test_the_run_stops_when_the_experiment_ends(runs):
    for (trajectory, _), (results, m) in ((k, v) for k, v in runs.items() if len(k) == 2):
        t_end = results["planner.t_end"][-1]
        assert results.time[-1] == pytest.approx(t_end, abs=1e-9)
        cycle = {"slow": 2 * (9 + 4), "fast": 2 * (5 + 4)}[trajectory]
        assert t_end == pytest.approx(3 * cycle + sum(t.get("t_b_replanned_s", 0) - {"slow": 4, "fast": 2}[trajectory]
                                                      for t in m["transitions"]), abs=1e-9)


def test_a_second_run_is_identical_to_the_last_bit(runs, fmus):
    first = runs[("fast", "III")][0]
    second = Master(paper_case("fast", "III", fmus=fmus)).run()
    assert first.columns == second.columns
    assert np.array_equal(first.data, second.data)


def _replay_controller(results, feedforward, planner_row_offset):
    """u(k) of the controller core on the inputs the coupling says it saw at sample k.

    Gauss-Seidel: the planner's sample k (row k+1) and the plant at t_k (row k).
    Jacobi: the planner's outputs of the previous step (row k) and the plant at t_k (row k).
    """
    core = ControllerModel(ControllerParameters.paper(feedforward=feedforward))
    n = 400
    u = []
    for k in range(n):
        row = {}
        for name in CONTROLLER_INPUTS:
            source = "plant" if results.has(f"plant.{name}") else "planner"
            r = k if source == "plant" else k + planner_row_offset
            row[name] = results[f"{source}.{name}"][r]
        out = core.step(0.01, [row[name] for name in CONTROLLER_INPUTS])
        u.append([out[CONTROLLER_OUTPUTS.index(f"u_{a}")] for a in "xyl"])
    return np.array(u)


@pytest.mark.parametrize("coupling,offset", [("gauss-seidel", 1), ("jacobi", 0)])
def test_coupling_feeds_the_controller_the_samples_it_should(runs, coupling, offset):
    results = runs[("fast", "III")][0] if coupling == "gauss-seidel" else runs[("fast", "III", "jacobi")][0]
    replay = _replay_controller(results, True, offset)
    recorded = np.stack([results[f"controller.u_{a}"][1:401] for a in "xyl"], axis=1)
    assert np.array_equal(replay, recorded)


def test_first_voltage_is_the_hand_computed_feedforward(runs):
    # k = 0: load at rest, s_ref(0) = s_hat(0), f_d_hat = 0: u_x(0) = (T_s/b1) a_x_cmd(0)
    results = runs[("fast", "III")][0]
    J, B, K, T = 75e-4, 96.3e-3, 14e-4, 0.01
    a1 = math.exp(-B * T / J)
    b1 = K / B * (1 - a1)
    a_cmd = results["planner.a_x_cmd"][1]
    assert a_cmd == pytest.approx(75e-3)
    assert results["controller.u_x"][1] == pytest.approx(T / b1 * a_cmd, rel=1e-12)
