"""The LQR design: DARE by hand, the ZOH, the closed loop over the rope range, refusals of the weights."""
import math

import numpy as np
import pytest

from lqr_controller_fmu.design import (
    DesignError,
    Drive,
    continuous_model,
    discrete_model,
    discretize,
    gain_table,
    interpolate,
    lqr_gain,
    observer_loop,
    spectral_radius,
    weight_matrices,
)
from lqr_controller_fmu.model import LqrController, LqrError, LqrParameters, swing_gains
from lqr_controller_fmu.variables import L_MAX, L_MIN, TABLE_3, WEIGHTS

T = 0.01
R = 13e-3 * 37.5e-3
DRIVES = {"x": Drive(75e-4, 96.3e-3, 14e-4, R, 0.8, 9.81), "y": Drive(40e-4, 97.5e-3, 14e-4, R, 0.8, 9.81)}


def test_scalar_dare_by_hand():
    """x(k+1) = x + u, q = r = 1: P^2 - P - 1 = 0, P = golden ratio, K = P/(1 + P)."""
    K, P = lqr_gain(np.array([[1.0]]), np.array([[1.0]]), np.array([[1.0]]), np.array([[1.0]]))
    phi = (1.0 + math.sqrt(5.0)) / 2.0
    assert P[0, 0] == pytest.approx(phi, abs=1e-12)
    assert K[0, 0] == pytest.approx(phi / (1.0 + phi), abs=1e-12) == pytest.approx(phi - 1.0, abs=1e-12)


@pytest.mark.parametrize("a, b, q, r", [(1.2, 0.5, 2.0, 0.3), (0.9, 2.0, 0.1, 5.0)])
def test_scalar_dare_closed_form(a, b, q, r):
    # b^2 P^2 + (r - q b^2 - a^2 r) P - q r = 0, the positive root; K = a b P/(r + b^2 P)
    c1 = r - q * b * b - a * a * r
    P = (-c1 + math.sqrt(c1 * c1 + 4.0 * b * b * q * r)) / (2.0 * b * b)
    K, Pn = lqr_gain(np.array([[a]]), np.array([[b]]), np.array([[q]]), np.array([[r]]))
    assert Pn[0, 0] == pytest.approx(P, rel=1e-12)
    assert K[0, 0] == pytest.approx(a * b * P / (r + b * b * P), rel=1e-12)
    assert abs(a - b * K[0, 0]) < 1.0


def test_zoh_of_a_double_integrator():
    Phi, Gamma = discretize(np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]]), T)
    assert Phi == pytest.approx(np.array([[1.0, T], [0.0, 1.0]]), abs=1e-15)
    assert Gamma.ravel() == pytest.approx([T * T / 2, T], abs=1e-15)


@pytest.mark.parametrize("l", [0.05, 0.25])
def test_the_zoh_exponential_agrees_with_scipys(l):
    from scipy.linalg import expm

    from lqr_controller_fmu.design import expm_small

    A, B, _ = continuous_model(DRIVES["y"], l)
    M = np.zeros((5, 5))
    M[:4, :4], M[:4, 4:] = A, B
    for h in (T, 0.1, 1.0):
        exact = expm(M * h)
        assert np.abs(expm_small(M * h) - exact).max() <= 1e-13 * np.abs(exact).max()


def test_the_linearized_model_of_the_papers_equations():
    d = DRIVES["x"]
    A, B, B_f = continuous_model(d, 0.2)
    beta, gamma, kappa = d.B_e / d.J_e, R * 0.8 * 9.81 / d.J_e, d.K_e / d.J_e
    assert A[1, 1] == pytest.approx(-beta) and A[1, 2] == pytest.approx(gamma)   # the rope pulls the trolley
    assert A[3, 2] == pytest.approx(-(9.81 + gamma) / 0.2)                      # l theta'' = -g theta - x''
    assert B.ravel() == pytest.approx([0.0, kappa, 0.0, -kappa / 0.2])
    # without the drive's damping, the pendulum on a free trolley: eigenvalues +-j sqrt((g + gamma)/l)
    eig = np.linalg.eigvals(continuous_model(Drive(d.J_e, 0.0, d.K_e, R, 0.8, 9.81), 0.2)[0])
    assert max(abs(eig.imag)) == pytest.approx(math.sqrt((9.81 + gamma) / 0.2), rel=1e-9)
    # the friction input enters like a negative voltage of 1/K_e
    assert B_f.ravel() == pytest.approx(-B.ravel() / d.K_e)


def _table(axis, **weights):
    p = dict(WEIGHTS, **weights)
    Q, Rm = weight_matrices(p["q_d"], p["q_v"], p["q_theta"], p["q_omega"], p["q_d_theta"], p["r_u"])
    l1, l2 = TABLE_3[axis]["l1"], TABLE_3[axis]["l2"]
    return gain_table(DRIVES[axis], T, Q, Rm, L_MIN, L_MAX, 21, axis, observer=(l1, l2, *swing_gains(0.5, T)))


@pytest.mark.parametrize("axis", ["x", "y"])
def test_closed_loop_is_stable_at_every_rope_length_of_the_trajectories(axis):
    """Both trajectories' ropes lie in [l_high, l_low] = [0.05, 0.25] m (slow) and [0.10, 0.20] m (fast)."""
    table = _table(axis)
    l1, l2 = TABLE_3[axis]["l1"], TABLE_3[axis]["l2"]
    worst = 0.0
    for l in np.linspace(0.05, 0.25, 161):
        Phi, Gamma, _ = discrete_model(DRIVES[axis], l, T)
        K = np.array([interpolate(table.lengths, table.gains, l)])
        lqr = spectral_radius(Phi - Gamma @ K)
        with_observers = spectral_radius(observer_loop(DRIVES[axis], l, T, K, (l1, l2, *swing_gains(0.5, T))))
        assert lqr < 1.0 and with_observers < 1.0, l
        worst = max(worst, lqr, with_observers)
    assert worst <= table.worst_radius + 1e-9 or worst < 1.0


@pytest.mark.parametrize("axis", ["x", "y"])
def test_the_table_holds_the_riccati_gains_at_its_lengths(axis):
    table = _table(axis)
    Q, Rm = weight_matrices(*(WEIGHTS[k] for k in ("q_d", "q_v", "q_theta", "q_omega", "q_d_theta", "r_u")))
    for j in (0, 7, 20):
        Phi, Gamma, _ = discrete_model(DRIVES[axis], table.lengths[j], T)
        K, _ = lqr_gain(Phi, Gamma, Q, Rm)
        assert table.gains[j] == pytest.approx(tuple(K.ravel()), rel=1e-12)
        assert table.gain(table.lengths[j]) == pytest.approx(table.gains[j])
    mid = 0.5 * (table.lengths[3] + table.lengths[4])
    assert table.gain(mid) == pytest.approx(tuple(0.5 * (a + b) for a, b in zip(table.gains[3], table.gains[4])))
    assert table.gain(0.01) == table.gains[0] and table.gain(1.0) == table.gains[-1]     # clamped


@pytest.mark.parametrize("weights, words", [
    ({"q_d_theta": 2e6}, ["q_d_theta^2", "q_d*q_theta", "positive semidefinite"]),
    ({"q_theta": -1.0}, ["q_theta = -1", "positive semidefinite"]),
    ({"q_v": -5.0}, ["q_v = -5"]),
    ({"r_u": 0.0}, ["r_u = 0", "positive definite"]),
    ({"r_u": -1e-3}, ["r_u = -0.001"]),
    ({"q_omega": math.nan}, ["q_omega = nan", "not a finite"]),
])
def test_weights_that_are_not_positive_semidefinite_are_refused_by_name(weights, words):
    p = dict(WEIGHTS, **weights)
    with pytest.raises(DesignError) as err:
        weight_matrices(p["q_d"], p["q_v"], p["q_theta"], p["q_omega"], p["q_d_theta"], p["r_u"])
    for word in words:
        assert word in str(err.value), str(err.value)
    # the controller refuses them the same way (its error is the FMU's refusal)
    with pytest.raises(LqrError) as err2:
        LqrController(LqrParameters.paper(**weights))
    assert str(err2.value) == str(err.value)


def test_a_psd_cross_weight_is_accepted():
    LqrController(LqrParameters.paper(q_d_theta=5e5))            # 2.5e11 <= 1e12


@pytest.mark.parametrize("params, words", [
    ({"q_d": 0.0}, ["spectral radius", "unpenalized"]),
    ({"q_theta": 1e4, "q_omega": 1e2, "r_u": 1e-3}, ["with the controller's observers", "raise r_u"]),
    ({"l_min": 0.3, "l_max": 0.2}, ["l_min <= l_max"]),
    ({"l_min": 0.0}, ["0 < l_min"]),
    ({"n_grid": 1}, ["n_grid = 1"]),
    ({"swing_pole": 1.0}, ["swing_pole = 1.0", "[0, 1)"]),
    ({"rest_friction_band": -1.0}, ["rest_friction_band = -1.0"]),
    ({"rest_swing": -0.1}, ["rest_swing = -0.1"]),
])
def test_designs_that_cannot_work_are_refused(params, words):
    with pytest.raises(LqrError) as err:
        LqrController(LqrParameters.paper(**params))
    for word in words:
        assert word in str(err.value), str(err.value)
