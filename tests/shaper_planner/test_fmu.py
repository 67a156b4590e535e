"""CraneShaperPlanner.fmu through fmpy: model description, outputs equal to the core, refusals."""

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from orchestration.cosim.fmu import ERROR, OK
from shaper_planner_fmu.model import ShaperParameters, ShaperPlanner
from shaper_planner_fmu.variables import PLAN_OUTPUTS, STEP_OUTPUTS

H = 0.01
CONTRACT = {"x_ref": "m", "v_x_ref": "m/s", "y_ref": "m", "v_y_ref": "m/s", "l_ref": "m", "v_l_ref": "m/s",
            "a_x_cmd": "m/s2", "a_y_cmd": "m/s2", "a_l_cmd": "m/s2", "a_x_ref": "m/s2", "a_y_ref": "m/s2",
            "t_end": "s"}


@pytest.fixture
def shaper(instances):
    return lambda name="shaper": instances("shaper_planner", name)


def test_validates_clean_and_declares_the_planners_contract(build):
    path = build("shaper_planner")
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    assert md.coSimulation.modelIdentifier == "CraneShaperPlanner"
    by_name = {v.name: v for v in md.modelVariables}
    assert not [v for v in md.modelVariables if v.causality == "input"]
    for name, unit in CONTRACT.items():
        assert by_name[name].causality == "output" and by_name[name].unit == unit, name
    assert by_name["zone"].type == by_name["transition"].type == "Integer"
    assert by_name["finished"].type == "Boolean"
    assert by_name["shaper_duration"].unit == "s"
    # the shaper's own parameters declare no range: the core refuses bad values at initialization
    for name in ("shaper", "frequency_mode", "l_design"):
        assert by_name[name].causality == "parameter" and by_name[name].min is None and by_name[name].max is None
    assert by_name["shaper"].start == "0" and by_name["frequency_mode"].start == "0"
    core = ShaperPlanner(ShaperParameters.paper())
    assert float(md.defaultExperiment.stopTime) == pytest.approx(core.t_end)


@pytest.mark.parametrize("params", [{"shaper": 1, "frequency_mode": 1}, {"shaper": 2, "l_design": 0.12}])
def test_fmu_outputs_equal_the_core(shaper, params):
    params = dict(params, repetitions=1, dwell=0.5)
    inst = shaper()
    inst.initialize(**params)
    core = ShaperPlanner(ShaperParameters.paper(**params))
    assert [inst.get(n) for n in PLAN_OUTPUTS] == list(core.shaped.outputs())
    assert [inst.get(n) for n in STEP_OUTPUTS] == list(core.initial_outputs())
    k = 0
    while not core.done:
        assert inst.status_of("doStep", k * H, H) == OK
        expected = dict(zip(STEP_OUTPUTS, core.step(1)))
        assert {n: inst.get(n) for n in STEP_OUTPUTS} == expected, k
        k += 1
    assert inst.get("finished") and k == core.shaped.n_total
    assert inst.errors() == []


@pytest.mark.parametrize("params, words", [
    ({"shaper": 7}, ["shaper = 7"]),
    ({"frequency_mode": -1}, ["frequency_mode = -1"]),
    ({"l_design": -0.2}, ["l_design = -0.2"]),
    ({"shaper": 1, "l_design": 0.35}, ["shaper = 1 (ZVD)", "does not fit"]),
])
def test_bad_parameters_are_refused_at_initialization(shaper, params, words):
    inst = shaper()
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()
    inst.set(**params)                                  # stored: no FMI range to refuse them at set
    assert inst.status_of("exitInitializationMode") == ERROR
    message = " ".join(inst.errors())
    for word in words:
        assert word in message, message


def test_a_step_size_not_above_zero_is_refused_and_any_other_is_sample_and_hold(shaper):
    inst = shaper()
    inst.initialize()
    assert inst.status_of("doStep", 0.0, 0.0) == ERROR
    assert "step size must be > 0" in inst.errors()[-1]
    assert inst.status_of("doStep", 0.0, 0.015) == OK            # (0, 0.015]: the sample at 0.01
    assert inst.status_of("doStep", 0.015, 0.003) == OK          # no sample: the outputs hold
    inst2 = shaper("second")
    inst2.initialize()
    assert inst2.status_of("doStep", 0.0, 1.0) == OK            # 100 samples at once
    assert inst2.status_of("doStep", 1.0, H) == OK
    assert inst2.get("zone") == 1 and inst2.get("x_ref") > 0.05
