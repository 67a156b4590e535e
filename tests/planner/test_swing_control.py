"""Load swing control a_corr = K_theta H_theta^-1 theta_dot (paper eqs. 31-43)."""
import math

import numpy as np
import pytest

from planner_fmu.model import Planner, PlannerParameters, swing_correction
from planner_fmu.variables import ZONE_ACCELERATING, ZONE_CONSTANT, ZONE_DECELERATING, ZONE_REST

from .helpers import run_core

RNG = np.random.default_rng(20190805)


def _expected(kx, ky, tx, wx, ty, wy):
    """K_theta H_theta^-1 theta_dot with H_theta of the spec, inverted numerically."""
    H = np.array([[math.cos(tx) * math.cos(ty), 0.0],
                  [-math.sin(tx) * math.sin(ty), math.cos(ty)]])
    return np.diag([kx, ky]) @ np.linalg.solve(H, np.array([wx, wy]))


def _random_inputs(n, max_angle=1.3):
    return zip(RNG.uniform(-max_angle, max_angle, n), RNG.normal(0, 0.5, n),
               RNG.uniform(-max_angle, max_angle, n), RNG.normal(0, 0.5, n))


def test_function_equals_the_numerical_inverse_at_random_angles():
    for tx, wx, ty, wy in _random_inputs(2000):
        kx, ky = RNG.uniform(0.0, 1.0, 2)
        got = swing_correction(kx, ky, tx, wx, ty, wy)
        np.testing.assert_allclose(got, _expected(kx, ky, tx, wx, ty, wy), rtol=1e-10, atol=1e-14)


def test_the_exact_inverse_is_used_not_the_small_angle_form():
    tx, ty, wx, wy = 0.6, -0.5, 0.3, 0.2
    exact = _expected(0.17, 0.17, tx, wx, ty, wy)
    small_angle = 0.17 * np.array([wx, wy])
    got = swing_correction(0.17, 0.17, tx, wx, ty, wy)
    np.testing.assert_allclose(got, exact, rtol=1e-12)
    assert abs(got[0] - small_angle[0]) > 0.01 and abs(got[1] - small_angle[1]) > 0.01


def test_planner_applies_it_in_the_accelerating_and_constant_zones_only():
    """Random swing estimates at every sample of a whole experiment (gains differ per axis).

    In the accelerating and constant zones a_corr is K_theta H_theta^-1 theta_dot; in the
    decelerating zone the command is the re-planned constant whatever the swing does, and
    every transition still ends on its goal.
    """
    planner = Planner(PlannerParameters.paper(k_theta_x=0.2, k_theta_y=0.31))
    plan = planner.plan
    seen = set()
    decelerating = {}
    ends = {}
    for tx, wx, ty, wy in _random_inputs(5400, max_angle=0.15):
        # small rates keep the reference within the rig's limits; angles still random
        wx, wy = 0.02 * wx, 0.02 * wy
        zone, transition = planner.zone, planner.transition
        out = planner.step(1, tx, wx, ty, wy)
        a_x_cmd, a_y_cmd, _, a_x_ref, a_y_ref, a_x_corr, a_y_corr = out[6:13]
        seen.add(zone)
        if zone in (ZONE_ACCELERATING, ZONE_CONSTANT):
            np.testing.assert_allclose((a_x_corr, a_y_corr), _expected(0.2, 0.31, tx, wx, ty, wy),
                                       rtol=1e-10, atol=1e-15)
            assert a_x_cmd == a_x_ref + a_x_corr and a_y_cmd == a_y_ref + a_y_corr
        else:
            assert (a_x_corr, a_y_corr) == (0.0, 0.0)
            if zone == ZONE_DECELERATING:
                decelerating.setdefault(transition, set()).add((a_x_cmd, a_y_cmd))
            else:
                assert (a_x_cmd, a_y_cmd) == (0.0, 0.0)
                ends.setdefault(transition, (out[0], out[2]))
    assert seen == {ZONE_ACCELERATING, ZONE_CONSTANT, ZONE_DECELERATING, ZONE_REST}
    assert len(decelerating) == 6 and all(len(commands) == 1 for commands in decelerating.values())
    for transition, (x, y) in ends.items():
        goal = (plan.xf, plan.yf) if transition % 2 == 1 else (plan.x0, plan.y0)
        assert abs(x - goal[0]) <= 1e-9 and abs(y - goal[1]) <= 1e-9, transition


def test_the_planners_written_out_correction_is_swing_correction_bit_for_bit():
    """``Planner.sample`` inlines K_theta H_theta^-1 theta_dot for speed: the same floats as
    :func:`swing_correction`, the readable statement, at every sample of a whole experiment."""
    planner = Planner(PlannerParameters.paper(k_theta_x=0.2, k_theta_y=0.31))
    compared = 0
    for tx, wx, ty, wy in _random_inputs(5400, max_angle=0.15):
        wx, wy = 0.02 * wx, 0.02 * wy
        zone = planner.zone
        a_x_corr, a_y_corr = planner.step(1, tx, wx, ty, wy)[11:13]
        if zone in (ZONE_ACCELERATING, ZONE_CONSTANT):
            assert (a_x_corr, a_y_corr) == swing_correction(0.2, 0.31, tx, wx, ty, wy)
            compared += 1
    assert compared > 1000


def test_switch_off_means_no_correction():
    _, rows = run_core(swing_control=False, rates=lambda p: (0.4, -0.3), theta=lambda p: (0.1, 0.05))
    assert all(r["a_x_corr"] == 0.0 and r["a_y_corr"] == 0.0 for r in rows)


def test_correction_enters_the_reference_model():
    """v_ref(k+1) = v_ref(k) + T_s*uc(k) with uc = a_ref + a_corr (eq. 24)."""
    _, rows = run_core(n_steps=300, rates=lambda p: (0.05 * math.sin(p.k / 20), 0.03 * math.cos(p.k / 15)),
                       theta=lambda p: (0.02 * math.cos(p.k / 20), -0.01))
    for a, b in zip(rows, rows[1:]):
        if a["zone"] == b["zone"]:
            assert b["v_x_ref"] == pytest.approx(a["v_x_ref"] + 0.01 * a["a_x_cmd"], abs=1e-15)
            assert b["x_ref"] == pytest.approx(a["x_ref"] + 0.01 * a["v_x_ref"], abs=1e-15)
            assert b["v_y_ref"] == pytest.approx(a["v_y_ref"] + 0.01 * a["a_y_cmd"], abs=1e-15)
    assert any(r["a_x_corr"] != 0.0 for r in rows)


def test_correction_damps_the_linearized_swing():
    """Sign check: with a_corr fed to the trolley, the swing equation (4) gains damping.

    Small-angle (4) with the trolley acceleration a_corr = k*theta_dot (constant rope):
    l*theta'' + k*theta' + g*theta = 0; the swing energy must decay like exp(-k t/l)
    (a correction of the wrong sign would make it grow like exp(+k t/l)).
    """
    l, g, k, dt = 0.2, 9.81, 0.17, 1e-4
    theta, omega = 0.05, 0.0
    for _ in range(int(2.0 / dt)):
        a = swing_correction(k, k, theta, omega, 0.0, 0.0)[0]
        alpha = -(math.cos(theta) * a + g * math.sin(theta)) / l
        omega += dt * alpha
        theta += dt * omega
    energy = 0.5 * l * omega ** 2 + g * (1 - math.cos(theta))
    ratio = energy / (g * (1 - math.cos(0.05)))
    assert ratio == pytest.approx(math.exp(-k * 2.0 / l), rel=0.05)
