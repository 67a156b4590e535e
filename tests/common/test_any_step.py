"""Every sampled FMU takes any communication step h > 0 as sample and hold, in both FMI versions.

``doStep(t, h)`` runs, in order, the samples whose grid points ``t0 + j T_s`` fall in
``(t, t + h]``, each with the inputs held from ``t``, and outputs the last one's values; a step
with no grid point in it holds the outputs.  Here each FMU runs at h = 0.013 s and 0.005 s and
its outputs are compared, bit for bit, with its pure core stepped by whole samples: the number
of samples of each step is counted with exact fractions, not by the FMU's clock.
"""
from __future__ import annotations

import math
from fractions import Fraction

import pytest
from fmpy import read_model_description, simulate_fmu

from controller_fmu.design import ControllerParameters
from controller_fmu.model import ControllerModel
from cranefmi.errors import ModelError
from cranefmi.sampling import MAX_SAMPLES_PER_STEP, SampleClock
from lqr_controller_fmu.model import LqrController, LqrParameters
from orchestration.cosim.fmu import ERROR, OK
from planner_fmu.model import Planner, PlannerParameters
from planner_fmu.variables import STEP_OUTPUTS as PLANNER_STEP_OUTPUTS
from shaper_planner_fmu.model import ShaperParameters, ShaperPlanner
from shaper_planner_fmu.variables import STEP_OUTPUTS as SHAPER_STEP_OUTPUTS
from tests.helpers.catalogue import rows

T_S = Fraction(1, 100)
SAMPLED = ("controller", "planner", "shaper_planner", "lqr_controller")


class _Controller:
    def __init__(self, inputs):
        self.core = ControllerModel(ControllerParameters.paper())
        self.core.prime(inputs)
        self.outputs = [v.name for v in rows("controller", "output")]

    def run(self, n, inputs):
        return self.core.step(n * float(T_S), inputs)


class _Lqr:
    def __init__(self, inputs):
        self.core = LqrController(LqrParameters.paper())
        self.core.start(inputs)
        self.outputs = [v.name for v in rows("lqr_controller", "output")]

    def run(self, n, inputs):
        self.core.step(n * float(T_S), inputs)
        return self.core.outputs()


class _Planner:
    def __init__(self, inputs):
        self.core = Planner(PlannerParameters.paper())
        self.core.initial_outputs(*inputs)
        self.outputs = list(PLANNER_STEP_OUTPUTS)

    def run(self, n, inputs):
        return self.core.step(n, *inputs)


class _Shaper:
    def __init__(self, inputs):
        self.core = ShaperPlanner(ShaperParameters.paper())
        self.outputs = list(SHAPER_STEP_OUTPUTS)

    def run(self, n, inputs):
        return self.core.step(n)


CORES = {"controller": _Controller, "lqr_controller": _Lqr, "planner": _Planner, "shaper_planner": _Shaper}


def _inputs(key: str, i: int) -> dict:
    """Valid inputs that change at every communication point (the starts, moved a little)."""
    out = {}
    for position, v in enumerate(rows(key, "input")):
        out[v.name] = float(v.start) + 0.002 * math.sin(0.7 * i + position)
    return out


def _samples(i: int, h: Fraction) -> int:
    """Grid points j T_s, j >= 1, in (i h, (i + 1) h], counted exactly."""
    return math.floor((i + 1) * h / T_S) - math.floor(i * h / T_S)


def _read(inst, names):
    return [inst.get(name) for name in names]


@pytest.mark.parametrize("key", SAMPLED)
@pytest.mark.parametrize("h", [Fraction(13, 1000), Fraction(5, 1000)])
def test_any_step_is_sample_and_hold_of_the_core(instances_each, key, h):
    inst = instances_each(key, f"any-step-{key}")
    inst.initialize()
    names = [v.name for v in rows(key, "input")]
    first = _inputs(key, 0)
    reference = CORES[key]([first[n] for n in names])
    outputs = reference.outputs
    held = _read(inst, outputs)
    steps = int(0.6 / h)
    ran = 0
    for i in range(steps):
        values = _inputs(key, i)
        inst.set(**values)
        inst.fmu.doStep(i * float(h), float(h))
        n = _samples(i, h)
        if n:
            held = list(reference.run(n, [values[name] for name in names]))
            ran += n
        got = _read(inst, outputs)
        assert got == held, (key, float(h), i, n, [(o, g, e) for o, g, e in zip(outputs, got, held) if g != e][:3])
    assert ran == math.floor(steps * h / T_S)
    assert not inst.errors()


@pytest.mark.parametrize("key", SAMPLED)
def test_a_checker_run_at_a_five_hundredth_of_the_experiment_completes(build_each, key):
    """What an FMU checker does: the default experiment, 500 steps, no inputs set."""
    path = str(build_each(key))
    md = read_model_description(path)
    stop = md.defaultExperiment.stopTime if md.defaultExperiment and md.defaultExperiment.stopTime else 1.0
    stop = float(stop)
    result = simulate_fmu(path, stop_time=stop, step_size=stop / 500, output_interval=stop / 500)
    assert result["time"][-1] == pytest.approx(stop)
    assert len(result) >= 500


@pytest.mark.parametrize("key", SAMPLED)
def test_a_host_that_adds_up_time_runs_every_sample_and_ends_with_a_no_op(instances_each, key):
    """t += 0.01 five hundred times leaves t 6e-14 s short of 5 s: the step to the stop time is far
    below 1e-9 T_s, a no-op at the grid point, logged once; a zero step is refused and changes nothing."""
    inst = instances_each(key, f"adding-{key}")
    inst.initialize()
    t = 0.0
    for _ in range(500):
        inst.fmu.doStep(t, 0.01)
        t += 0.01
    assert 0.0 < 5.0 - t < 1e-12
    outputs = [v.name for v in rows(key, "output")]
    before = _read(inst, outputs)
    inst.fmu.doStep(t, 5.0 - t)
    inst.fmu.doStep(5.0, 1e-13)
    assert _read(inst, outputs) == before
    notes = [m for _status, m in inst.messages if "holds its outputs" in m]
    assert len(notes) == 1, inst.messages
    assert not inst.errors()
    assert inst.status_of("doStep", 5.0, 0.0) == ERROR
    assert "step size must be > 0" in inst.errors()[-1]
    assert _read(inst, outputs) == before
    assert inst.status_of("doStep", 5.0, 0.01) == OK        # on it goes, with the sample at 5.01
    assert len(inst.errors()) == 1


def test_the_samples_a_step_runs_are_counted_on_the_grid():
    clock = SampleClock(0.01, t0=2.0)
    assert [clock.advance(2.0 + 0.013 * i, 0.013) for i in range(10)] == [_samples(i, Fraction(13, 1000))
                                                                         for i in range(10)]
    assert clock.index == 13
    clock = SampleClock(0.01)
    assert clock.advance(0.0, 0.01 * (1 - 0.5e-9)) == 1      # within 1e-9 T_s of the grid: the grid point
    assert clock.advance(0.01 * (1 - 0.5e-9), 0.5e-11) == 0   # the leftover: a no-op
    assert clock.advance(0.01, 0.01 * (1 - 2e-9)) == 0        # beyond the tolerance: short of the sample
    assert clock.advance(0.02 - 2e-11, 2e-11) == 1
    for h in (0.0, -0.01, math.nan, math.inf):
        with pytest.raises(ModelError, match="step size must be > 0"):
            clock.advance(0.02, h)
    assert clock.index == 2 and clock.end == 0.02


@pytest.mark.parametrize("h", [1e300, 1.7976931348623157e308, 0.01 * (MAX_SAMPLES_PER_STEP + 5)])
def test_a_step_of_absurdly_many_samples_is_refused_and_the_clock_stays(h):
    clock = SampleClock(0.01)
    with pytest.raises(ModelError, match=f"at most {MAX_SAMPLES_PER_STEP} per doStep"):
        clock.advance(0.0, h)
    assert (clock.index, clock.end) == (0, 0.0)
    assert clock.advance(0.0, 0.01 * MAX_SAMPLES_PER_STEP) == MAX_SAMPLES_PER_STEP
