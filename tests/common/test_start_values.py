"""Every required input's start value is what its producer outputs after initialization.

Some hosts take an input's declared start value for the first step instead of the producer's
initial output (sofirpy does).  With starts that differ from the producers' outputs, the
controller's first sample would see the trolley at 0 while the plan starts at 0.05 m: a
voltage kick and a swing transient that no host passing the outputs on shows.  The starts come
from ``cranefmi.experiment``; this checks them against an actual initialization of the
producers' FMUs, in both FMI versions: the start values declared in each build's model
description against its own catalogue's producers.  An optional input starts at 0, the value it keeps for a whole run when
nothing feeds it.
"""
import importlib

import pytest
from fmpy import read_model_description

from cranefmi import contract
from cranefmi.experiment import CONTROLLER_INPUT_STARTS
from orchestration.crane.fmus import CATALOGUE, ROLE_KEYS
from tests.helpers.catalogue import KEYS, rows, table


def _role(key: str) -> str:
    """The contract role of catalogue entry ``key`` (its variable table's ``ROLE``)."""
    return importlib.import_module(f"{CATALOGUE[key].package}.variables").ROLE


@pytest.fixture(scope="module")
def initial_outputs(build_each):
    """{role: {output: value}} of the paper's FMU of each role, initialized at the defaults."""
    from orchestration.cosim.fmu import FmuInstance

    out = {}
    for role, key in ROLE_KEYS.items():
        inst = FmuInstance(build_each(key), f"start-{role}")
        try:
            inst.initialize()
            out[role] = {v.name: inst.get(v.name) for v in rows(key, "output")}
            assert not inst.errors()
        finally:
            inst.close()
    return out


def _declared_starts(path) -> dict:
    """{input: start value} as the model description of the FMU at ``path`` declares them."""
    return {v.name: float(v.start) for v in read_model_description(str(path)).modelVariables
            if v.causality == "input"}


@pytest.mark.parametrize("key", KEYS)
def test_every_fed_input_starts_at_its_producers_initial_output(build_each, initial_outputs, key):
    declared = _declared_starts(build_each(key))
    assert declared == {v.name: float(v.start) for v in rows(key, "input")}
    checked = 0
    for v in rows(key, "input"):
        signal = contract.signal(v.name) if contract.is_signal(v.name) else None
        if signal is None or signal.producer == contract.SCENARIO:
            continue
        produced = initial_outputs[signal.producer][v.name]
        if signal.required:
            assert v.start == produced, f"{key}.{v.name} starts at {v.start!r}, {signal.producer} outputs {produced!r}"
        else:
            assert v.start == 0, f"{key}.{v.name}: an optional input starts at 0, not {v.start!r}"
        checked += 1
    assert checked == len([v for v in rows(key, "input") if v.name not in ("f_wind_x", "f_wind_y")])


def test_the_controllers_starts_are_the_experiments(initial_outputs):
    for key in KEYS:
        if _role(key) == "controller":
            starts = {v.name: v.start for v in table(key) if v.causality == "input"}
            assert starts == CONTROLLER_INPUT_STARTS, key
    # the values themselves: the load at rest at Table 2's start; the planner's first commands
    # (not 0) are optional, so a controller fed by a planner without them sees 0
    assert CONTROLLER_INPUT_STARTS["x_meas"] == initial_outputs["plant"]["x_meas"] == 0.05
    assert CONTROLLER_INPUT_STARTS["x_ref"] == initial_outputs["planner"]["x_ref"] == 0.05
    assert initial_outputs["planner"]["a_x_cmd"] != 0.0 == CONTROLLER_INPUT_STARTS["a_x_cmd"]
