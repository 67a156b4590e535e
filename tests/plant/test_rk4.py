"""The fast kernels (``crane_plant_fmu.rk4_modes``) are RK4 over the readable laws, bit for bit.

The plant's step is cheaper for executing fewer floating-point operations, never different
ones: every mode's kernel is compared with the classical RK4 written plainly over
:func:`crane_plant_fmu.dynamics.accelerations` (the law, stated once), float for float, signs of
zero included, and its breakaway decisions with :func:`crane_plant_fmu.dynamics.breakaway`;
whole runs are compared with fingerprints of the core as it was before the kernels.
"""
import hashlib
import itertools
import math
from pathlib import Path

import numpy as np
import pytest

from crane_plant_fmu import rk4, rk4_modes
from crane_plant_fmu.dynamics import Breakaway, accelerations, breakaway
from crane_plant_fmu.model import PlantModel, PlantParameters

H = 0.01
MODES = list(itertools.product((False, True), repeat=4))      # (wind, x, y, l sliding)
KERNELS = rk4_modes.KERNELS
NO_TRIG = (None, 0.0, 1.0, 0.0, 1.0)                          # no sines and cosines to reuse


def reference_step(mode, u, fw, s, h):
    """Classical RK4 over ``dynamics.accelerations`` in ``mode`` with the inputs u, fw, written plainly."""
    x, y, l, tx, ty, vx, vy, vl, wx, wy = s
    L = l + mode.l_hook
    h2 = 0.5 * h
    v1 = (vx, vy, vl, wx, wy)
    a1 = accelerations(mode, u, fw, L, tx, ty, *v1)[:5]
    v2 = tuple(v + h2 * a for v, a in zip(v1, a1))
    a2 = accelerations(mode, u, fw, L + h2 * vl, tx + h2 * wx, ty + h2 * wy, *v2)[:5]
    v3 = tuple(v + h2 * a for v, a in zip(v1, a2))
    a3 = accelerations(mode, u, fw, L + h2 * v2[2], tx + h2 * v2[3], ty + h2 * v2[4], *v3)[:5]
    v4 = tuple(v + h * a for v, a in zip(v1, a3))
    a4 = accelerations(mode, u, fw, L + h * v3[2], tx + h * v3[3], ty + h * v3[4], *v4)[:5]
    h6 = h / 6.0
    positions = tuple(q + h6 * (b + 2.0 * (c + d) + e) for q, b, c, d, e in zip((x, y, l, tx, ty), v1, v2, v3, v4))
    velocities = tuple(v + h6 * (b + 2.0 * (c + d) + e) for v, b, c, d, e in zip(v1, a1, a2, a3, a4))
    return positions + velocities


def bits(state):
    return [v.hex() for v in state]


def model_in_mode(rng, wind, sliding, l_hook):
    """A frictional model at a random state in the given mode (a stuck drive at velocity +0.0).

    The voltages of stuck drives lie around their breakaway levels, so that some break away
    (either way) and some hold.
    """
    model = PlantModel(PlantParameters.paper(l_hook=l_hook))
    u = (rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-2.5, 0.5))
    # winds of every kind for the wind mode, including signed zeros; none (+0.0) otherwise
    fw = (rng.choice([rng.uniform(-2, 2), 0.0, -0.0]), rng.choice([rng.uniform(-2, 2), -0.0])) if wind else (0.0, 0.0)
    model.direction = [int(rng.choice([-1, 1])) if moving else 0 for moving in sliding]
    model.set_inputs(*u, *fw)
    model._set_mode()
    assert model._kernel is KERNELS[(wind, *sliding)]
    assert model._mode.wind is wind and model._mode.direction == tuple(model.direction)
    v = [float(rng.uniform(-1.5, 1.5)) if moving else 0.0 for moving in sliding]
    rates = rng.uniform(-2, 2, 2)
    if rng.uniform() < 0.3:     # at rest: the new velocities are h/6 times the sums of the accelerations alone
        v, rates = [0.0, 0.0, 0.0], [0.0, 0.0]
    s = (*rng.uniform(-1, 1, 2), rng.uniform(0.1, 1.0), *rng.uniform(-1.2, 1.2, 2), *v, *rates)
    return model, tuple(float(c) for c in s)


@pytest.mark.parametrize("mode", MODES, ids=lambda m: rk4._name(m[0], m[1:]))
def test_every_kernel_is_rk4_over_the_readable_laws_bit_for_bit(mode):
    wind, *sliding = mode
    kernel = KERNELS[mode]
    rng = np.random.default_rng(sum(b << i for i, b in enumerate(mode)))
    decisions = set()
    for l_hook in (0.0, 0.3):
        for _ in range(60):
            model, s = model_in_mode(rng, wind, sliding, l_hook)
            record, direction, u, fw = model._mode, list(model.direction), model.u, model.f_wind
            h = float(rng.choice([0.01, 0.004, 0.0371]))
            want = bits(reference_step(record, u, fw, s, h))
            new, decision = kernel(record, u, fw, s, h, NO_TRIG)
            assert decision is None and bits(new) == want
            # the sines and cosines reused from outputs() are the same numbers
            model.outputs(s)
            assert model._trig[0] is s
            new, decision = kernel(record, u, fw, s, h, model._trig)
            assert decision is None and bits(new) == want
            # with release: the readable breakaway rule's decision, or the same step
            expected = breakaway(record, u, fw, s)
            new, decision = kernel(record, u, fw, s, h, model._trig, True)
            assert decision == expected
            assert (new is None) if expected is not None else bits(new) == want
            decisions.add(decision)
            # a kernel decides, it changes nothing
            assert model._mode is record and model.direction == direction
    if all(sliding):
        assert decisions == {None}
    else:               # the states above reach both outcomes, and both directions
        assert None in decisions and {d.sign for d in decisions if d is not None} == {-1, 1}, decisions


def holding_voltages(model, s, targets):
    """Voltages of the stuck drives whose holding torque at ``s`` is ``targets[i]`` [N.m].

    A stuck drive's voltage does not enter the tension (its D^-1 is 0), so the torque
    r_i (K_ei u_i / r_i + lambda w_i) is solved for u_i; the sliding drives keep theirs.
    """
    _, _, l, tx, ty, vx, vy, vl, wx, wy = s
    tension = accelerations(model._mode, model.u, model.f_wind, l + model.l_hook, tx, ty, vx, vy, vl, wx, wy)[5]
    w = (math.sin(tx) * math.cos(ty), math.sin(ty), 1.0)
    return [u if d != 0 else (targets[i] / model.r[i] - tension * w[i]) / model.gain[i]
            for i, (u, d) in enumerate(zip(model.u, model.direction))]


@pytest.mark.parametrize("mode", [m for m in MODES if not all(m[1:])], ids=lambda m: rk4._name(m[0], m[1:]))
def test_every_kernel_breaks_away_at_the_levels_of_the_rule(mode):
    """Each stuck drive just inside and just past alpha1 and -alpha2, the others holding nothing."""
    wind, *sliding = mode
    kernel = KERNELS[mode]
    rng = np.random.default_rng(100 + sum(b << i for i, b in enumerate(mode)))
    for _ in range(10):
        model, s = model_in_mode(rng, wind, sliding, float(rng.choice([0.0, 0.3])))
        for axis in (i for i in range(3) if not sliding[i]):
            for sign, level in ((1, model.alpha1[axis]), (-1, -model.alpha2[axis])):
                for factor, moves in ((1.0 - 1e-9, False), (1.0 + 1e-9, True)):
                    targets = [0.0, 0.0, 0.0]
                    targets[axis] = factor * level
                    model.set_inputs(*holding_voltages(model, s, targets), *model.f_wind)
                    expected = Breakaway(axis, sign) if moves else None
                    assert breakaway(model._mode, model.u, model.f_wind, s) == expected
                    new, decision = kernel(model._mode, model.u, model.f_wind, s, H, NO_TRIG, True)
                    assert decision == expected and (new is None) == moves


def at_rest(theta_x=0.0, u=(0.0, 0.0, 0.0), **params):
    """A frictional model at rest, every drive stuck, with the inputs u [V]; and its state."""
    model = PlantModel(PlantParameters.paper(theta_x0=theta_x, **params))
    model.set_inputs(*u)
    assert model.direction == [0, 0, 0]
    return model, model.s


def hold(p, axis, u, theta_x=0.0):
    """Holding torque of a stuck drive at rest, by hand [N.m]: K_e u + r lambda w.

    At rest lambda = m g C_x (no swing rate: T = g C_x, the trolleys stuck), w = (S_x, 0, 1).
    """
    K = (p.K_ex, p.K_ey, p.K_el)[axis]
    r = p.r(("x", "y", "l")[axis])
    w = (math.sin(theta_x), 0.0, 1.0)[axis]
    return K * u + r * p.m * p.g * math.cos(theta_x) * w


@pytest.mark.parametrize("axis, u, theta_x, expected", [
    # K_ex u = 2.8e-3 > alpha1_x = 2.3e-3; 2.1e-3 holds; -2.24e-3 < -alpha2_x = -2.1e-3
    (0, 2.0, 0.0, Breakaway(0, 1)), (0, 1.5, 0.0, None), (0, -1.6, 0.0, Breakaway(0, -1)),
    # the rope's pull along w_x = S_x C_y adds r_x m g C_x S_x = 3.8e-4 N.m, or takes it away
    (0, 1.5, 0.1, Breakaway(0, 1)), (0, 1.5, -0.1, None),
    (1, -1.0, 0.0, Breakaway(1, -1)), (1, 0.9, 0.0, None),
    # the hoist: r_l m g = 1.38e-3 N.m > alpha1_l = 1.3e-3 N.m, so at 0 V the load sinks
    (2, 0.0, 0.0, Breakaway(2, 1)), (2, -0.98, 0.0, None), (2, -2.5, 0.0, Breakaway(2, -1)),
])
def test_the_breakaway_rule_by_hand(axis, u, theta_x, expected):
    voltages = [0.0, 0.0, -0.98]            # the others held: the trolleys idle, the hoist balanced
    voltages[axis] = u
    model, s = at_rest(theta_x, voltages)
    p = model.p
    torque = hold(p, axis, u, theta_x)
    alpha1 = (p.alpha1_x, p.alpha1_y, p.alpha1_l)[axis]
    alpha2 = (p.alpha2_x, p.alpha2_y, p.alpha2_l)[axis]
    assert (torque > alpha1) == (expected == Breakaway(axis, 1))
    assert (torque < -alpha2) == (expected == Breakaway(axis, -1))
    assert breakaway(model._mode, model.u, model.f_wind, s) == expected
    _, decision = model._kernel(model._mode, model.u, model.f_wind, s, H, NO_TRIG, True)
    assert decision == expected


def decide(model, s):
    """The breakaway decision at s, of the readable rule; the kernel's must be the same."""
    decision = breakaway(model._mode, model.u, model.f_wind, s)
    assert model._kernel(model._mode, model.u, model.f_wind, s, H, NO_TRIG, True)[1] == decision
    return decision


def test_the_drive_furthest_past_its_level_goes_first():
    p = PlantParameters.paper()
    # x 0.5e-3 N.m past alpha1_x, the hoist at 0 V 0.077e-3 past alpha1_l
    model, s = at_rest(u=(2.0, 0.0, 0.0))
    assert hold(p, 0, 2.0) - p.alpha1_x > hold(p, 2, 0.0) - p.alpha1_l > 0.0
    assert decide(model, s) == Breakaway(0, 1)
    # y further past, negative: -1.4 V gives -1.96e-3 against alpha2_y = 1.1e-3
    model, s = at_rest(u=(2.0, -1.4, 0.0))
    assert decide(model, s) == Breakaway(1, -1)
    # a tie goes to the first axis: y made the same drive as x (w_y = S_y = 0 at rest)
    model, s = at_rest(u=(2.0, 2.0, -0.98), J_ey=p.J_ex, B_ey=p.B_ex, r_gy=p.r_gx, R_py=p.R_px,
                       alpha1_y=p.alpha1_x, alpha2_y=p.alpha2_x)
    forces = model._mode.drive_forces(model.u)
    assert forces[0] == forces[1] and model._mode.stiction.rx == model._mode.stiction.ry
    assert decide(model, s) == Breakaway(0, 1)


def test_no_wind_is_plus_zero_on_both_axes():
    model = PlantModel(PlantParameters.paper())
    for fw, wind in (((0.0, 0.0), False), ((-0.0, 0.0), True), ((0.0, -0.0), True), ((1e-300, 0.0), True)):
        model.set_inputs(1.0, 1.0, -1.0, *fw)
        assert model._mode.wind is wind and model._kernel is KERNELS[wind, False, False, False]


def test_the_model_applies_a_breakaway_before_the_step():
    model = PlantModel(PlantParameters.paper())
    assert model.direction == [0, 0, 0]
    model.set_inputs(10.0, 0.0, -0.98)            # far past the X drive's breakaway
    s, stuck, u, fw = model.s, model._mode, model.u, model.f_wind
    assert model._kernel(stuck, u, fw, s, H, NO_TRIG, True) == (None, Breakaway(0, 1))
    assert model.direction == [0, 0, 0] and model._mode is stuck
    new = model._rk4(s, H, True)
    assert model.direction == [1, 0, 0] and model._kernel is KERNELS[False, True, False, False]
    # sliding positive: the friction alpha1_x per drive ratio, and the X drive's mass
    assert model._mode.direction == (1, 0, 0) and stuck.cx == stuck.ix == 0.0
    assert model._mode.cx == model.alpha1[0] / model.r[0] and model._mode.ix == model.inv_mass[0]
    assert new[5] > 0.0 and bits(new) == bits(reference_step(model._mode, u, fw, s, H))
    # without release the step stays in its mode: every drive stuck, the load at rest
    assert KERNELS[False, False, False, False](stuck, u, fw, s, H, NO_TRIG) == (s, None)


def test_the_generated_module_is_that_of_the_template_and_marked():
    text = rk4.TARGET.read_text()
    assert text == rk4.module_source(), "run: python -m crane_plant_fmu.rk4"
    assert text.splitlines()[0] == rk4.GENERATED and "do not edit" in rk4.GENERATED
    assert set(KERNELS) == set(MODES) and len(set(KERNELS.values())) == 16
    attributes = (Path(__file__).parents[2] / ".gitattributes").read_text().splitlines()
    assert "crane_plant_fmu/rk4_modes.py linguist-generated=true -diff" in attributes


def test_the_source_of_a_mode_leaves_out_what_is_zero_in_it():
    calm_hoist_stuck = rk4.source(False, (True, True, False))
    assert "fwx" not in calm_hoist_stuck and "il *" not in calm_hoist_stuck and "mode.il" not in calm_hoist_stuck
    assert "vl2" not in calm_hoist_stuck and "\n        l,\n" in calm_hoist_stuck
    assert "mode.kl * ul - mode.cl + lam" in calm_hoist_stuck      # the stuck hoist's breakaway
    full = rk4.source(True, (True, True, True))
    assert full.count("sin(") == 8 and "w1 * fwx + Sy * fwy" in full and "el = il * (fl - bl * vl4)" in full
    assert "if release:" not in full                     # nothing is stuck: nothing breaks away


# -- against the core before the kernels ----------------------------------------------------------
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
