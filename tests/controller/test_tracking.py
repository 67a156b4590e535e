r"""Axis-only closed loop around the paper's discrete model, with a known disturbance sequence.

The test simulates :math:`s(k+1) = A s(k) + B u(k) + W_d f_d(k)` (the paper's model, built in
``paper.py``) under the core's :class:`AxisController`.  With the tracking error
:math:`e = s_{ref} - s` and the estimation error :math:`\tilde s = s - \hat s`, (22), (23),
(27) and the identities of section 4.2 give

.. math::
    e(k+1) = (A - BK)\,e(k) - BK\,\tilde s(k) - W_d\,\delta(k),\qquad
    \tilde s(k+1) = (A - LC)\,\tilde s(k) + W_d\,\delta(k),\qquad \delta = f_d - \hat f_d,

(the paper's (47) with its own sign conventions).  So with :math:`\hat f_d = f_d` a reference
that starts at the plant's state is tracked exactly, and with a mismatch the error is the
convolution of :math:`\delta` with that system's impulse response, bounded by its l1 norm
times :math:`\max|\delta|`.
"""

import numpy as np
import pytest

from controller_fmu.design import AxisDesign
from controller_fmu.law import AxisController

from . import paper

AXES = ("x", "y", "l")
N = 400


def reference(n=N, accel=0.2, t_acc=40, t_const=150):
    """Reference model (24): trapezoidal velocity from rest (ramp in position), uc as commanded."""
    uc = np.zeros(n)
    uc[:t_acc] = accel
    uc[t_acc + t_const:2 * t_acc + t_const] = -accel
    d, v = np.zeros(n), np.zeros(n)
    d[0] = 0.3
    for k in range(n - 1):
        d[k + 1] = d[k] + paper.T_S * v[k]
        v[k + 1] = v[k] + paper.T_S * uc[k]
    return d, v, uc


def disturbance(n=N):
    """A load disturbance of the rig's size [N.m]: friction level, a swing-like part, a step."""
    k = np.arange(n)
    return 2e-3 + 8e-4 * np.sin(0.07 * k) + 5e-4 * (k > 220)


def controller(axis):
    p = paper.TABLE_1[axis]
    k1, k2 = paper.TABLE_3[axis]["K"]
    l1, l2 = paper.TABLE_3[axis]["L"]
    design = AxisDesign.from_physical(p["J_e"], p["B_e"], p["K_e"], paper.T_S, k1, k2, l1, l2)
    return AxisController(design, paper.U_MAX, True)


def closed_loop(axis, f_d, f_hat):
    """Simulate; return tracking errors e (n x 2), estimation errors (n x 2) and u."""
    A, B, W, C, K, L = paper.matrices(axis)
    d_ref, v_ref, uc = reference()
    ctrl = controller(axis)
    s = np.array([d_ref[0], 0.0])          # the plant starts at rest where the reference starts
    e, est, u = np.zeros((N, 2)), np.zeros((N, 2)), np.zeros(N)
    for k in range(N):
        if k == 0:
            ctrl.start(s[0])
        e[k] = (d_ref[k] - s[0], v_ref[k] - s[1])
        est[k] = (s[0] - ctrl.d_hat, s[1] - ctrl.v_hat)
        u[k] = ctrl.update(s[0], d_ref[k], v_ref[k], uc[k], f_hat[k])
        s = A @ s + B[:, 0] * u[k] + W[:, 0] * f_d[k]
    return e, est, u


@pytest.mark.parametrize("axis", AXES)
def test_exact_disturbance_gives_exact_tracking(axis):
    f_d = disturbance()
    e, est, u = closed_loop(axis, f_d, f_d)
    assert np.max(np.abs(u)) < 0.9 * paper.U_MAX, "the loop must stay linear"
    assert np.max(np.abs(u)) > 1.0, "and do real work"
    assert np.max(np.abs(e[:, 0])) <= 1e-9
    assert np.max(np.abs(e[:, 1])) <= 1e-9
    assert np.max(np.abs(est)) <= 1e-9


def error_system(axis):
    A, B, W, C, K, L = paper.matrices(axis)
    Phi = np.block([[A - B @ K, -B @ K], [np.zeros((2, 2)), A - L @ C]])
    G = np.vstack([-W, W])
    return Phi, G


@pytest.mark.parametrize("axis", AXES)
def test_disturbance_mismatch_gives_the_error_the_error_dynamics_predict(axis):
    f_d = disturbance()
    k = np.arange(N)
    mismatch = 1e-3 * np.sign(np.sin(0.05 * k + 0.3)) + 3e-4 * np.cos(0.4 * k)   # |.| <= 1.3e-3 N.m
    e, est, u = closed_loop(axis, f_d, f_d + mismatch)
    assert np.max(np.abs(u)) < paper.U_MAX
    delta = -mismatch                                                              # f_d - f_hat
    Phi, G = error_system(axis)
    # exact prediction: z(k+1) = Phi z(k) + G delta(k), z(0) = 0
    z = np.zeros(4)
    predicted = np.zeros((N, 4))
    for j in range(N):
        predicted[j] = z
        z = Phi @ z + G[:, 0] * delta[j]
    np.testing.assert_allclose(e, predicted[:, :2], rtol=0, atol=1e-12)
    np.testing.assert_allclose(est, predicted[:, 2:], rtol=0, atol=1e-12)
    # bound: sum_j |c Phi^j G| max|delta| for the position error
    c = np.array([1.0, 0.0, 0.0, 0.0])
    impulse, x = [], G[:, 0].copy()
    for _ in range(3000):
        impulse.append(c @ x)
        x = Phi @ x
    bound = np.sum(np.abs(impulse)) * np.max(np.abs(delta))
    worst = np.max(np.abs(e[:, 0]))
    assert worst <= bound
    assert worst > 0.2 * bound, "the mismatch must drive the error to the size the bound speaks of"
    assert worst > 1e-6, "and the error is not negligible"
