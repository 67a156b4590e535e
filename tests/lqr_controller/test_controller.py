"""The LQR controller's per-sample law: observers, gain scheduling, feedforward, the hoist loop."""
import math

import pytest

from cranefmi.drive import zoh
from lqr_controller_fmu.design import interpolate
from lqr_controller_fmu.model import LqrController, LqrError, LqrParameters
from lqr_controller_fmu.variables import INPUTS, OUTPUTS

T = 0.01
AT_REST = dict(x_meas=0.05, y_meas=0.05, l_meas=0.2, theta_x_meas=0.0, theta_y_meas=0.0, x_ref=0.05, v_x_ref=0.0,
               y_ref=0.05, v_y_ref=0.0, l_ref=0.2, v_l_ref=0.0, a_x_cmd=0.0, a_y_cmd=0.0, a_l_cmd=0.0)


@pytest.fixture(scope="module")
def controller_params():
    return LqrParameters.paper()


def inputs(**changes):
    values = dict(AT_REST, **changes)
    return [values[n] for n in INPUTS]


def out(ctrl):
    return dict(zip(OUTPUTS, ctrl.outputs()))


def test_at_rest_on_the_reference_it_only_holds_the_load(controller_params):
    c = LqrController(controller_params)
    for _ in range(50):
        c.sample(*inputs())
    o = out(c)
    assert o["u_x"] == 0.0 and o["u_y"] == 0.0
    # the hoist holds the weight: u_ff = bd1/b1 * r_l * F_l = r_l (-m g)/K_el
    assert o["u_l"] == pytest.approx(13e-3 * 13.5e-3 * (-0.8 * 9.81) / 14e-4, rel=1e-3)
    assert o["x_est"] == pytest.approx(0.05) and o["v_x_est"] == pytest.approx(0.0, abs=1e-12)


def test_the_gain_follows_the_measured_rope_length(controller_params):
    c = LqrController(controller_params)
    table = c.tables["x"]
    for l in (0.05, 0.137, 0.25, 0.40):
        c.sample(*inputs(l_meas=l))
        o = out(c)
        k = interpolate(table.lengths, table.gains, l)
        assert (o["k_d_x"], o["k_v_x"]) == pytest.approx(k[:2])
    assert out(c)["k_d_x"] == table.gains[-1][0]                       # clamped above l_max


def test_a_swing_makes_the_trolley_chase_the_load(controller_params):
    """theta > 0 (the load ahead of the trolley in +x): the LQR drives the trolley towards it."""
    c = LqrController(controller_params)
    c.sample(*inputs())
    c.sample(*inputs(theta_x_meas=0.01))
    assert out(c)["u_x"] > 1.0
    c2 = LqrController(controller_params)
    c2.sample(*inputs())
    c2.sample(*inputs(theta_x_meas=-0.01))
    assert out(c2)["u_x"] < -1.0


def test_swing_observer_is_exact_on_a_ramp_after_its_transient(controller_params):
    """The tracker's model is theta' = omega, omega' = 0: a constant rate is estimated exactly once
    the error, which decays as (k + 1) p^k with the double pole p = 0.5, has died out."""
    c = LqrController(controller_params)
    rate = 0.05
    for k in range(60):
        c.sample(*inputs(theta_x_meas=rate * k * T))
    assert c.x.omega_hat == pytest.approx(rate, abs=1e-12)
    assert out(c)["theta_x_est"] == pytest.approx(rate * 60 * T, abs=1e-12)     # the prediction for t_k+1


def test_swing_observer_on_the_pendulums_oscillation(controller_params):
    """At the pendulum's 7 rad/s the kinematic tracker lags a little: within 20 % of the rate."""
    c = LqrController(controller_params)
    w = 7.0
    errors = []
    for k in range(400):
        c.sample(*inputs(theta_x_meas=0.01 * math.sin(w * k * T)))
        if k > 100:
            errors.append(abs(c.x.omega_hat - 0.01 * w * math.cos(w * k * T)))
    assert max(errors) < 0.2 * 0.01 * w


def test_the_quasi_static_lean_is_not_a_swing_to_damp(controller_params):
    """Under a commanded acceleration the load leans back by a/g: with it as the reference the LQR
    does not push against it; with 0 as the reference it does."""
    a = 0.075
    lean = -a / 9.81
    with_ref = LqrController(LqrParameters.paper(rest_friction_band=0.0))
    without = LqrController(LqrParameters.paper(quasi_static_swing=False, rest_friction_band=0.0))
    for c in (with_ref, without):
        c.sample(*inputs())
        for _ in range(30):
            c.sample(*inputs(theta_x_meas=lean, a_x_cmd=a))
    ff = out(with_ref)["u_ff_x"]
    assert ff == pytest.approx(T * a / zoh(75e-4, 96.3e-3, 14e-4, T).b1, rel=1e-9)
    assert abs(out(with_ref)["u_x"] - ff) < 0.5
    assert out(without)["u_x"] - ff < -1.0          # pushed backwards to bring the load upright


def test_friction_at_rest_follows_the_feedback_while_the_load_swings(controller_params):
    banded = LqrController(LqrParameters.paper(rest_swing=0.0))
    plain = LqrController(LqrParameters.paper(rest_friction_band=0.0))
    quiet = LqrController(controller_params)        # the default rest_swing: 0.003 rad
    for c in (banded, plain, quiet):
        c.sample(*inputs())
        c.sample(*inputs(x_ref=0.055))              # 5 mm behind the reference, at rest, no swing
    fb = out(plain)["u_x"]
    assert fb > 1.5 and out(plain)["u_ff_x"] == 0.0
    # the full Coulomb friction of the direction the feedback asks for: alpha1/K_e
    assert out(banded)["u_ff_x"] == pytest.approx(23e-4 / 14e-4, rel=1e-9)
    # without a swing above rest_swing the trolley is left to its stiction
    assert out(quiet)["u_ff_x"] == 0.0
    swinging = LqrController(controller_params)
    swinging.sample(*inputs())
    swinging.sample(*inputs(x_ref=0.055, theta_x_meas=0.004))
    assert out(swinging)["u_ff_x"] != 0.0


def test_feedforward_off_gives_no_feedforward():
    c = LqrController(LqrParameters.paper(feedforward=False))
    c.sample(*inputs(v_x_ref=0.1, a_x_cmd=0.07))
    assert out(c)["u_ff_x"] == 0.0 and out(c)["u_ff_l"] == 0.0


def test_steps_and_inputs_are_refused(controller_params):
    c = LqrController(controller_params)
    with pytest.raises(LqrError, match="not a whole multiple"):
        c.step(0.015, inputs())
    c.step(0.03, inputs())
    assert c.samples == 3
    with pytest.raises(LqrError, match="x_ref = nan"):
        c.sample(*inputs(x_ref=math.nan))
