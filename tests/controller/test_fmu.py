"""CraneController.fmu through fmpy: model description, equality with the core, refusals."""
import math

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from controller_fmu.design import ControllerParameters
from controller_fmu.model import ControllerModel
from controller_fmu.variables import INPUTS, L_MEAS_START, OUTPUTS
from orchestration.cosim.fmu import ERROR, OK, WARNING

from . import paper

H = paper.T_S
CONTRACT_INPUTS = {"x_meas", "y_meas", "l_meas", "theta_x_meas", "theta_y_meas", "x_ref", "v_x_ref", "y_ref",
                   "v_y_ref", "l_ref", "v_l_ref", "a_x_cmd", "a_y_cmd", "a_l_cmd"}
CONTRACT_OUTPUTS = {"u_x", "u_y", "u_l", "theta_x_est", "omega_x_est", "theta_y_est", "omega_y_est"}
LOGGING_OUTPUTS = {"x_est", "v_x_est", "y_est", "v_y_est", "l_est", "v_l_est", "u_ff_x", "u_ff_y", "u_ff_l",
                   "f_d_hat_x", "f_d_hat_y", "f_d_hat_l"}


@pytest.fixture
def controller(instances):
    """``controller(name)`` -> a fresh instance of the controller FMU, closed after the test."""
    return lambda name="controller": instances("controller", name)


def test_validates_clean(build):
    assert validate_fmu(str(build("controller"))) == []


def test_model_description_carries_the_contract_units_and_defaults(build):
    md = read_model_description(str(build("controller")))
    by_name = {v.name: v for v in md.modelVariables}
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}
    outputs = {v.name for v in md.modelVariables if v.causality == "output"}
    assert inputs == CONTRACT_INPUTS
    assert CONTRACT_OUTPUTS | LOGGING_OUTPUTS <= outputs
    units = {u.name for u in md.unitDefinitions}
    for v in md.modelVariables:
        assert v.description, v.name
        if v.type == "Real":
            assert v.unit in units, v.name
    for name in ("u_x", "u_ff_l"):
        assert by_name[name].unit == "V"
    assert by_name["theta_x_est"].unit == "rad" and by_name["omega_y_est"].unit == "rad/s"
    assert by_name["f_d_hat_x"].unit == "N.m" and by_name["a_x_cmd"].unit == "m/s2"
    assert by_name["k1_x"].unit == "V/m" and by_name["k2_x"].unit == "V.s/m" and by_name["l2_y"].unit == "1/s"
    assert by_name["u_x"].variability == "discrete"
    # the paper's values are the start values
    assert float(by_name["T_s"].start) == 0.01 and float(by_name["u_max"].start) == 24.0
    assert float(by_name["k1_y"].start) == 25.9e2 and float(by_name["l2_l"].start) == 29.7e-2
    assert float(by_name["l2_theta_x"].start) == 25.0 and float(by_name["m"].start) == 0.8
    assert float(by_name["J_ex"].start) == 75e-4 and float(by_name["B_el"].start) == 24.5e-2
    assert by_name["feedforward"].type == "Boolean" and by_name["feedforward"].start in ("true", True)
    # FMI bounds are inclusive: l_meas > 0 and |theta_meas| < pi/2 are stated in the description only
    assert by_name["theta_x_meas"].max is None and "valid range (-pi/2, pi/2) rad" in by_name["theta_x_meas"].description
    assert by_name["l_meas"].min is None and "valid range (0, inf) m" in by_name["l_meas"].description
    assert by_name["T_s"].min is None and float(by_name["B_ex"].min) == 0.0


def input_sequence(rng, n):
    """Inputs of a moving crane with some noise, as lists in INPUTS order."""
    rows = []
    for k in range(n):
        t = k * H
        v = {
            "x_meas": 0.3 + 0.05 * t + 1e-4 * rng.normal(), "y_meas": 0.2 - 0.02 * t, "l_meas": 0.4 + 0.01 * t,
            "theta_x_meas": 0.03 * math.sin(6.9 * t), "theta_y_meas": -0.02 * math.sin(7.1 * t),
            "x_ref": 0.3 + 0.05 * t, "v_x_ref": 0.05, "y_ref": 0.2 - 0.02 * t, "v_y_ref": -0.02,
            "l_ref": 0.4 + 0.01 * t, "v_l_ref": 0.01 if k % 50 else 0.0,
            "a_x_cmd": 0.1 * math.cos(t), "a_y_cmd": -0.1, "a_l_cmd": 0.0,
        }
        rows.append([v[name] for name in INPUTS])
    return rows


def drive_and_compare(inst, core, rows, h=H, t0=0.0):
    in_vrs = [inst.vr(n) for n in INPUTS]
    out_vrs = [inst.vr(n) for n in OUTPUTS]
    t = t0
    for row in rows:
        inst.fmu.setReal(in_vrs, row)
        assert inst.status_of("doStep", t, h) == OK
        core.step(h, row)
        assert inst.fmu.getReal(out_vrs) == list(core.outputs())
        t += h
    return t


@pytest.mark.parametrize("feedforward", [True, False])
def test_fmu_output_is_the_core_output(controller, feedforward):
    inst = controller()
    inst.initialize(feedforward=feedforward, m=1.1)
    core = ControllerModel(ControllerParameters.paper(feedforward=feedforward, m=1.1))
    rng = np.random.default_rng(1)
    rows = input_sequence(rng, 300)
    drive_and_compare(inst, core, rows)
    assert core.samples == 300
    assert inst.get("u_ff_x") != 0.0 if feedforward else inst.get("u_ff_x") == 0.0


def test_multi_sample_step_through_fmi(controller):
    inst = controller()
    inst.initialize()
    core = ControllerModel(ControllerParameters.paper())
    rows = input_sequence(np.random.default_rng(2), 40)
    drive_and_compare(inst, core, rows, h=3 * H)
    assert core.samples == 120


def test_initialization_shows_the_observer_start(controller):
    """Before the first doStep the estimates are xi_hat(0) = [theta_meas, 0], s_hat(0) = [d_meas, 0]."""
    inst = controller()
    inst.initialize(theta_x_meas=0.04, x_meas=0.25, l_meas=0.6)
    assert inst.get("theta_x_est") == 0.04 and inst.get("omega_x_est") == 0.0
    assert inst.get("x_est") == 0.25 and inst.get("l_est") == 0.6
    assert inst.get("u_x") == 0.0


def test_two_instances_are_independent(controller):
    a, b = controller("a"), controller("b")
    a.initialize()
    b.initialize(k1_x=10.0e2, feedforward=False)
    core_a = ControllerModel(ControllerParameters.paper())
    core_b = ControllerModel(ControllerParameters.paper(k1_x=10.0e2, feedforward=False))
    rows = input_sequence(np.random.default_rng(3), 120)
    other = input_sequence(np.random.default_rng(4), 120)
    t = 0.0
    for row_a, row_b in zip(rows, other):      # interleaved, different inputs and parameters
        drive_and_compare(a, core_a, [row_a], t0=t)
        drive_and_compare(b, core_b, [[v + 1e-3 for v in row_b]], t0=t)
        t += H
    assert a.get("u_x") != b.get("u_x")


def _refused(inst, status, *words):
    assert status == ERROR
    text = " ".join(inst.errors())
    for word in words:
        assert word in text, (word, text)


def test_unstable_gains_are_refused_at_initialization(controller):
    inst = controller()
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()
    inst.set(k1_y=-500.0)
    status = inst.status_of("exitInitializationMode")
    A, B, W, C, K, L = paper.matrices("y")
    eig = np.linalg.eigvals(A - B @ np.array([[-500.0, paper.TABLE_3["y"]["K"][1]]]))
    radius = max(abs(eig))
    _refused(inst, status, "axis y", "A-B*K", f"{radius:.6g}")
    # a doStep after the refusal is refused too, and the host survives
    assert inst.status_of("doStep", 0.0, H) == ERROR
    fresh = controller("fresh")
    fresh.initialize()
    assert fresh.status_of("doStep", 0.0, H) == OK


def test_unstable_swing_observer_is_refused(controller):
    inst = controller()
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()
    inst.set(l1_theta_x=2.5)
    _refused(inst, inst.status_of("exitInitializationMode"), "swing observer theta_x", "A_O-L_O*C_O")


def test_a_step_size_not_above_zero_is_refused_and_any_other_is_sample_and_hold(controller):
    inst = controller()
    inst.initialize()
    assert inst.status_of("doStep", 0.0, H) == OK
    u_before = inst.get("u_l")
    _refused(inst, inst.status_of("doStep", H, 0.0), "step size must be > 0", "nothing changed")
    assert inst.get("u_l") == u_before            # the refused step changed nothing
    assert inst.status_of("doStep", H, 0.015) == OK       # (0.01, 0.025]: the sample at 0.02
    assert inst.status_of("doStep", 0.025, 0.004) == OK   # (0.025, 0.029]: no sample, the outputs hold
    fresh = controller("fresh")
    fresh.initialize()
    assert fresh.status_of("doStep", 0.0, 2 * H) == OK


# -- inputs: stored at any time, checked by the step that uses them ---------------------------------
def _step_refused_naming(inst, t, *words):
    before = inst.get_many(OUTPUTS)
    _refused(inst, inst.status_of("doStep", t, H), f"t = {t:g} s", *words)
    assert inst.get_many(OUTPUTS) == before                 # the refused step changed nothing


@pytest.mark.parametrize("name", ["x_meas", "theta_y_meas", "v_l_ref", "a_x_cmd"])
def test_nan_input_is_stored_and_the_step_refused_until_it_is_valid(controller, name):
    inst, twin = controller("inst"), controller("twin")
    rows = input_sequence(np.random.default_rng(5), 4)
    in_vrs = [inst.vr(n) for n in INPUTS]
    inst.initialize()
    twin.initialize()
    for each in (inst, twin):
        each.fmu.setReal(in_vrs, rows[0])
        assert each.status_of("doStep", 0.0, H) == OK
    assert inst.status_of("setReal", [inst.vr(name)], [math.nan]) == OK and inst.errors() == []
    assert math.isnan(inst.get(name))
    _step_refused_naming(inst, H, f"{name} = nan is not a finite number")
    # a valid value repairs it: the step at the same time goes on, exactly as the twin's
    for k, row in enumerate(rows[1:], start=1):
        for each in (inst, twin):
            each.fmu.setReal(in_vrs, row)
            assert each.status_of("doStep", k * H, H) == OK
    assert inst.get_many(OUTPUTS) == twin.get_many(OUTPUTS)


def test_out_of_range_angle_is_stored_and_the_step_refused(controller):
    inst = controller()
    inst.initialize()
    assert inst.status_of("setReal", [inst.vr("theta_x_meas")], [2.0]) == OK and inst.errors() == []
    _step_refused_naming(inst, 0.0, "theta_x_meas = 2 is outside its valid range (-pi/2, pi/2) rad")
    inst.set(theta_x_meas=math.pi / 2)                      # the open bound itself is outside too
    inst.messages.clear()
    _step_refused_naming(inst, 0.0, "theta_x_meas = pi/2 is outside")
    inst.set(theta_x_meas=0.01)
    assert inst.status_of("doStep", 0.0, H) == OK


def test_zero_placeholders_before_initialization_are_accepted(controller):
    """A host sets every input to 0 before the plant has initialized (fmucontainer, cofmupy).

    Every set is accepted; exitInitializationMode succeeds, showing the start value of l_meas
    for the one input that cannot be used yet (with a warning naming it); the first doStep with
    l_meas = 0 is refused by name, and once the plant's value arrives the same step goes on,
    exactly like a controller that never saw the placeholders.
    """
    inst, clean = controller("inst"), controller("clean")
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()
    assert inst.status_of("setReal", [inst.vr(n) for n in INPUTS], [0.0] * len(INPUTS)) == OK
    assert inst.status_of("exitInitializationMode") == OK and inst.errors() == []
    warnings = [m for s, m in inst.messages if s == WARNING]
    assert len(warnings) == 1 and "l_meas = 0 is outside its valid range (0, inf) m" in warnings[0]
    assert inst.get("l_est") == L_MEAS_START and inst.get("x_est") == 0.0
    _step_refused_naming(inst, 0.0, "l_meas = 0 is outside its valid range (0, inf) m")
    clean.initialize()
    rows = input_sequence(np.random.default_rng(6), 30)
    in_vrs = [inst.vr(n) for n in INPUTS]
    for k, row in enumerate(rows):
        for each in (inst, clean):
            each.fmu.setReal(in_vrs, row)
            assert each.status_of("doStep", k * H, H) == OK
    assert inst.get_many(OUTPUTS) == clean.get_many(OUTPUTS)


def test_nan_before_initialization_is_refused_by_the_first_step(controller):
    inst = controller()
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()
    inst.set(theta_y_meas=math.nan, x_meas=0.3)
    assert inst.status_of("exitInitializationMode") == OK and inst.errors() == []
    assert inst.get("theta_y_est") == 0.0 and inst.get("x_est") == 0.3     # the start value stands in
    _step_refused_naming(inst, 0.0, "theta_y_meas = nan is not a finite number")
    inst.set(theta_y_meas=0.02)
    assert inst.status_of("doStep", 0.0, H) == OK
    assert inst.get("theta_y_est") != 0.0


def test_every_invalid_input_is_named(controller):
    inst = controller()
    inst.initialize()
    inst.set(l_meas=-0.1, a_y_cmd=math.inf, theta_y_meas=-3.0)
    _step_refused_naming(inst, 0.0, "l_meas = -0.1", "a_y_cmd = inf", "theta_y_meas = -3")
