"""The load's centre of mass ``l_hook`` below the rope's end.

The pendulum length is ``L = l + l_hook``; the hoist, its drive and its encoder see the rope
length ``l`` (``L' = l'``).  See the module docstring of ``crane_plant_fmu.model``.
"""
import math

import numpy as np
import pytest

from crane_plant_fmu.model import PlantError, PlantModel, PlantParameters
from crane_plant_fmu.variables import VARIABLES
from cranefmi.variables import defaults
from tests.plant.reference import accelerations, lagrange_accelerations
from tests.plant.test_core import H, breakaway_voltages, hold_voltage, large_free_swing, measured_period, run

HOOK = 0.35


def test_the_parameter_is_declared_with_an_inclusive_minimum_of_zero():
    (spec,) = [v for v in VARIABLES if v.name == "l_hook"]
    assert (spec.causality, spec.type, spec.unit, spec.start) == ("parameter", "Real", "m", 0.0)
    assert spec.declared_min == 0.0 and not spec.min_open and spec.max is None
    assert spec.check(0.0) is None and spec.check(1e3) is None
    assert "valid range [0, inf) m" in spec.check(-1e-9) and "not a finite number" in spec.check(math.inf)
    assert PlantParameters.paper().l_hook == 0.0


@pytest.mark.parametrize("value", [-0.1, math.nan, math.inf])
def test_the_core_refuses_a_hook_outside_its_range(value):
    with pytest.raises(PlantError, match="l_hook"):
        PlantModel(PlantParameters.paper(l_hook=value))


@pytest.mark.parametrize("seed", range(4))
def test_closed_form_matches_the_dense_equations_and_lagrange(seed):
    """The model's accelerations with a hook: the paper's equations with L for l (dense solve),
    and Lagrange's equations of a point mass at L along the rope (numerical derivatives)."""
    rng = np.random.default_rng(seed)
    for l_hook in (0.05, HOOK, 1.2):
        p = {**defaults(VARIABLES), "l_hook": l_hook}
        model = PlantModel(PlantParameters.paper(friction=False, l_hook=l_hook))
        for _ in range(10):
            s = np.concatenate([rng.uniform(-1, 1, 2), rng.uniform(0.1, 1.0, 1), rng.uniform(-1.2, 1.2, 2),
                                rng.uniform(-2, 2, 5)])
            u, fw = rng.uniform(-24, 24, 3), rng.uniform(-2, 2, 2)
            model.set_inputs(*u, *fw)
            got = np.array(model.derivatives(tuple(s))[5:])
            np.testing.assert_allclose(got, accelerations(s, u, fw, p), rtol=1e-10, atol=1e-10)
            np.testing.assert_allclose(got, lagrange_accelerations(s, u, fw, p), rtol=1e-8, atol=1e-8)
        # and the hook matters: the same state without it accelerates differently
        model0 = PlantModel(PlantParameters.paper(friction=False))
        model0.set_inputs(*u, *fw)
        assert np.abs(np.array(model0.derivatives(tuple(s))[5:]) - got).max() > 1e-3


def test_energy_is_conserved_with_a_hook():
    # the large 3D swing of test_core, rope paying out and reeling in, load 0.35 m below the rope's end
    p, states, energies, drift = large_free_swing(l_hook=HOOK)
    assert drift <= 1e-6, f"relative energy drift {drift:.2e}"
    assert states[:, 2].max() - states[:, 2].min() > 0.1
    assert np.abs(states[:, 3]).max() > 0.3 and np.abs(states[:, 4]).max() > 0.3
    # the energy the model conserves is that of the centre of mass: with the load at the rope's
    # end (l_hook = 0 in the energy only) the same motion would not conserve it
    shifted = PlantModel(PlantParameters.paper(**{**vars(p), "l_hook": 0.0}))
    e_end = [shifted.energy(tuple(s)) for s in states[::50]]
    assert np.ptp(e_end) > 100 * np.ptp(energies[::50])


@pytest.mark.parametrize("axis", ["x", "y"])
def test_small_angle_swing_period_is_that_of_the_pendulum_length(axis):
    huge = 1e9
    p = PlantParameters.paper(friction=False, J_ex=huge, J_ey=huge, J_el=huge, l0=0.3, l_hook=0.25,
                              **{f"theta_{axis}0": 0.005})
    states = run(PlantModel(p), 3000)
    period = measured_period(states[:, 3 if axis == "x" else 4])
    expected = 2 * math.pi * math.sqrt((p.l0 + p.l_hook) / p.g)
    assert abs(period - expected) / expected < 1e-4
    assert abs(period - 2 * math.pi * math.sqrt(p.l0 / p.g)) / expected > 0.2     # not the rope's


def test_the_static_hoist_is_unchanged():
    """At rest the rope still carries m g: the holding voltage and every breakaway voltage stay."""
    p = PlantParameters.paper(friction=False, l_hook=HOOK)
    states = run(PlantModel(p), 500, u=(0.0, 0.0, hold_voltage(p)))
    assert np.abs(states[:, 2] - p.l0).max() < 1e-12
    for axis in (0, 1, 2):
        p = PlantParameters.paper(l_hook=HOOK)
        assert breakaway_voltages(p, axis) == breakaway_voltages(PlantParameters.paper(), axis)
        hold = [0.0, 0.0, hold_voltage(p)]
        for sign, v_break in zip((1, -1), breakaway_voltages(p, axis)):
            for factor, moves in ((1 - 1e-3, False), (1 + 1e-3, True)):
                u = list(hold)
                u[axis] = hold[axis] + (v_break - hold[axis]) * factor
                states = run(PlantModel(p), 200, u=tuple(u))
                start = (p.x0, p.y0, p.l0)[axis]
                if moves:
                    assert sign * (states[-1, axis] - start) > 1e-6, (axis, sign)
                else:
                    assert np.all(states[:, axis] == start) and np.all(states[:, 5 + axis] == 0.0), (axis, sign)


def test_encoders_and_the_hoist_see_the_rope_the_outputs_the_load():
    p = PlantParameters.paper(l_hook=HOOK, theta_x0=0.2, theta_y0=-0.1, l0=0.4)
    model = PlantModel(p)
    out = dict(zip((v.name for v in VARIABLES if v.causality == "output"), model.outputs()))
    L = p.l0 + p.l_hook
    assert out["l"] == p.l0 and abs(out["l_meas"] - p.l0) <= model.resolution[2] / 2
    assert out["load_x"] == pytest.approx(p.x0 + L * math.sin(0.2) * math.cos(-0.1), abs=1e-15)
    assert out["load_y"] == pytest.approx(p.y0 + L * math.sin(-0.1), abs=1e-15)
    assert out["load_z"] == pytest.approx(-L * math.cos(0.2) * math.cos(-0.1), abs=1e-15)
    assert out["energy"] == pytest.approx(-p.m * p.g * L * math.cos(0.2) * math.cos(-0.1), rel=1e-15)
    # hoisting moves the rope and the load by the same length
    model.set_inputs(0.0, 0.0, hold_voltage(p) - 1.5)
    for _ in range(100):
        model.step(H)
    out = dict(zip((v.name for v in VARIABLES if v.causality == "output"), model.outputs()))
    assert out["l"] < p.l0 - 1e-3 and abs(out["l_meas"] - out["l"]) <= model.resolution[2] / 2
    Sx, Cx, Sy, Cy = (f(a) for a in (out["theta_x"], out["theta_y"]) for f in (math.sin, math.cos))
    assert out["load_z"] == pytest.approx(-(out["l"] + HOOK) * Cx * Cy, abs=1e-15)


def test_a_hook_of_zero_is_the_paper_model_bit_for_bit():
    """l_hook = 0.0 takes L = l + 0.0, which is l: the same floats as a model that has no hook
    (and as the core before the parameter existed: tests/plant/test_rk4.py)."""
    runs = []
    for params in ({}, {"l_hook": 0.0}):
        model = PlantModel(PlantParameters.paper(**params))
        trace = []
        for k in range(400):
            model.set_inputs(6.0 * math.sin(0.03 * k), -4.0, -0.98 + 0.5 * math.sin(0.01 * k), 0.1, 0.0)
            model.step(H, k * H)
            trace.append(" ".join(v.hex() for v in (*model.s, *model.outputs())))
        runs.append(trace)
    assert runs[0] == runs[1]
