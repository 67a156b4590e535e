"""The FMI 2.0 life cycle of every FMU of the catalogue, each on its own (no other FMU feeding it).

* fmpy's own ``simulate_fmu`` runs it alone (instantiate, set up, initialize, step, terminate,
  free), with every input at its start value, and every Real output stays finite;
* fmi2Reset after a run gives an instance that runs exactly as a fresh one;
* two instances stepped in turns, each on inputs of its own, run exactly as each alone (no state
  shared between them);
* fmi2Terminate ends a run cleanly, and a reset instance runs again after it.
"""
import math

import numpy as np
import pytest
from fmpy import simulate_fmu

from orchestration.cosim.fmu import OK, FmuInstance
from tests.helpers.catalogue import KEYS, rows

H = 0.01
STEPS = 50


def _outputs(key: str) -> list[str]:
    return [v.name for v in rows(key, "output") if v.type == "Real"]


def _drive(key: str, phase: float, k: int) -> dict[str, float]:
    """Values of the Real inputs at step ``k``: a small swing about each start value, kept where valid."""
    values = {}
    for v in rows(key, "input"):
        if v.type != "Real":
            continue
        value = v.start + 0.05 * max(1.0, abs(v.start)) * math.sin(0.3 * k + phase)
        values[v.name] = value if v.check(value) is None else v.start
    return values


def _step(inst: FmuInstance, key: str, phase: float, k: int) -> list[float]:
    """Set the inputs of step ``k``, step, and read the Real outputs."""
    inst.set(**_drive(key, phase, k))
    assert inst.status_of("doStep", k * H, H) == OK, inst.errors()
    return inst.get_many(_outputs(key))


def _run(inst: FmuInstance, key: str, phase: float = 0.0) -> np.ndarray:
    """Initialize at the defaults and step :data:`STEPS` times: the Real outputs after each step."""
    inst.initialize()
    return np.array([_step(inst, key, phase, k) for k in range(STEPS)])


@pytest.mark.parametrize("key", KEYS)
def test_fmpy_simulates_it_alone_from_its_start_values(build, key):
    result = simulate_fmu(str(build(key)), stop_time=1.0, step_size=H, output_interval=H,
                          output=_outputs(key))
    assert len(result) == 101 and result["time"][-1] == pytest.approx(1.0)
    for name in _outputs(key):
        assert all(math.isfinite(x) for x in result[name]), name


@pytest.mark.parametrize("key", KEYS)
def test_reset_after_a_run_gives_a_fresh_instance(build, key):
    used, fresh = FmuInstance(build(key), f"used-{key}"), FmuInstance(build(key), f"fresh-{key}")
    try:
        first = _run(used, key)
        assert used.status_of("terminate") == OK
        assert used.status_of("reset") == OK
        again = _run(used, key)
        np.testing.assert_array_equal(again, first)
        np.testing.assert_array_equal(_run(fresh, key), first)
    finally:
        used.close()
        fresh.close()


@pytest.mark.parametrize("key", KEYS)
def test_two_instances_stepped_in_turns_run_as_each_alone(build, key):
    alone = FmuInstance(build(key), f"alone-{key}")
    a, b = FmuInstance(build(key), f"a-{key}"), FmuInstance(build(key), f"b-{key}")
    try:
        reference_a = _run(alone, key, phase=0.0)
        assert alone.status_of("reset") == OK
        reference_b = _run(alone, key, phase=2.0)
        a.initialize()
        b.initialize()
        rows_a, rows_b = [], []
        for k in range(STEPS):
            rows_a.append(_step(a, key, 0.0, k))
            rows_b.append(_step(b, key, 2.0, k))
        np.testing.assert_array_equal(np.array(rows_a), reference_a)
        np.testing.assert_array_equal(np.array(rows_b), reference_b)
    finally:
        for inst in (alone, a, b):
            inst.close()
