"""An input is never refused at fmi2Set*: the doStep that would use an invalid value is.

Hosts such as fmu-manipulation-toolbox's fmucontainer and cofmupy set every input (to 0, say)
before the FMU that feeds it has initialized.  For every FMU of the catalogue and every input:

* the value is stored, before, during and after initialization, whatever it is (0, NaN);
* fmi2ExitInitializationMode succeeds (an FMU that computes outputs from its inputs there uses
  the start value of an invalid one, with a warning naming it);
* a doStep while an input is invalid (outside its table's range, or not finite) is refused, with
  a log line that says when and names each invalid input and its valid range; nothing changes;
* once valid values are set, a doStep at the same communication point succeeds.

The inputs, their valid ranges and start values come from each FMU's variable table.
"""
import inspect
import math

import pytest

from orchestration.cosim.fmu import ERROR, OK, WARNING, FmuInstance
from tests.helpers.catalogue import KEYS, rows, slave_class

INPUTS = {role: rows(role, "input") for role in KEYS}
#: the FMUs that compute outputs from their inputs at exitInitializationMode: their slave reads
#: them there through TableSlave.initialization_inputs
PREVIEW = {role for role in KEYS if "initialization_inputs(" in inspect.getsource(slave_class(role))}
H = 0.01


@pytest.fixture(scope="module")
def fmu(build):
    made = {}

    def get(role):
        if role not in made:
            made[role] = FmuInstance(build(role), f"inputs-{role}")
        return made[role]

    yield get
    for inst in made.values():
        inst.close()


def _start(inst):
    inst.messages.clear()
    assert inst.status_of("reset") == OK
    inst.fmu.setupExperiment(startTime=0.0)
    inst.fmu.enterInitializationMode()


def _set(inst, values: dict):
    return inst.status_of("setReal", [inst.vr(n) for n in values], list(values.values()))


def _refused_naming(inst, t, problems):
    before = inst.get_many([v.name for v in inst.md.modelVariables if v.causality == "output" and v.type == "Real"])
    inst.messages.clear()
    assert inst.status_of("doStep", t, H) == ERROR
    (message,) = inst.errors()
    assert message.startswith(f"t = {t:g} s: doStep refused, nothing changed"), message
    for problem in problems:
        assert problem in message, (problem, message)
    after = inst.get_many([v.name for v in inst.md.modelVariables if v.causality == "output" and v.type == "Real"])
    assert after == before


@pytest.mark.parametrize("role", KEYS)
def test_zero_placeholders_before_initialization(fmu, role):
    inst = fmu(role)
    inputs = INPUTS[role]
    _start(inst)
    assert _set(inst, {v.name: 0.0 for v in inputs}) == OK
    assert inst.get_many([v.name for v in inputs]) == [0.0] * len(inputs)
    assert inst.status_of("exitInitializationMode") == OK and inst.errors() == []
    invalid = [v for v in inputs if v.check(0.0) is not None]
    warnings = [m for s, m in inst.messages if s == WARNING]
    # one warning naming each invalid input, from an FMU that reads its inputs there
    expected = [v.check(0.0) for v in invalid] if role in PREVIEW else []
    assert [w.split(": the outputs of initialization")[0] for w in warnings] == expected, warnings
    if invalid:
        _refused_naming(inst, 0.0, [v.check(0.0) for v in invalid])
        assert _set(inst, {v.name: v.start for v in invalid}) == OK
    assert inst.status_of("doStep", 0.0, H) == OK, inst.errors()
    assert inst.status_of("doStep", H, H) == OK, inst.errors()


@pytest.mark.parametrize("role", KEYS)
def test_nan_before_initialization_is_refused_by_the_first_step_by_name(fmu, role):
    for v in INPUTS[role]:
        inst = fmu(role)
        _start(inst)
        assert _set(inst, {v.name: math.nan}) == OK and math.isnan(inst.get(v.name))
        assert inst.status_of("exitInitializationMode") == OK, (v.name, inst.errors())
        warnings = [m for s, m in inst.messages if s == WARNING]
        if role in PREVIEW:
            assert len(warnings) == 1 and f"{v.name} = nan is not a finite number" in warnings[0], warnings
        _refused_naming(inst, 0.0, [f"{v.name} = nan is not a finite number; valid range {v.range_text()}"])
        assert _set(inst, {v.name: v.start}) == OK
        assert inst.status_of("doStep", 0.0, H) == OK, (v.name, inst.errors())


@pytest.mark.parametrize("role", KEYS)
def test_invalid_input_after_initialization_is_refused_by_the_step_and_repaired(fmu, role):
    # invalid for every input (non-finite), for some (0, 2, pi/2: rope length, angles), or harmless
    hostile = (math.nan, math.inf, -math.inf, 0.0, -1.0, 2.0, math.pi / 2, -math.pi / 2, 0.5)
    for v in INPUTS[role]:
        inst = fmu(role)
        _start(inst)
        assert inst.status_of("exitInitializationMode") == OK
        assert inst.status_of("doStep", 0.0, H) == OK
        t = H
        for value in hostile:
            inst.messages.clear()
            assert _set(inst, {v.name: value}) == OK and inst.errors() == []
            problem = v.check(value)
            if problem is not None:
                _refused_naming(inst, t, [problem])
                assert _set(inst, {v.name: v.start}) == OK
            assert inst.status_of("doStep", t, H) == OK, (v.name, value, inst.errors())
            t += H
            assert _set(inst, {v.name: v.start}) == OK
