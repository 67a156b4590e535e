r"""The high-gain swing observer (29)-(30) inside the controller, fed measured angles.

After the sample at t_k the outputs ``theta_*_est``, ``omega_*_est`` are the predictions
:math:`\hat\xi(k+1)`; they are compared with the signal at :math:`t_{k+1}`.
"""
import math

import numpy as np
import pytest

from controller_fmu.design import ControllerParameters
from controller_fmu.model import ControllerModel
from controller_fmu.variables import INPUTS, OUTPUTS

from . import paper

T = paper.T_S
QUANTUM = 2 * math.pi / 4096           # swing encoder resolution, 1.53 mrad


def run(theta_x, theta_y, n):
    """Feed the controller theta_x(t_k), theta_y(t_k); return the estimates after each sample."""
    model = ControllerModel(ControllerParameters.paper())
    inp = dict.fromkeys(INPUTS, 0.0)
    inp.update(l_meas=0.4, l_ref=0.4)
    est = np.zeros((n, 4))
    idx = [OUTPUTS.index(name) for name in ("theta_x_est", "omega_x_est", "theta_y_est", "omega_y_est")]
    for k in range(n):
        inp["theta_x_meas"], inp["theta_y_meas"] = theta_x(k), theta_y(k)
        model.sample(*[inp[name] for name in INPUTS])
        out = model.outputs()
        est[k] = [out[i] for i in idx]
    return est


def test_constant_rate_ramp_is_followed_exactly():
    n = 150
    wx, wy = 0.05, -0.03                                   # rad/s
    est = run(lambda k: 0.02 + wx * k * T, lambda k: -0.01 + wy * k * T, n)
    k1 = np.arange(1, n + 1)                               # estimates after sample k are for t_{k+1}
    err_tx = est[:, 0] - (0.02 + wx * k1 * T)
    err_wx = est[:, 1] - wx
    err_ty = est[:, 2] - (-0.01 + wy * k1 * T)
    err_wy = est[:, 3] - wy
    after = k1 * T >= 1.0 - 1e-12
    for err in (err_tx, err_wx, err_ty, err_wy):
        assert np.max(np.abs(err[after])) <= 1e-9
    # it had something to converge from: xi_hat(0) = [theta(0), 0] misses the rate
    assert abs(err_wx[0]) == pytest.approx(abs(wx))
    assert np.max(np.abs(err_wx[:10])) > 1e-3


def predicted_error(amplitude, omega, k):
    """Steady-state prediction error theta_hat(k) - theta(k) of the observer's transfer function.

    xi_hat(z) = (zI - F)^-1 L_O theta(z), F = A_O - L_O C_O, so theta_hat = H(z) theta with
    H(z) = C_O (zI - F)^-1 L_O and the error is (H - 1) theta; for theta = a sin(w k T) it is
    a |H - 1| sin(w k T + arg(H - 1)) once the transient (poles at 0.5) has died out.
    """
    A_O = np.array([[1.0, T], [0.0, 1.0]])
    L_O = np.array([[paper.L_O[0]], [paper.L_O[1]]])
    C_O = np.array([[1.0, 0.0]])
    F = A_O - L_O @ C_O
    z = np.exp(1j * omega * T)
    H = (C_O @ np.linalg.solve(z * np.eye(2) - F, L_O))[0, 0]
    return amplitude * np.imag((H - 1.0) * np.exp(1j * omega * k * T)), amplitude * abs(H - 1.0)


def test_sinusoid_error_matches_the_transfer_function():
    n, amplitude, omega = 400, math.radians(2.0), 7.0
    est = run(lambda k: amplitude * math.sin(omega * k * T),
              lambda k: -amplitude * math.sin(omega * k * T), n)
    k1 = np.arange(1, n + 1)
    err = est[:, 0] - amplitude * np.sin(omega * k1 * T)
    err_y = est[:, 2] + amplitude * np.sin(omega * k1 * T)
    after = k1 * T >= 0.5
    pred, pred_amplitude = predicted_error(amplitude, omega, k1)
    assert math.degrees(np.max(np.abs(err[after]))) <= 0.05
    # the observer's error is the transfer function's, point by point, within 1 % of its size
    assert np.max(np.abs(err[after] - pred[after])) <= 0.01 * pred_amplitude
    assert np.max(np.abs(err[after])) == pytest.approx(pred_amplitude, rel=0.01)
    np.testing.assert_allclose(err_y, -err, rtol=0, atol=1e-15)


def test_quantized_sinusoid_error_stays_below_a_tenth_of_a_degree():
    n, amplitude, omega = 600, math.radians(2.0), 7.0

    def quantize(v):
        return QUANTUM * round(v / QUANTUM)

    est = run(lambda k: quantize(amplitude * math.sin(omega * k * T)),
              lambda k: quantize(0.5 * amplitude * math.cos(omega * k * T)), n)
    k1 = np.arange(1, n + 1)
    after = k1 * T >= 0.5
    err_x = est[:, 0] - amplitude * np.sin(omega * k1 * T)          # against the true, unquantized angle
    err_y = est[:, 2] - 0.5 * amplitude * np.cos(omega * k1 * T)
    assert math.degrees(np.max(np.abs(err_x[after]))) <= 0.1
    assert math.degrees(np.max(np.abs(err_y[after]))) <= 0.1
    # quantization makes a difference the test can see (it is not the unquantized run)
    pred, _ = predicted_error(amplitude, omega, k1)
    assert np.max(np.abs(err_x[after] - pred[after])) > 1e-4
