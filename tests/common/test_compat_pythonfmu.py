"""The pythonfmu workarounds of ``cranefmi.compat_pythonfmu``: the behaviour each answers is still there.

The first two tests probe the installed pythonfmu's binary and fail the day it changes: then
the workaround they name can go (or must change).  The others check that each workaround does
what it says, and nothing where its cause is absent.
"""
import ast
import ctypes
import sys
import types

import pytest

from cranefmi import compat_pythonfmu as compat
from orchestration.build.fmus import entry_script
from orchestration.cosim.fmu import OK, FmuInstance
from orchestration.crane.fmus import CATALOGUE
from tests.helpers.catalogue import KEYS, slave_class


@pytest.fixture(scope="module")
def findings():
    found = compat.probe_binary()
    assert found is not None, f"pythonfmu's binary {compat.installed_library()} cannot be probed"
    return found


def test_the_binary_still_releases_a_reference_to_the_entry_globals_at_each_instantiation(findings):
    assert findings.released_per_instantiation == 1, (
        f"{findings.library}: findClass no longer releases the entry module's globals "
        f"({findings.released_per_instantiation} per fmi2Instantiate): drop settle_entry_globals and entry_margin")


def test_the_binary_still_calls_the_instances_own_do_step(findings):
    assert findings.calls_instance_do_step, (
        f"{findings.library}: fmi2DoStep no longer calls the do_step the instance holds: "
        "TableSlave.use_kernel has no effect; bind the kernel another way")


def test_probing_gives_back_what_it_measured_and_can_repeat():
    first, second = compat.probe_binary(), compat.probe_binary()
    assert first == second
    probe = compat._PROBES[-1]
    assert probe.__name__ not in sys.modules
    # the module, its margin, the argument of getrefcount: every reference it lost is back
    count = sys.getrefcount(vars(probe))
    assert count == 1 + compat.ENTRY_MARGIN + 1


def test_settling_gives_back_exactly_what_the_globals_lost(monkeypatch):
    name = "_crane_test_entry_module"
    module = types.ModuleType(name)
    monkeypatch.setitem(sys.modules, name, module)
    holders = [vars(module)] * 3
    assert compat.settle_entry_globals(name) == 0          # the first call only measures
    assert compat.settle_entry_globals(name) == 0          # nothing lost, nothing given
    before = _count(name)
    del holders[:2]                                        # two references gone
    assert compat.settle_entry_globals(name) == 2
    after = _count(name)
    assert after == before
    holders.append(vars(module))                           # one more holder: nothing owed
    assert compat.settle_entry_globals(name) == 0
    assert compat.returned_references(name) == 2
    # two references of the dictionary are now ours for good: it lives as long as the module
    ctypes.pythonapi.Py_DecRef(ctypes.py_object(vars(module)))
    ctypes.pythonapi.Py_DecRef(ctypes.py_object(vars(module)))


def test_settling_a_model_that_is_no_module_does_nothing():
    assert compat.settle_entry_globals("_no_such_entry_module") == 0


@pytest.mark.parametrize("released,margin", [(1, True), (0, False)])
def test_the_entry_script_keeps_a_margin_only_for_a_releasing_binary(released, margin, tmp_path):
    text = compat.entry_margin(compat.BinaryFindings(tmp_path / "lib.so", released, True))
    assert ("_REFERENCE_MARGIN = (globals(),) * 4" in text) is margin
    assert (text == "") is not margin


@pytest.mark.parametrize("key", KEYS)
def test_every_entry_script_imports_its_slave_and_defines_nothing(key, findings):
    """A function or class of the entry module would hold its globals: settling counts on none."""
    tree = ast.parse(entry_script(CATALOGUE[key]))
    assert not [n for n in ast.walk(tree) if isinstance(n, (ast.FunctionDef, ast.ClassDef, ast.Lambda))]
    imports = [n for n in tree.body if isinstance(n, ast.ImportFrom)]
    module, cls = CATALOGUE[key].slave.split(":")
    assert [(n.module, [a.name for a in n.names]) for n in imports] == [(module, [cls])]
    assigned = {t.id for n in tree.body if isinstance(n, ast.Assign) for t in n.targets}
    assert assigned == ({"_REFERENCE_MARGIN"} if findings.released_per_instantiation > 0 else set())


@pytest.mark.parametrize("key", KEYS)
def test_many_instantiations_in_one_process_are_each_settled(build, key):
    path = build(key)
    model = slave_class(key).MODEL_NAME
    first = FmuInstance(path, f"settle-{key}-0")     # the entry module is imported by now
    first.close()
    count = _count(model)
    returned = compat.returned_references(model)
    for i in range(1, 9):
        inst = FmuInstance(path, f"settle-{key}-{i}")
        assert inst.status_of("reset") == OK
        inst.close()
    assert compat.returned_references(model) - returned == 8
    after = _count(model)
    assert after == count


def _count(module_name: str) -> int:
    namespace = vars(sys.modules[module_name])
    return sys.getrefcount(namespace)


class _Plain:
    def do_step(self, current_time, step_size):
        return False


class _Slotted:
    __slots__ = ()

    def do_step(self, current_time, step_size):
        return False


class _Property:
    @property
    def do_step(self):
        return lambda t, h: False


@pytest.mark.parametrize("cls,bound", [(_Plain, True), (_Slotted, False), (_Property, False)])
def test_a_step_function_is_bound_only_where_a_lookup_by_name_finds_it(cls, bound):
    instance = cls()

    def step(current_time, step_size):
        return True

    assert compat.own_do_step(instance, step) is bound
    assert instance.do_step(0.0, 0.01) is bound
