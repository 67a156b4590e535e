"""CraneLqrController.fmu through fmpy: the controller's contract, outputs equal to the core, refusals."""
import math

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from cranefmi import contract
from lqr_controller_fmu.model import LqrController, LqrParameters
from lqr_controller_fmu.variables import INPUTS, OUTPUTS
from orchestration.cosim.fmu import ERROR, OK

H = 0.01


@pytest.fixture
def lqr(instances):
    return lambda name="lqr": instances("lqr_controller", name)


def test_validates_clean_and_declares_the_controllers_contract(build):
    path = build("lqr_controller")
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    assert md.coSimulation.modelIdentifier == "CraneLqrController"
    by_name = {v.name: v for v in md.modelVariables}
    for signal in contract.for_role("controller"):
        v = by_name[signal.name]
        assert v.causality == signal.causality_for("controller") and v.unit == signal.unit, signal.name
    for name in ("q_d", "q_v", "q_theta", "q_omega", "q_d_theta", "r_u"):
        assert by_name[name].causality == "parameter" and by_name[name].min is None, name
    assert float(by_name["T_s"].start) == 0.01 and by_name["n_grid"].type == "Integer"


def test_fmu_outputs_equal_the_core(lqr):
    inst = lqr()
    inst.initialize()
    core = LqrController(LqrParameters.paper())
    in_vrs = [inst.vr(n) for n in INPUTS]
    for k in range(300):
        t = k * H
        values = [0.05 + 0.001 * k, 0.05, 0.2 - 0.0002 * k, 0.01 * math.sin(7 * t), -0.005 * math.sin(9 * t),
                  0.05 + 0.0011 * k, 0.1, 0.05, 0.0, 0.2 - 0.0002 * k, -0.02, 0.05, 0.0, 0.0]
        inst.fmu.setReal(in_vrs, values)
        assert inst.status_of("doStep", t, H) == OK
        core.sample(*values)
        assert inst.fmu.getReal([inst.vr(n) for n in OUTPUTS]) == list(core.outputs()), k
    assert inst.errors() == []


@pytest.mark.parametrize("params, words", [
    ({"q_d_theta": 3e6}, ["q_d_theta", "positive semidefinite"]),
    ({"r_u": -1.0}, ["r_u = -1", "positive definite"]),
    ({"q_theta": -2.0}, ["q_theta = -2"]),
])
def test_weights_that_are_not_positive_semidefinite_are_refused_at_initialization(lqr, params, words):
    inst = lqr()
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()
    inst.set(**params)                        # stored: the weights declare no FMI range
    assert inst.status_of("exitInitializationMode") == ERROR
    message = " ".join(inst.errors())
    for word in words:
        assert word in message, message
