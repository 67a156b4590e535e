"""The per-step fast paths of ``cranefmi.slave.TableSlave`` keep every check of the slow path.

fmi2SetReal and fmi2Get* remember each list of value references they have validated and take
it as a slice the next time; fmi2DoStep tests one flag.  Here the slave is driven directly, as
pythonfmu drives it, with lists it has seen and lists it has not: every value lands where it
should, an invalid value set through a remembered list is still refused by the next doStep and
repaired by a valid one, and an instance in error never steps.
"""
import math

import pytest

from controller_fmu.slave import CraneController
from controller_fmu.variables import INPUTS, OUTPUTS

H = 0.01


def _inputs(k):
    """Valid inputs of sample k, in INPUTS order (a moving, swinging crane)."""
    t = k * H
    v = dict(x_meas=0.1 * t, y_meas=0.05 * t, l_meas=0.4, theta_x_meas=0.02 * math.sin(t),
             theta_y_meas=-0.01 * math.sin(t), x_ref=0.1 * t, v_x_ref=0.1, y_ref=0.05 * t, v_y_ref=0.05,
             l_ref=0.4, v_l_ref=0.0, a_x_cmd=0.0, a_y_cmd=0.0, a_l_cmd=0.0)
    return [v[name] for name in INPUTS]


@pytest.fixture
def slave():
    s = CraneController(instance_name="fast-paths", resources=None, visible=False)
    s.enter_initialization_mode()
    s.exit_initialization_mode()
    assert not s.log_queue
    return s


def _errors(s):
    messages = [m.msg for m in s.log_queue]
    s.log_queue.clear()
    return messages


def _values(s, names):
    return [s.values[s.vr[n]] for n in names]


def test_a_remembered_list_stores_and_reads_the_values_of_its_own_references(slave):
    in_vrs = [slave.vr[n] for n in INPUTS]
    out_vrs = [slave.vr[n] for n in OUTPUTS]
    for k in range(3):                          # the first call validates, the others are fast
        values = _inputs(k)
        slave.set_real(in_vrs, values)
        assert _values(slave, INPUTS) == values
        assert slave.do_step(k * H, H) is True
        assert slave.get_real(out_vrs) == _values(slave, OUTPUTS)
    # the same first reference, another list: reversed, then a shorter one
    backwards = list(reversed(in_vrs))
    values = [float(i) / 10 + 0.5 for i in range(len(backwards))]
    slave.set_real(backwards, values)
    assert [slave.values[vr] for vr in backwards] == values
    slave.set_real(in_vrs[:3], [1.0, 2.0, 3.0])
    assert _values(slave, INPUTS[:3]) == [1.0, 2.0, 3.0]
    assert len(slave.values) == len(slave.VARIABLES)
    # outputs read in an order that is not a slice: the same values, each in its place
    picked = [out_vrs[5], out_vrs[0], out_vrs[12]]
    for _ in range(2):
        assert slave.get_real(picked) == [slave.values[vr] for vr in picked]
    assert slave.get_real([]) == []
    assert not _errors(slave)


@pytest.mark.parametrize("name,bad", [("x_ref", math.nan), ("a_l_cmd", math.inf), ("l_meas", 0.0),
                                      ("theta_x_meas", math.pi / 2), ("theta_y_meas", -math.inf)])
def test_an_invalid_value_through_a_remembered_list_is_refused_and_repaired(slave, name, bad):
    in_vrs = [slave.vr[n] for n in INPUTS]
    for k in range(2):
        slave.set_real(in_vrs, _inputs(k))
        assert slave.do_step(k * H, H)
    outputs = _values(slave, OUTPUTS)
    values = _inputs(2)
    values[INPUTS.index(name)] = bad
    slave.set_real(in_vrs, values)             # stored, never refused at set
    stored = slave.values[slave.vr[name]]
    assert stored == bad or (math.isnan(bad) and math.isnan(stored))
    assert slave.do_step(2 * H, H) is False
    (message,) = _errors(slave)
    assert message.startswith("t = 0.02 s: doStep refused, nothing changed") and name in message, message
    assert _values(slave, OUTPUTS) == outputs   # nothing changed
    slave.set_real(in_vrs, _inputs(2))          # valid again, through the same list
    assert slave.do_step(2 * H, H) is True
    assert not _errors(slave)


def test_a_wrong_time_or_step_leaves_the_fast_path_with_its_own_message(slave):
    for bad_t, bad_h, words in [(math.nan, H, "not a finite time"), (0.0, math.inf, "step size h = inf"),
                                (0.0, -H, "step size h = -0.01")]:
        s = CraneController(instance_name="fast-paths", resources=None, visible=False)
        s.enter_initialization_mode()
        s.exit_initialization_mode()
        assert s.do_step(bad_t, bad_h) is False
        (message,) = _errors(s)
        assert words in message, message


def test_an_instance_in_error_never_steps_again(slave):
    assert slave.do_step(math.inf, H) is False         # not a finite time: refused, the instance in error
    (first,) = _errors(slave)
    in_vrs = [slave.vr[n] for n in INPUTS]
    slave.set_real(in_vrs, _inputs(0))
    assert slave.do_step(0.0, H) is False
    (again,) = _errors(slave)
    assert again.startswith("instance is in error since: t = inf s:") and first in again


@pytest.mark.parametrize("h", [0.0, -H, -0.0])
def test_a_step_size_not_above_zero_is_refused_and_changes_nothing(slave, h):
    in_vrs = [slave.vr[n] for n in INPUTS]
    slave.set_real(in_vrs, _inputs(0))
    before = list(slave.values)
    assert slave.do_step(0.0, h) is False
    (message,) = _errors(slave)
    assert "step size must be > 0" in message and f"h = {h!r} s" in message, message
    assert slave.values == before
    assert slave.do_step(0.0, H) is True               # the instance goes on
    assert not _errors(slave)


def test_a_step_before_initialization_is_refused():
    s = CraneController(instance_name="fast-paths", resources=None, visible=False)
    assert s.do_step(0.0, H) is False
    (message,) = _errors(s)
    assert message == "doStep called before a successful exitInitializationMode"


def test_integer_and_boolean_reads_remember_their_lists_and_refuse_other_types():
    from planner_fmu.slave import CranePlanner

    s = CranePlanner(instance_name="fast-paths", resources=None, visible=False)
    s.enter_initialization_mode()
    s.exit_initialization_mode()
    ints = [s.vr[n] for n in ("zone", "transition", "replan_branch", "replan_count")]
    picked = [s.vr["replan_count"], s.vr["zone"]]
    for k in range(3):
        assert s.do_step(k * H, H)
        for vrs in (ints, picked):
            assert s.get_integer(vrs) == [s.values[vr] for vr in vrs]
        assert s.get_boolean([s.vr["finished"]]) == [False]
    assert not _errors(s)
    # a remembered first reference in a list with a Real in it: refused, naming only the wrong ones
    assert s.get_integer([ints[0], s.vr["x_ref"]]) == [0, 0]
    assert s.get_boolean([s.vr["finished"], s.vr["zone"]]) == [False, False]
    assert s.get_real([s.vr["x_ref"], s.vr["zone"], s.vr["v_x_ref"], s.vr["finished"]]) == [0.0] * 4
    first, second, third = _errors(s)
    assert first == "getInteger of value references that are not Integer: ['x_ref']", first
    assert second == "getBoolean of value references that are not Boolean: ['zone']", second
    assert third == "getReal of value references that are not Real: ['zone', 'finished']", third
