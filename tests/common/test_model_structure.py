"""Every built FMU's ModelStructure (FMI 2.0 and FMI 3.0) declares its outputs' dependencies, and they are true.

FMI 2.0 reads an Unknown without ``dependencies`` as depending on every known: direct
feedthrough from every input, which makes graph-based hosts see algebraic loops and some
hosts fail on the missing list.  The dependencies come from the variable tables
(``Variable.depends_on``); an empty list says that the output changes only in doStep, which
the FMU itself must bear out.
"""
from xml.etree.ElementTree import Element, SubElement

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from cranefmi.description import declare_dependencies
from cranefmi.variables import input_, output, parameter, validate_table
from tests.helpers.catalogue import KEYS, rows, table


@pytest.mark.parametrize("key", KEYS)
def test_every_unknown_declares_the_dependencies_of_its_table_row(build_each, key):
    path = build_each(key)
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path), validate=True)
    by_name = {v.name: v for v in table(key)}
    declared = {o.variable.name: o for o in md.outputs}
    assert sorted(declared) == sorted(v.name for v in rows(key, "output"))
    for unknown in [*md.outputs, *md.initialUnknowns, *md.derivatives]:
        name = unknown.variable.name
        assert unknown.dependencies is not None, f"{key}: {name} declares no dependencies"
        assert [d.name for d in unknown.dependencies] == list(by_name[name].depends_on), name
        # (an FMI 3.0 Unknown without dependencies leaves dependenciesKind out, which fmpy reads as None)
        assert (unknown.dependenciesKind or []) == ["dependent"] * len(by_name[name].depends_on), name


@pytest.mark.parametrize("key", KEYS)
def test_outputs_without_dependencies_do_not_follow_their_inputs(instances_each, key):
    """Set every input to another valid value after initialization: no output without a
    dependency changes until the next doStep."""
    inst = instances_each(key, f"feedthrough-{key}")
    inst.initialize()
    outputs = [v for v in rows(key, "output") if not v.depends_on]
    before = {v.name: inst.get(v.name) for v in outputs}
    changed = {}
    for v in rows(key, "input"):
        if v.type == "Real":
            value = float(v.start) + 0.01
            assert v.check(value) is None, v.name
            changed[v.name] = value
    inst.set(**changed)
    assert {v.name: inst.get(v.name) for v in outputs} == before
    assert not inst.errors()


def _description(table):
    root = Element("fmiModelDescription")
    variables = SubElement(root, "ModelVariables")
    for v in table:
        SubElement(variables, "ScalarVariable", name=v.name)
    outputs = SubElement(SubElement(root, "ModelStructure"), "Outputs")
    for position, v in enumerate(table, start=1):
        if v.causality == "output":
            SubElement(outputs, "Unknown", index=str(position))
    return root


def test_a_feedthrough_output_lists_its_inputs_by_index():
    rows_ = (parameter("k", 2.0, None, "gain"), input_("u", 0.0, None, "in"), input_("w", 0.0, None, "in 2"),
             output("y", None, "k u + w", depends_on=("u", "w")), output("z", None, "state"))
    validate_table(rows_)
    root = _description(rows_)
    declare_dependencies(root, rows_)
    y, z = root.iterfind("ModelStructure/Outputs/Unknown")
    assert (y.get("dependencies"), y.get("dependenciesKind")) == ("2 3", "dependent dependent")
    assert (z.get("dependencies"), z.get("dependenciesKind")) == ("", "")


def test_a_dependency_on_anything_but_an_input_is_refused():
    with pytest.raises(ValueError, match="not inputs of the table"):
        validate_table((parameter("k", 2.0, None, "gain"), output("y", None, "k", depends_on=("k",))))
    with pytest.raises(ValueError, match="only an output"):
        input_("u", 0.0, None, "in", depends_on=("u",))
