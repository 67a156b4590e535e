"""CranePlant.fmu through fmpy: model description, life cycle, errors."""
import math
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from crane_plant_fmu.model import PlantModel, PlantParameters
from crane_plant_fmu.variables import VARIABLES
from orchestration.cosim.fmu import ERROR, OK

H = 0.01
CONTRACT_INPUTS = {"u_x", "u_y", "u_l", "f_wind_x", "f_wind_y"}
CONTRACT_OUTPUTS = {"x_meas", "y_meas", "l_meas", "theta_x_meas", "theta_y_meas", "x", "v_x", "y", "v_y",
                    "l", "v_l", "theta_x", "omega_x", "theta_y", "omega_y", "load_x", "load_y", "load_z"}
CONTRACT_PARAMETERS = {"x0", "y0", "l0", "theta_x0", "theta_y0", "m"}


@pytest.fixture
def plant(instances):
    """``plant(name)`` -> a fresh instance of the plant FMU, closed after the test."""
    return lambda name="plant": instances("plant", name)


def test_validates_clean(build):
    assert validate_fmu(str(build("plant"))) == []


def test_model_description_carries_the_contract_units_and_ranges(build):
    md = read_model_description(str(build("plant")))
    by_name = {v.name: v for v in md.modelVariables}
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}
    outputs = {v.name for v in md.modelVariables if v.causality == "output"}
    params = {v.name for v in md.modelVariables if v.causality == "parameter"}
    assert inputs == CONTRACT_INPUTS
    assert CONTRACT_OUTPUTS <= outputs and CONTRACT_PARAMETERS <= params
    units = {u.name for u in md.unitDefinitions}
    for v in md.modelVariables:
        assert v.description, v.name
        if v.type == "Real" and v.name in CONTRACT_INPUTS | CONTRACT_OUTPUTS:
            assert v.unit in units, v.name
    assert by_name["u_x"].unit == "V" and by_name["f_wind_x"].unit == "N"
    assert by_name["theta_x"].unit == "rad" and by_name["v_x"].unit == "m/s" and by_name["m"].unit == "kg"
    # FMI bounds are inclusive: m > 0 and |theta_x0| < pi/2 are stated in the description, not declared
    assert by_name["m"].min is None and "valid range (0, inf) kg" in by_name["m"].description
    assert by_name["theta_x0"].min is None and by_name["theta_x0"].max is None
    assert "valid range (-pi/2, pi/2) rad" in by_name["theta_x0"].description
    assert float(by_name["B_ex"].min) == 0.0 and float(by_name["max_substep"].max) == 0.1
    # the paper's Table 1 are the start values
    assert float(by_name["J_ex"].start) == 75e-4 and float(by_name["alpha2_l"].start) == 14e-4
    assert float(by_name["m"].start) == 0.8 and int(by_name["encoder_ppr"].start) == 4096
    assert md.defaultExperiment.stepSize == "0.01" or float(md.defaultExperiment.stepSize) == 0.01


def test_fmu_output_is_the_core_output(plant):
    inst = plant()
    inst.initialize(theta_x0=0.1)
    core = PlantModel(PlantParameters.paper(theta_x0=0.1))
    names = [v.name for v in VARIABLES if v.causality == "output"]
    vrs = [inst.vr(n) for n in names]
    for k in range(300):
        u = (6.0 * math.sin(0.03 * k), -4.0, -1.5 if k < 100 else -0.5, 0.1, 0.0)
        inst.fmu.setReal([inst.vr(n) for n in ("u_x", "u_y", "u_l", "f_wind_x", "f_wind_y")], list(u))
        assert inst.status_of("doStep", k * H, H) == OK
        core.set_inputs(*u)
        core.step(H)
        assert inst.fmu.getReal(vrs) == list(core.outputs())


def test_two_instances_have_independent_state(plant):
    a, b, alone = plant("a"), plant("b"), plant("alone")
    a.initialize()
    b.initialize(l0=0.4)
    alone.initialize()
    for k in range(200):
        a.set(u_x=5.0)
        b.set(u_x=-5.0)
        alone.set(u_x=5.0)
        for inst in (a, b, alone):
            assert inst.status_of("doStep", k * H, H) == OK
    assert a.get("x") > 0.1 and b.get("x") < 0.0
    assert a.get("x") == alone.get("x") and a.get("theta_x") == alone.get("theta_x")
    assert b.get("l") != a.get("l")


def test_reset_and_reinitialise_equals_a_fresh_instance(plant):
    used, fresh = plant("used"), plant("fresh")
    used.initialize()
    for k in range(100):
        used.set(u_x=8.0, u_l=-3.0)
        used.status_of("doStep", k * H, H)
    assert used.status_of("reset") == OK
    used.initialize(l0=0.3, theta_y0=0.05)
    fresh.initialize(l0=0.3, theta_y0=0.05)
    for k in range(100):
        for inst in (used, fresh):
            inst.set(u_y=3.0)
            inst.status_of("doStep", k * H, H)
    names = ["x", "y", "l", "theta_x", "theta_y", "x_meas", "energy"]
    assert used.get_many(names) == fresh.get_many(names)


@pytest.mark.parametrize("name,value,fragment", [
    ("m", 0.0, "m = 0 is outside"), ("m", -1.0, "m = -1"), ("l0", 0.0, "l0 = 0"), ("l0", -0.2, "l0"),
    ("theta_x0", math.pi / 2, "theta_x0"), ("theta_y0", -2.0, "theta_y0"), ("m", math.nan, "m = nan"),
    ("J_ex", math.inf, "J_ex = inf"), ("g", -9.81, "g"),
])
def test_bad_parameter_is_an_error_naming_it(plant, name, value, fragment):
    inst = plant()
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()
    assert inst.status_of("setReal", [inst.vr(name)], [value]) == ERROR
    message = inst.errors()[-1]
    assert fragment in message and "valid range" in message
    # nothing was stored, the instance is still usable
    assert inst.status_of("exitInitializationMode") == OK
    assert inst.status_of("doStep", 0.0, H) == OK


def test_nan_input_is_stored_and_the_step_refused_until_it_is_valid(plant):
    """An input is never refused at fmi2SetReal; the doStep that would use a NaN is, and changes nothing."""
    inst, twin = plant("inst"), plant("twin")
    inst.initialize()
    twin.initialize()
    for each in (inst, twin):
        each.set(u_x=6.0)
        assert each.status_of("doStep", 0.0, H) == OK
    assert inst.status_of("setReal", [inst.vr("u_x")], [math.nan]) == OK
    assert math.isnan(inst.get("u_x")) and inst.errors() == []
    before = inst.get_many(["x", "v_x", "x_meas"])
    assert inst.status_of("doStep", H, H) == ERROR
    (message,) = inst.errors()
    assert message.startswith("t = 0.01 s") and "u_x = nan is not a finite number" in message
    assert inst.get_many(["x", "v_x", "x_meas"]) == before        # nothing changed
    # a valid value repairs it: the same step at the same time goes on, as if nothing happened
    inst.set(u_x=6.0)
    for k in range(1, 20):
        for each in (inst, twin):
            assert each.status_of("doStep", k * H, H) == OK
    assert inst.get_many(["x", "v_x", "l", "theta_x", "energy"]) == twin.get_many(["x", "v_x", "l", "theta_x", "energy"])


def test_leaving_the_valid_region_is_an_error_not_nan(plant):
    inst = plant()
    inst.initialize(l0=0.05)
    inst.set(u_l=-24.0)
    statuses = [inst.status_of("doStep", k * H, H) for k in range(300)]
    assert ERROR in statuses
    first = statuses.index(ERROR)
    assert all(s == OK for s in statuses[:first])
    assert "rope length" in inst.errors()[0] and "l > 0" in inst.errors()[0]
    # outputs keep the last valid state, and the instance stays in error until reset
    assert np.isfinite(inst.get_many(["l", "x", "theta_x", "energy"])).all() and inst.get("l") > 0
    assert inst.status_of("doStep", (first + 1) * H, H) == ERROR
    assert inst.status_of("reset") == OK


def test_ships_its_own_package_and_the_status_shim(build):
    with zipfile.ZipFile(build("plant")) as z:
        names = set(z.namelist())
    assert "resources/crane_plant_fmu/model.py" in names and "resources/cranefmi/slave.py" in names
    assert "binaries/linux64/CranePlant.so" in names and "binaries/linux64/CranePlant_pythonfmu.so" in names


def test_l_hook_through_the_fmu(build, plant):
    """l_hook is a parameter in metres with the inclusive minimum 0; the load hangs that much
    below the rope's end, which the hoist's encoder still counts."""
    by_name = {v.name: v for v in read_model_description(str(build("plant"))).modelVariables}
    hook = by_name["l_hook"]
    assert (hook.causality, hook.variability, hook.unit, float(hook.min), float(hook.start)) == \
        ("parameter", "fixed", "m", 0.0, 0.0)
    assert hook.max is None and "centre of mass" in hook.description
    inst = plant()
    inst.initialize(l_hook=0.25, theta_x0=0.1)
    l, l_meas, load_z = inst.get_many(["l", "l_meas", "load_z"])
    assert l == 0.2 and abs(l_meas - 0.2) < 1e-4
    assert load_z == pytest.approx(-(0.2 + 0.25) * math.cos(0.1), rel=1e-15)
    core = PlantModel(PlantParameters.paper(l_hook=0.25, theta_x0=0.1))
    names = [v.name for v in VARIABLES if v.causality == "output"]
    for k in range(100):
        inst.set(u_x=3.0, u_l=-1.5)
        assert inst.status_of("doStep", k * H, H) == OK
        core.set_inputs(3.0, 0.0, -1.5)
        core.step(H)
    assert inst.get_many(names) == list(core.outputs())
    assert inst.status_of("setReal", [inst.vr("l_hook")], [0.3]) == ERROR     # fixed once initialized
