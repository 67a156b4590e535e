"""The written-out Runge-Kutta step (``crane_plant_fmu.rk4``) is RK4 over ``_accelerations``, bit for bit.

Issue 15 made the plant's step cheaper by executing fewer floating-point operations, never
different ones: every mode's step function is compared with the classical RK4 written plainly
over :meth:`PlantModel._accelerations` (the formula, stated once), float for float, signs of
zero included; and whole runs are compared with fingerprints of the core as it was before.
"""
import hashlib
import itertools
import math

import numpy as np
import pytest

from crane_plant_fmu import rk4, rk4_modes
from crane_plant_fmu.model import PlantModel, PlantParameters

H = 0.01
MODES = list(itertools.product((False, True), repeat=4))      # (wind, x, y, l sliding)
STEPS = rk4_modes.STEPS


def reference_step(model, s, h):
    """Classical RK4 over ``model._accelerations`` in the model's mode, as the core wrote it before."""
    acc = model._accelerations
    x, y, l, tx, ty, vx, vy, vl, wx, wy = s
    L = l + model.l_hook
    h2 = 0.5 * h
    v1 = (vx, vy, vl, wx, wy)
    a1 = acc(L, tx, ty, *v1)[:5]
    v2 = tuple(v + h2 * a for v, a in zip(v1, a1))
    a2 = acc(L + h2 * vl, tx + h2 * wx, ty + h2 * wy, *v2)[:5]
    v3 = tuple(v + h2 * a for v, a in zip(v1, a2))
    a3 = acc(L + h2 * v2[2], tx + h2 * v2[3], ty + h2 * v2[4], *v3)[:5]
    v4 = tuple(v + h * a for v, a in zip(v1, a3))
    a4 = acc(L + h * v3[2], tx + h * v3[3], ty + h * v3[4], *v4)[:5]
    h6 = h / 6.0
    positions = tuple(q + h6 * (b + 2.0 * (c + d) + e) for q, b, c, d, e in zip((x, y, l, tx, ty), v1, v2, v3, v4))
    velocities = tuple(v + h6 * (b + 2.0 * (c + d) + e) for v, b, c, d, e in zip(v1, a1, a2, a3, a4))
    return positions + velocities


def bits(state):
    return [v.hex() for v in state]


def model_in_mode(rng, wind, sliding, l_hook):
    """A frictional model at a random state in the given mode (a stuck drive at velocity +0.0)."""
    model = PlantModel(PlantParameters.paper(l_hook=l_hook))
    u = rng.uniform(-24, 24, 3)
    # winds of every kind for the wind mode, including signed zeros; none (+0.0) otherwise
    fw = (rng.choice([rng.uniform(-2, 2), 0.0, -0.0]), rng.choice([rng.uniform(-2, 2), -0.0])) if wind else (0.0, 0.0)
    model.direction = [int(rng.choice([-1, 1])) if moving else 0 for moving in sliding]
    model.set_inputs(*u, *fw)
    model._set_mode()
    assert model._rk4_mode is STEPS[(wind, *sliding)]
    v = [float(rng.uniform(-1.5, 1.5)) if moving else 0.0 for moving in sliding]
    s = (*rng.uniform(-1, 1, 2), rng.uniform(0.1, 1.0), *rng.uniform(-1.2, 1.2, 2), *v, *rng.uniform(-2, 2, 2))
    return model, tuple(float(c) for c in s)


@pytest.mark.parametrize("mode", MODES, ids=lambda m: rk4._name(m[0], m[1:]))
def test_every_mode_is_rk4_over_the_formula_bit_for_bit(mode):
    wind, *sliding = mode
    rng = np.random.default_rng(sum(b << i for i, b in enumerate(mode)))
    for l_hook in (0.0, 0.3):
        for _ in range(25):
            model, s = model_in_mode(rng, wind, sliding, l_hook)
            h = float(rng.choice([0.01, 0.004, 0.0371]))
            assert bits(model._rk4(s, h)) == bits(reference_step(model, s, h))
            # the sines and cosines reused from outputs() are the same numbers
            model.outputs(s)
            assert bits(model._rk4(s, h)) == bits(reference_step(model, s, h))


def test_no_wind_is_plus_zero_on_both_axes():
    model = PlantModel(PlantParameters.paper())
    for fw, wind in (((0.0, 0.0), False), ((-0.0, 0.0), True), ((0.0, -0.0), True), ((1e-300, 0.0), True)):
        model.set_inputs(1.0, 1.0, -1.0, *fw)
        assert model._mode[-1] is wind and model._rk4_mode is STEPS[wind, False, False, False]


def test_a_drive_breaking_away_changes_the_mode_before_the_step():
    model = PlantModel(PlantParameters.paper())
    assert model.direction == [0, 0, 0]
    model.set_inputs(10.0, 0.0, -0.98)            # far past the X drive's breakaway
    s = model.s
    assert model._rk4_mode(model, s, H, True) is None and model.direction == [1, 0, 0]
    assert model._rk4_mode is STEPS[False, True, False, False]
    new = model._rk4_mode(model, s, H, True)
    assert new is not None and new[5] > 0.0 and bits(new) == bits(reference_step(model, s, H))
    # without release the step stays in its mode
    model.direction = [0, 0, 0]
    model._set_mode()
    assert model._rk4_mode(model, s, H) == s[:5] + s[5:]     # every drive stuck, the load at rest


def test_the_generated_module_is_that_of_the_template():
    assert rk4.TARGET.read_text() == rk4.module_source(), "run: python -m crane_plant_fmu.rk4"
    assert set(STEPS) == set(MODES) and len(set(STEPS.values())) == 16


def test_the_source_of_a_mode_leaves_out_what_is_zero_in_it():
    calm_hoist_stuck = rk4.source(False, (True, True, False))
    assert "fwx" not in calm_hoist_stuck.split("= model._mode")[1] and "il *" not in calm_hoist_stuck
    assert "vl2" not in calm_hoist_stuck and "\n        l,\n" in calm_hoist_stuck
    full = rk4.source(True, (True, True, True))
    assert full.count("sin(") == 8 and "w1 * fwx + Sy * fwy" in full and "el = il * (fl - Bl * vl4)" in full


# -- against the core before issue 15 -----------------------------------------------------------
#: sha256 of sin/cos of 1999 angles on the platform the fingerprints below were taken on
LIBM = "17335fac11722e833653f5b798ebd3aec07e00fabb2b985ae76d617813b0eef9"
#: sha256 of every state and output (float.hex) of each run, by the core of commit fc894b3
BEFORE = {
    "stick-slip": "442b5772679375b6a61e65aafb1295eb50ef5d062d9baccb05b16a4b2dead636",
    "frictionless-wind": "eb87b2d161e0553aba5dbd5bd50e8f942e49ec151a5b3cb3382953d8f5287990",
    "stuck-swing": "88ab137fbaeedec39b1cc7a962dd7ad45a9eb1442893b03dc8320727f93d1399",
}
SCENARIOS = {
    # the bench profile: friction on, drives sticking and slipping, the hoist mostly stuck
    "stick-slip": (dict(), 800, lambda k: (6.0 * math.sin(0.7 * k * H), 5.0 * math.cos(0.5 * k * H),
                                           -0.98 + 0.5 * math.sin(k * H), 0.0, 0.0)),
    # frictionless, all axes moving, wind
    "frictionless-wind": (dict(friction=False, theta_x0=0.05, theta_y0=-0.03), 600,
                          lambda k: (6.0 if k < 200 else -5.0, 3.0 * math.sin(0.01 * k), -1.2 + 0.4 * math.sin(0.02 * k),
                                     0.2 * math.sin(0.005 * k), -0.3 if 300 < k < 400 else 0.0)),
    # friction on, swinging with every drive stuck, gusts, noisy encoders, sub-steps
    "stuck-swing": (dict(theta_x0=0.4, theta_y0=-0.3, l0=0.5, encoder_noise=1.5, noise_seed=3, max_substep=0.004), 500,
                    lambda k: (0.0, 0.0, -0.98, 0.5 if 100 < k < 150 else 0.0, -0.4 if 200 < k < 260 else 0.0)),
}


def libm_fingerprint():
    digest = hashlib.sha256()
    for i in range(1, 2000):
        t = 0.0007 * i * (-1) ** i
        digest.update(f"{math.sin(t).hex()} {math.cos(t).hex()}".encode())
    return digest.hexdigest()


@pytest.mark.skipif(libm_fingerprint() != LIBM, reason="this platform's sin/cos differ from those the "
                    "fingerprints were taken with: only the mode-by-mode comparison above applies")
@pytest.mark.parametrize("name", list(SCENARIOS))
def test_runs_are_those_of_the_core_before_bit_for_bit(name):
    params, steps, inputs = SCENARIOS[name]
    model = PlantModel(PlantParameters.paper(**params))
    digest = hashlib.sha256()
    for k in range(steps):
        model.set_inputs(*inputs(k))
        model.step(H, k * H)
        digest.update(" ".join(v.hex() for v in (*model.s, *model.outputs())).encode())
    assert digest.hexdigest() == BEFORE[name]
