"""The LQR's linearized axis model against the plant: the same voltage pulse, the same response.

The plant FMU (nonlinear, eqs. 1-15, RK4) runs without friction, the hoist held by the voltage
that balances the load's weight, and one trolley drive gets a voltage pulse; the discrete
model z(k+1) = Phi z(k) + Gamma u(k) of ``lqr_controller_fmu.design`` gets the same pulse.
"""
import math

import numpy as np
import pytest

from lqr_controller_fmu.design import Drive, discrete_model

H = 0.01
M, G, L0 = 0.8, 9.81, 0.20
R_L, K_EL = 13e-3 * 13.5e-3, 14e-4
DRIVES = {"x": Drive(75e-4, 96.3e-3, 14e-4, 13e-3 * 37.5e-3, M, G),
          "y": Drive(40e-4, 97.5e-3, 14e-4, 13e-3 * 37.5e-3, M, G)}


def _pulse(k):
    return 3.0 if k < 30 else (-3.0 if k < 60 else 0.0)        # +3 V for 0.3 s, -3 V for 0.3 s


@pytest.mark.parametrize("axis", ["x", "y"])
def test_linear_model_predicts_the_plants_response_to_a_voltage_pulse(instances, axis):
    plant = instances("plant")
    plant.initialize(friction=False, x0=0.1, y0=0.1, l0=L0, m=M)
    hold = -R_L * M * G / K_EL                                  # u_l that balances the load's weight
    names = (axis, f"v_{axis}", f"theta_{axis}", f"omega_{axis}")
    Phi, Gamma, _ = discrete_model(DRIVES[axis], L0, H)
    z = np.array([0.1, 0.0, 0.0, 0.0])
    sim, lin = [], []
    for k in range(200):
        u = _pulse(k)
        plant.set(u_l=hold, **{f"u_{axis}": u})
        plant.fmu.doStep(k * H, H)
        z = Phi @ z + Gamma.ravel() * u
        sim.append([plant.get(n) for n in names])
        lin.append(z.copy())
    sim, lin = np.array(sim), np.array(lin)
    # a real test: the pulse moves the trolley by centimetres and swings the load by about a degree
    assert 0.01 < sim[:, 0].max() - 0.1 and 0.5 < math.degrees(np.abs(sim[:, 2]).max()) < 5.0
    for j, name in enumerate(names):
        scale = np.abs(sim[:, j] - (0.1 if j == 0 else 0.0)).max()
        error = np.abs(sim[:, j] - lin[:, j]).max()
        assert error <= 0.01 * scale, (name, error, scale)         # measured: below 0.5 %
    # the rope stays put: the comparison is at the design's rope length
    assert plant.get("l") == pytest.approx(L0, abs=1e-4)
