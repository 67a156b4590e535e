"""The three variable tables declare the contract of their role, and take it from ``cranefmi.contract``.

* every signal that a role produces or consumes is declared, as an output or an input, with the
  contract's unit and type: in the table and in the built model description;
* no variables.py types a contract signal's unit or type again: its rows are made with
  ``contract_input`` / ``contract_output``, which refuse a role that does not consume / produce
  the signal.
"""
import ast
import inspect
from dataclasses import replace

import pytest
from fmpy import read_model_description

import controller_fmu.variables
import crane_plant_fmu.variables
import planner_fmu.variables
from cranefmi import contract
from cranefmi.variables import contract_input, contract_output, contract_problems

#: the other ways of writing a row (cranefmi.variables)
ROW_MAKERS = {"input_", "output", "parameter", "Variable"}
MODULES = {"plant": crane_plant_fmu.variables, "controller": controller_fmu.variables,
           "planner": planner_fmu.variables}


@pytest.mark.parametrize("role", contract.ROLES)
def test_each_table_declares_every_signal_of_its_role(role):
    module = MODULES[role]
    assert module.ROLE == role
    assert contract_problems(module.VARIABLES, role) == []
    rows = {v.name: v for v in module.VARIABLES}
    signals = contract.for_role(role)
    assert signals and {s.name for s in signals} <= set(rows)
    for s in signals:
        row = rows[s.name]
        assert (row.causality, row.unit, row.type) == (s.causality_for(role), s.unit, s.type), s.name
    # and the required ones in particular
    assert {s.name for s in contract.required(role)} <= set(rows)


@pytest.mark.parametrize("role", contract.ROLES)
def test_each_model_description_agrees_with_the_contract(build, role):
    md = read_model_description(str(build(role)))
    by_name = {v.name: v for v in md.modelVariables}
    for s in contract.for_role(role):
        var = by_name.get(s.name)
        assert var is not None, f"{role} FMU lacks {s.name}"
        assert (var.causality, var.type) == (s.causality_for(role), s.type), s.name
        assert var.unit == s.unit, (s.name, var.unit, s.unit)


@pytest.mark.parametrize("role", contract.ROLES)
def test_no_table_repeats_a_contract_unit_or_type(role):
    """Every row of a contract signal is a contract_input/contract_output call, without unit= or type=."""
    source = inspect.getsource(MODULES[role])
    names = {s.name for s in contract.SIGNALS}
    made = {}
    for node in ast.walk(ast.parse(source)):
        if not (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)):
            continue
        strings = [a.value for a in node.args if isinstance(a, ast.Constant) and isinstance(a.value, str)]
        if node.func.id in ("contract_input", "contract_output"):
            made[strings[0]] = node.func.id
            assert not {k.arg for k in node.keywords} & {"unit", "type"}, strings[0]
        elif node.func.id in ROW_MAKERS and strings and strings[0] in names:
            raise AssertionError(f"{role}: {node.func.id}({strings[0]!r}, ...) declares a contract signal by hand")
    assert set(made) == {s.name for s in contract.for_role(role)}


def test_the_helpers_check_the_role_and_take_unit_and_type_from_the_contract():
    row = contract_input("controller", "l_meas", 0.2, "measured rope length")
    assert (row.causality, row.unit, row.type, row.start) == ("input", "m", "Real", 0.2)
    flag = contract_output("planner", "finished", "the run stops")
    assert (flag.causality, flag.type, flag.unit, flag.start) == ("output", "Boolean", None, False)
    assert contract_output("planner", "zone", "zone of sample k").start == 0
    with pytest.raises(ValueError, match="the plant role does not consume it"):
        contract_input("plant", "x_meas", 0.0, "a measurement is the plant's output")
    with pytest.raises(ValueError, match="the planner role does not produce it"):
        contract_output("planner", "u_x", "the controller's voltage")
    with pytest.raises(ValueError, match="does not consume it"):
        contract_input("controller", "f_wind_x", 0.0, "the plant's scenario input")
    with pytest.raises(TypeError, match="unit of a contract signal"):
        contract_output("controller", "u_x", "voltage", unit="V")
    with pytest.raises(TypeError, match="type of a contract signal"):
        contract_output("planner", "zone", "zone", type="Real")
    with pytest.raises(KeyError, match="not a signal of the contract"):
        contract_output("plant", "no_such_signal", "nothing")


def test_contract_problems_names_what_is_missing_or_different():
    table = tuple(v for v in crane_plant_fmu.variables.VARIABLES if v.name != "theta_x_meas")
    table = tuple(replace(v, unit="rad") if v.name == "x" else v for v in table)
    problems = contract_problems(table, "plant")
    assert len(problems) == 2
    assert "plant lacks output 'theta_x_meas' of the contract" in problems
    assert any("'x'" in p and "'rad'" in p and "'m'" in p for p in problems)
