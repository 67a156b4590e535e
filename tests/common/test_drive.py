"""The drive model both controllers share (``cranefmi.drive``): the ZOH of eqs. 16-21 and f_cf of (15).

The numbers below are worked out by hand from Table 1 (the exponential by its series), not by
the formula under test; an independent integration of the drive's differential equation
checks the signs of every term.
"""
import math

import pytest
from scipy.integrate import solve_ivp

from controller_fmu.design import ControllerParameters
from controller_fmu.disturbance import LoadDisturbance
from controller_fmu.model import ControllerModel
from cranefmi import drive
from cranefmi.drive import Zoh, coulomb, zoh
from lqr_controller_fmu import model as lqr_model
from lqr_controller_fmu.model import LqrController, LqrParameters

T_S = 0.01
#: Table 1: J_e [kg.m], B_e [kg.m/s], K_e [N.m/V] of the drives x and l
X = (75e-4, 96.3e-3, 14e-4)
HOIST = (66e-4, 24.5e-2, 14e-4)


def test_the_x_drive_by_hand():
    # x = B T/J = 96.3e-5/75e-4 = 0.1284; e^-x = 1 - 0.1284 + 0.0082433 - 0.0003528 + 0.0000113 - 0.0000003
    # = 0.8795015; b1 = (14e-4/96.3e-3) (1 - a1) = 0.01453790 * 0.1204985 = 1.751795e-3;
    # bd1 = 0.1204985/0.0963 = 1.251282
    z = zoh(*X, T_S)
    assert z.a1 == pytest.approx(0.8795015, rel=1e-7)
    assert z.b1 == pytest.approx(1.751795e-3, rel=1e-6)
    assert z.bd1 == pytest.approx(1.251282, rel=1e-6)


def test_the_hoist_drive_by_hand():
    # x = 24.5e-4/66e-4 = 0.3712121; e^-x = 1 - 0.3712121 + 0.0688992 - 0.0085254 + 0.0007912 - 0.0000587
    # + 0.0000036 - 0.0000002 = 0.6898976; bd1 = 0.3101024/0.245 = 1.265724; b1 = 14e-4 bd1 = 1.772014e-3
    z = zoh(*HOIST, T_S)
    assert z.a1 == pytest.approx(0.6898976, rel=1e-6)
    assert z.bd1 == pytest.approx(1.265724, rel=1e-6)
    assert z.b1 == pytest.approx(1.772014e-3, rel=1e-6)


@pytest.mark.parametrize("J, B, K", [X, HOIST, (40e-4, 97.5e-3, 14e-4)])
@pytest.mark.parametrize("v0, u, f_d", [(0.0, 1.0, 0.0), (0.0, 0.0, 1e-3), (0.3, -5.0, 2e-3), (-0.1, 24.0, -1e-3)])
def test_one_sample_is_the_drive_equation_integrated_over_it(J, B, K, v0, u, f_d):
    """v(k+1) = a1 v(k) + b1 u(k) - b_d1 f_d(k) solves J v' + B v = K u - f_d with u, f_d held."""
    exact = solve_ivp(lambda t, v: [(K * u - f_d - B * v[0]) / J], (0.0, T_S), [v0], rtol=1e-12, atol=1e-15).y[0, -1]
    z = zoh(J, B, K, T_S)
    assert z.a1 * v0 + z.b1 * u - z.bd1 * f_d == pytest.approx(exact, rel=1e-9, abs=1e-15)


def test_no_damping_is_the_limit():
    """B_e = 0 (allowed): a1 = 1 and (1 - a1)/B_e is its limit T_s/J_e, no division by zero."""
    z = zoh(75e-4, 0.0, 14e-4, T_S)
    assert z == Zoh(a1=1.0, b1=14e-4 * (T_S / 75e-4), bd1=T_S / 75e-4)
    assert z.b1 == pytest.approx(1.866667e-3, rel=1e-6)          # 14e-4 * 0.01/75e-4 by hand
    tiny = zoh(75e-4, 1e-9, 14e-4, T_S)
    assert tiny.b1 == pytest.approx(z.b1, rel=1e-8) and tiny.bd1 == pytest.approx(z.bd1, rel=1e-8)


def test_little_damping_keeps_full_precision():
    """1 - a1 from expm1: with x = B T/J = 1.33e-6, (1 - e^-x)/B = (T/J)(1 - x/2 + x^2/6) to the last bits,
    which 1 - exp(-x) would miss by some 1e-11."""
    J, B = 75e-4, 1e-6
    x = B * T_S / J
    assert zoh(J, B, 14e-4, T_S).bd1 == pytest.approx(T_S / J * (1 - x / 2 + x * x / 6), rel=1e-15)


def test_friction_by_the_sign_of_the_reference_velocity():
    alpha1, alpha2 = 23e-4, 21e-4        # Table 1, x: two values, so that a swap shows
    assert coulomb(0.2, alpha1, alpha2) == alpha1
    assert coulomb(5e-324, alpha1, alpha2) == alpha1
    assert coulomb(-0.2, alpha1, alpha2) == -alpha2
    assert coulomb(-5e-324, alpha1, alpha2) == -alpha2
    for at_rest in (0.0, -0.0):
        f = coulomb(at_rest, alpha1, alpha2)
        assert f == 0.0 and math.copysign(1.0, f) == 1.0


def test_both_controllers_use_the_one_model():
    assert not hasattr(lqr_model, "Zoh") and lqr_model.coulomb is drive.coulomb
    paper = ControllerModel(ControllerParameters.paper())
    lqr = LqrController(LqrParameters.paper())
    p = ControllerParameters.paper()
    for axis, lqr_axis in (("x", lqr.x), ("y", lqr.y), ("l", lqr.hoist)):
        z = zoh(p.axis("J_e", axis), p.axis("B_e", axis), p.axis("K_e", axis), p.T_s)
        design = paper.designs[axis]
        assert (design.a1, design.b1, design.bd1) == (z.a1, z.b1, z.bd1)
        assert (lqr_axis.a1, lqr_axis.b1, lqr_axis.bd1) == (z.a1, z.b1, z.bd1)
    # the controller's computed disturbance at rest, hanging straight: only the friction term is left
    disturbance = LoadDisturbance.from_parameters(p)
    for v in (0.1, -0.1, 0.0):
        f_hat = disturbance.compute(0.0, 0.0, 0.0, 0.0, 0.4, 0.0, 0.0, 0.0, v, v, 0.0)
        assert f_hat[:2] == (coulomb(v, p.alpha1_x, p.alpha2_x), coulomb(v, p.alpha1_y, p.alpha2_y))
