"""CranePlanner.fmu through fmpy: model description, outputs equal to the core, timing, refusals."""
import math

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from orchestration.cosim.fmu import ERROR, OK, WARNING
from planner_fmu.model import Planner, PlannerParameters
from planner_fmu.variables import INPUTS, OUTPUTS, PLAN_OUTPUTS, STEP_OUTPUTS

from .test_replan import SCENARIOS

H = 0.01
CONTRACT_INPUTS = {"theta_x_est", "omega_x_est", "theta_y_est", "omega_y_est"}
CONTRACT_OUTPUTS = {"x_ref", "v_x_ref", "y_ref", "v_y_ref", "l_ref", "v_l_ref", "a_x_cmd", "a_y_cmd", "a_l_cmd",
                    "a_x_ref", "a_y_ref", "a_x_corr", "a_y_corr", "zone", "transition", "t_b_replan", "finished"}


@pytest.fixture
def planner(instances):
    """``planner(name)`` -> a fresh instance of the planner FMU, closed after the test."""
    return lambda name="planner": instances("planner", name)


def test_validates_clean(build):
    assert validate_fmu(str(build("planner"))) == []


def test_model_description_carries_the_contract_units_and_defaults(build):
    md = read_model_description(str(build("planner")))
    by_name = {v.name: v for v in md.modelVariables}
    assert {v.name for v in md.modelVariables if v.causality == "input"} == CONTRACT_INPUTS
    assert CONTRACT_OUTPUTS <= {v.name for v in md.modelVariables if v.causality == "output"}
    units = {u.name for u in md.unitDefinitions}
    for v in md.modelVariables:
        assert v.description, v.name
        if v.type == "Real":
            assert v.unit in units, v.name
        if v.causality == "output":
            assert v.variability == "discrete" and v.initial == "exact", v.name
    assert by_name["x_ref"].unit == "m" and by_name["v_l_ref"].unit == "m/s" and by_name["a_l_cmd"].unit == "m/s2"
    assert by_name["omega_x_est"].unit == "rad/s" and by_name["k_theta_x"].unit == "m/(s.rad)"
    assert by_name["zone"].type == "Integer" and by_name["transition"].type == "Integer"
    assert by_name["finished"].type == "Boolean" and by_name["swing_control"].type == "Boolean"
    # FMI bounds are inclusive: |theta_est| < pi/2 and T_s > 0 are stated in the description only
    assert by_name["theta_x_est"].min is None and by_name["theta_x_est"].max is None
    assert "valid range (-pi/2, pi/2) rad" in by_name["theta_x_est"].description
    assert by_name["T_s"].min is None and "valid range (0, inf) s" in by_name["T_s"].description
    assert float(by_name["dwell"].min) == 0.0 and by_name["trajectory"].max == "1"
    # the paper's values are the start values
    starts = {name: by_name[name].start for name in ("T_s", "v_max", "a_max", "k_theta_x", "k_theta_y", "dwell",
                                                     "x0", "y0", "xf", "yf")}
    assert {k: float(v) for k, v in starts.items()} == {"T_s": 0.01, "v_max": 0.3, "a_max": 0.2, "k_theta_x": 0.17,
                                                       "k_theta_y": 0.17, "dwell": 4.0, "x0": 0.05, "y0": 0.05,
                                                       "xf": 0.5, "yf": 0.5}
    assert by_name["repetitions"].start == "3" and by_name["trajectory"].start == "1"
    assert by_name["swing_control"].start == "true"
    assert md.defaultExperiment.stopTime == "54.0" and md.defaultExperiment.stepSize == "0.01"


def test_outputs_after_initialization_are_sample_zero(planner):
    inst = planner()
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()
    inst.set(omega_x_est=0.1, theta_y_est=0.02)
    inst.fmu.exitInitializationMode()
    core = Planner(PlannerParameters.paper())
    expected = dict(zip(STEP_OUTPUTS, core.initial_outputs(0.0, 0.1, 0.02, 0.0)))
    for name in STEP_OUTPUTS:
        assert inst.get(name) == expected[name], name
    assert inst.get("a_x_corr") == pytest.approx(0.017 / math.cos(0.02))
    assert dict(zip(PLAN_OUTPUTS, (inst.get(n) for n in PLAN_OUTPUTS))) == dict(zip(PLAN_OUTPUTS, core.plan.outputs()))


@pytest.mark.parametrize("name", ["velocity_behind", "both_ahead"])
def test_fmu_outputs_equal_the_core_over_an_experiment(planner, name):
    """Same inputs into the FMU and into the core: every output equal at every step."""
    params, rates, branch, _ = SCENARIOS[name]
    params = dict(params, repetitions=1, dwell=0.5)
    inst = planner()
    inst.initialize(**params)
    core = Planner(PlannerParameters.paper(**params))
    in_vrs = [inst.vr(n) for n in INPUTS]
    real = [inst.vr(n) for n in OUTPUTS if inst.variables[n].type == "Real"]
    ints = [inst.vr(n) for n in OUTPUTS if inst.variables[n].type == "Integer"]
    names_real = [n for n in OUTPUTS if inst.variables[n].type == "Real"]
    names_int = [n for n in OUTPUTS if inst.variables[n].type == "Integer"]
    k = 0
    branches = []
    while not core.done:
        wx, wy = rates(core)
        tx, ty = 0.01 * math.sin(k / 30), -0.008 * math.cos(k / 40)   # angles exercise H_theta^-1
        inst.fmu.setReal(in_vrs, [tx, wx, ty, wy])
        assert inst.status_of("doStep", k * H, H) == OK
        expected = dict(zip(STEP_OUTPUTS, core.step(1, tx, wx, ty, wy)))
        expected.update(zip(PLAN_OUTPUTS, core.plan.outputs()))
        assert dict(zip(names_real, inst.fmu.getReal(real))) == {n: expected[n] for n in names_real}, k
        assert dict(zip(names_int, inst.fmu.getInteger(ints))) == {n: expected[n] for n in names_int}, k
        assert bool(inst.get("finished")) == expected["finished"]
        branches.append(inst.get("replan_branch"))
        k += 1
    # forward transition: the scenario's branch; the return (no injection): no violation
    assert sorted(set(branches), key=branches.index) == [-1, branch, 0]
    assert inst.errors() == []


def test_gauss_seidel_timing(planner):
    """After doStep(t_k) the outputs hold sample k: at k = 300 (t = 3 s) the decelerating zone starts."""
    inst = planner()
    inst.initialize(swing_control=False)
    for k in range(301):
        assert inst.status_of("doStep", k * H, H) == OK
        zone = inst.get("zone")
        assert zone == (1 if k < 200 else 2 if k < 300 else 3), k
    # s_ref(300) is the closed-form sampled LSPB at the boundary t_f - t_b
    assert inst.get("x_ref") == pytest.approx(0.05 + 0.075 * 2.0 * 1.99 / 2 + 0.15 * 1.0, abs=1e-12)
    assert inst.get("a_x_cmd") == pytest.approx(-0.075, abs=1e-12)


def test_finished_rises_after_the_step_that_reaches_the_end(planner):
    inst = planner()
    inst.initialize(repetitions=1, dwell=0.0)       # t_end = 10 s
    assert inst.get("t_end") == 10.0 and not inst.get("finished")
    for k in range(999):
        inst.status_of("doStep", k * H, H)
        assert not inst.get("finished"), k
    assert inst.status_of("doStep", 999 * H, H) == OK
    assert inst.get("finished")


def test_start_time_shifts_the_experiment(planner):
    inst = planner()
    inst.initialize(start_time=100.0, repetitions=1)
    assert inst.get("t_end") == pytest.approx(118.0)
    assert inst.status_of("doStep", 100.0, 2.0) == OK                     # 200 samples at once
    assert inst.status_of("doStep", 102.0, H) == OK
    assert inst.get("zone") == 2


def test_trajectory_selector(planner):
    inst = planner()
    inst.initialize(trajectory=0)
    assert [inst.get(n) for n in ("plan_t_b", "plan_t_f", "plan_l_low", "plan_l_high", "t_end")] == \
        [4.0, 9.0, 0.25, 0.05, 78.0]
    assert inst.get("l_ref") == 0.25
    assert inst.get("plan_v_rx") == pytest.approx(0.09) and inst.get("plan_a_lr") == pytest.approx(0.05)


def test_instances_are_independent(planner):
    a, b = planner("a"), planner("b")
    a.initialize()
    b.initialize(trajectory=0)
    for k in range(50):
        a.status_of("doStep", k * H, H)
    assert b.get("x_ref") == 0.05 and a.get("x_ref") > 0.05
    assert b.status_of("doStep", 0.0, H) == OK


# -- refusals -----------------------------------------------------------------------------------------
REFUSALS = {
    "cruise speed": (dict(xf=1.5), ["v_r", "v_max"]),
    "blend acceleration": (dict(a_max=0.05), ["a_r", "a_max"]),
    "t_b not on samples": (dict(t_b=2.005), ["t_b", "multiple"]),
    "t_b/2 not on samples": (dict(t_b=2.01), ["t_b", "t_b/2"]),
    "t_f not on samples": (dict(t_f=5.003), ["t_f", "multiple"]),
    "dwell not on samples": (dict(dwell=4.005), ["dwell", "multiple"]),
    "t_f < 2 t_b": (dict(t_f=3.0), ["t_f", "2*t_b", "overlap"]),
    "eq. 43 x": (dict(k_theta_x=0.1), ["k_theta_x", "eq. 43"]),
    "eq. 43 y": (dict(k_theta_y=0.14), ["k_theta_y", "eq. 43"]),
    "eq. 43 by hoisting faster": (dict(l_high=0.05), ["k_theta_x", "eq. 43", "0.225"]),
    "rope through the trolley": (dict(l_high=-0.05), ["hoist", "l_high", "<= 0"]),
    "rope length l_low": (dict(l_low=-0.2), ["hoist", "l_low"]),
}


@pytest.mark.parametrize("case", sorted(REFUSALS))
def test_start_up_checks_refuse_with_a_reason(planner, case):
    params, words = REFUSALS[case]
    inst = planner()
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()
    inst.set(**params)
    assert inst.status_of("exitInitializationMode") == ERROR
    (message,) = inst.errors()
    for word in words:
        assert word in message, (case, message)
    # the host survives, and a fresh instance with the paper's values works
    fresh = planner("fresh")
    fresh.initialize()
    assert fresh.status_of("doStep", 0.0, H) == OK


def test_eq43_can_be_overridden_with_a_warning(planner):
    inst = planner()
    inst.initialize(k_theta_y=0.1, enforce_eq43=False)
    assert inst.errors() == []
    warnings = [m for s, m in inst.messages if s == WARNING]
    assert len(warnings) == 1 and "eq. 43" in warnings[0] and "enforce_eq43" in warnings[0]
    assert inst.status_of("doStep", 0.0, H) == OK
    # and swing control off does not need eq. 43 at all
    off = planner("off")
    off.initialize(k_theta_x=0.0, swing_control=False)
    assert off.errors() == [] and off.status_of("doStep", 0.0, H) == OK


@pytest.mark.parametrize("h", [0.0, -H])
def test_a_step_size_not_above_zero_is_refused_and_changes_nothing(planner, h):
    inst = planner()
    inst.initialize()
    before = inst.get("x_ref")
    assert inst.status_of("doStep", 0.0, h) == ERROR
    assert "step size must be > 0" in inst.errors()[-1]
    assert inst.get("x_ref") == before
    assert inst.status_of("doStep", 0.0, H) == OK        # the same instance goes on


@pytest.mark.parametrize("h", [0.015, 0.005, 0.01 * (1 + 1e-6)])
def test_a_step_that_is_not_a_multiple_of_T_s_is_sample_and_hold(planner, h):
    inst = planner()
    inst.initialize()
    t = 0.0
    for _ in range(20):
        assert inst.status_of("doStep", t, h) == OK, inst.errors()
        t += h
    assert not inst.errors()


def test_step_multiple_within_tolerance_is_accepted(planner):
    inst = planner()
    inst.initialize()
    assert inst.status_of("doStep", 0.0, 0.03 * (1 + 1e-12)) == OK
    assert inst.status_of("doStep", 0.03, 0.1) == OK


def test_gap_in_communication_points_is_refused(planner):
    inst = planner()
    inst.initialize()
    assert inst.status_of("doStep", 0.0, H) == OK
    assert inst.status_of("doStep", 0.5, H) == ERROR
    assert "sample 1" in inst.errors()[-1]


def test_bad_parameters_are_refused_at_set(planner):
    inst = planner()
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()
    assert inst.status_of("setReal", [inst.vr("t_b")], [-1.0]) == ERROR
    assert inst.status_of("setInteger", [inst.vr("trajectory")], [2]) == ERROR
    assert inst.status_of("setInteger", [inst.vr("repetitions")], [0]) == ERROR
    assert inst.status_of("setReal", [inst.vr("T_s")], [0.0]) == ERROR
    assert len(inst.errors()) == 4 and "T_s = 0 is outside its valid range (0, inf) s" in inst.errors()[-1]
    # the refused values were not stored: the planner initializes and steps on
    assert inst.status_of("exitInitializationMode") == OK
    assert inst.status_of("doStep", 0.0, H) == OK


def test_bad_inputs_are_stored_and_refused_by_the_step(planner):
    inst, twin = planner("inst"), planner("twin")
    inst.initialize()
    twin.initialize()
    assert inst.status_of("setReal", [inst.vr("theta_x_est")], [1.6]) == OK
    assert inst.status_of("setReal", [inst.vr("omega_y_est")], [float("nan")]) == OK
    assert inst.errors() == []
    before = [inst.get(n) for n in STEP_OUTPUTS]
    assert inst.status_of("doStep", 0.0, H) == ERROR
    (message,) = inst.errors()
    assert message.startswith("t = 0 s") and "theta_x_est = 1.6 is outside its valid range (-pi/2, pi/2) rad" in message
    assert "omega_y_est = nan is not a finite number" in message
    assert [inst.get(n) for n in STEP_OUTPUTS] == before          # nothing changed, still at sample 0
    # valid values repair it: the step at t = 0 goes on, exactly as on an instance that never saw them
    for k in range(50):
        for each in (inst, twin):
            each.set(theta_x_est=0.01, omega_y_est=0.05)
            assert each.status_of("doStep", k * H, H) == OK
    assert [inst.get(n) for n in OUTPUTS] == [twin.get(n) for n in OUTPUTS]


def test_estimates_not_valid_at_initialization_take_their_start_value(planner):
    """Sample 0 after initialization is computed with the start value of an invalid estimate (and a
    warning naming it); the first doStep refuses it, and computes sample 0 again once it is valid."""
    inst = planner()
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()
    inst.set(theta_y_est=math.pi / 2, omega_x_est=0.1)
    assert inst.status_of("exitInitializationMode") == OK and inst.errors() == []
    warnings = [m for s, m in inst.messages if s == WARNING]
    assert len(warnings) == 1 and "theta_y_est = pi/2 is outside its valid range" in warnings[0]
    core = Planner(PlannerParameters.paper())
    assert inst.get("a_x_corr") == core.initial_outputs(0.0, 0.1, 0.0, 0.0)[STEP_OUTPUTS.index("a_x_corr")]
    assert inst.status_of("doStep", 0.0, H) == ERROR and "theta_y_est = pi/2" in inst.errors()[-1]
    inst.set(theta_y_est=0.02)
    assert inst.status_of("doStep", 0.0, H) == OK
    assert inst.get("a_x_corr") == pytest.approx(0.017 / math.cos(0.02))
