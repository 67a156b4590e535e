"""A get or set of the wrong type is refused by every built FMU, in both FMI versions, naming the
call and the type in that version's words and only the value references of another type.

The slaves' own fast paths are checked in ``test_fast_paths.py``; this goes through each build's
binary, where FMI 3.0's calls (``fmi3GetInt32``, ...) are mapped onto the FMI 2.0 slave's.
"""
import pytest

from orchestration.cosim.fmu import ERROR, OK
from tests.helpers.catalogue import KEYS, rows

#: FMI 2.0's and FMI 3.0's name of each table type
WORDS = {False: {"Real": "Real", "Integer": "Integer", "Boolean": "Boolean"},
         True: {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}}


def _getter(inst, kind: str) -> str:
    return f"get{WORDS[inst.fmi3][kind]}"


@pytest.mark.parametrize("key", KEYS)
def test_a_get_of_another_type_is_refused_naming_the_wrong_references(instances_each, key):
    inst = instances_each(key, f"typed-{key}")
    inst.initialize()
    real = rows(key, "output")[0]
    assert real.type == "Real"
    vr = inst.vr(real.name)
    others = [v for v in rows(key, "output") if v.type != "Real"]
    for kind in ("Integer", "Boolean"):
        assert inst.status_of(_getter(inst, kind), [vr]) == ERROR
        word = WORDS[inst.fmi3][kind]
        assert inst.last_message() == f"get{word} of value references that are not {word}: [{real.name!r}]"
    for other in others:
        # a list of the right type with one Real in it: only the Real is named
        same = [v for v in others if v.type == other.type]
        assert inst.status_of(_getter(inst, other.type), [inst.vr(v.name) for v in same]) == OK
        assert inst.status_of(_getter(inst, other.type), [inst.vr(same[0].name), vr]) == ERROR
        word = WORDS[inst.fmi3][other.type]
        assert inst.last_message() == f"get{word} of value references that are not {word}: [{real.name!r}]"
        assert inst.status_of(_getter(inst, "Real"), [inst.vr(other.name)]) == ERROR
        word = WORDS[inst.fmi3]["Real"]
        assert inst.last_message() == f"get{word} of value references that are not {word}: [{other.name!r}]"
    assert inst.status_of("doStep", 0.0, 0.01) == OK     # a refused get leaves the instance as it was


@pytest.mark.parametrize("key", KEYS)
def test_a_set_of_a_real_as_another_type_is_refused(instances_each, key):
    """In initialization mode, where parameters and inputs may both be set."""
    inst = instances_each(key, f"typed-set-{key}")
    inst.enter_initialization(0.0)
    real = next(v for v in [*rows(key, "input"), *rows(key, "parameter")] if v.type == "Real")
    word = WORDS[inst.fmi3]["Integer"]
    assert inst.status_of(f"set{word}", [inst.vr(real.name)], [1]) == ERROR
    assert inst.last_message() == f"set{word} of value references that are not {word}: [{real.name!r}]"
    inst.exit_initialization(0.0)
    assert inst.get(real.name) == real.start
