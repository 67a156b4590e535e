"""One sample of the controller core against the paper evaluated by hand in the test."""
import math

import numpy as np
import pytest

from controller_fmu.design import ControllerError, ControllerParameters
from controller_fmu.disturbance import LoadDisturbance, load_forces
from controller_fmu.model import ControllerModel
from controller_fmu.variables import INPUTS, OUTPUTS

from . import paper

AXES = ("x", "y", "l")


def outputs(model):
    return dict(zip(OUTPUTS, model.outputs()))


def random_inputs(rng, scale=1.0):
    """A plausible, non-saturating input vector (by name) around x = y = 0.5 m, l = 0.4 m."""
    return dict(
        x_meas=0.5 + 1e-3 * rng.normal(), y_meas=0.5 + 1e-3 * rng.normal(), l_meas=0.4 + 1e-3 * rng.normal(),
        theta_x_meas=0.05 * rng.normal(), theta_y_meas=0.05 * rng.normal(),
        x_ref=0.5 + 1e-3 * rng.normal(), v_x_ref=0.05 * scale * rng.normal(),
        y_ref=0.5 + 1e-3 * rng.normal(), v_y_ref=0.05 * scale * rng.normal(),
        l_ref=0.4 + 1e-3 * rng.normal(), v_l_ref=0.02 * scale * rng.normal(),
        a_x_cmd=0.3 * rng.normal(), a_y_cmd=0.3 * rng.normal(), a_l_cmd=0.2 * rng.normal(),
    )


def sample(model, inputs):
    model.sample(*[inputs[n] for n in INPUTS])


# -- f_d_hat ------------------------------------------------------------------------------------
def unsimplified_F(tx, ty, wx, wy, l, vl, ax, ay, al, m=paper.M_LOAD, g=paper.G):
    """F_x, F_y, F_l of eqs. (12)-(14) with theta'' taken from the swing equations (4), (5).

    (4): l Cy tx'' + Cx x'' + 2 Cy l' tx' - 2 l Sy tx' ty' + g Sx = 0
    (5): l ty'' + Cy y'' - Sx Sy x'' + 2 l' ty' + l Cy Sy tx'^2 + g Cx Sy = 0
    """
    Sx, Cx, Sy, Cy = np.sin(tx), np.cos(tx), np.sin(ty), np.cos(ty)
    M = np.array([[l * Cy, 0.0], [0.0, l]])
    rhs = np.array([-(Cx * ax + 2 * Cy * vl * wx - 2 * l * Sy * wx * wy + g * Sx),
                    -(Cy * ay - Sx * Sy * ax + 2 * vl * wy + l * Cy * Sy * wx ** 2 + g * Cx * Sy)])
    txdd, tydd = np.linalg.solve(M, rhs)
    Fx = m * (ax + l * Cx * Cy * txdd - l * Sx * Sy * tydd + Sx * Cy * al + 2 * Cx * Cy * vl * wx
              - 2 * Sx * Sy * vl * wy - 2 * l * Cx * Sy * wx * wy - l * Sx * Cy * (wx ** 2 + wy ** 2))
    Fy = m * (ay + l * Cy * tydd + Sy * al + 2 * Cy * vl * wy - l * Sy * wy ** 2)
    Fl = m * (al + Sx * Cy * ax + Sy * ay - l * Cy ** 2 * wx ** 2 - l * wy ** 2 - g * Cx * Cy)
    return Fx, Fy, Fl


def test_load_forces_equal_the_unsimplified_equations_at_random_states():
    """(12)-(14) of the core vs F_x, F_y, F_l with the swing equations substituted numerically.

    The rope rate l' is random too: the closed form has no l' because those terms cancel.
    """
    rng = np.random.default_rng(3)
    for _ in range(500):
        tx, ty = rng.uniform(-1.3, 1.3, 2)
        wx, wy = rng.normal(0, 2, 2)
        l = rng.uniform(0.05, 1.5)
        vl = rng.normal(0, 0.5)
        ax, ay, al = rng.normal(0, 2, 3)
        m, g = rng.uniform(0.1, 3.0), rng.uniform(1.0, 20.0)
        expected = unsimplified_F(tx, ty, wx, wy, l, vl, ax, ay, al, m, g)
        got = load_forces(tx, ty, wx, wy, l, ax, ay, al, m, g)
        scale = m * (abs(ax) + abs(ay) + abs(al) + l * (wx ** 2 + wy ** 2) + g)
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12 * scale)


def test_the_closed_form_equals_the_unsimplified_equations():
    """The test's own typing of (12)-(15) (used for the hand-computed steps) is right too."""
    rng = np.random.default_rng(4)
    for _ in range(200):
        tx, ty, wx, wy = rng.uniform(-1.2, 1.2), rng.uniform(-1.2, 1.2), rng.normal(), rng.normal()
        l, vl, ax, ay, al = rng.uniform(0.1, 1), rng.normal(), rng.normal(), rng.normal(), rng.normal()
        vref = rng.normal(size=3)
        F = unsimplified_F(tx, ty, wx, wy, l, vl, ax, ay, al)
        expected = [paper.r(a) * F[i] + paper.friction(a, vref[i]) for i, a in enumerate(AXES)]
        np.testing.assert_allclose(paper.f_hat_closed_form(tx, ty, wx, wy, l, ax, ay, al, vref), expected,
                                   rtol=0, atol=1e-15)


def test_load_disturbance_of_the_parameters_is_the_closed_form():
    """f_d_hat = r F + f_cf of (12)-(15) with the paper's r_i, alpha_i, m and g, at random states."""
    f_hat = LoadDisturbance.from_parameters(ControllerParameters.paper())
    rng = np.random.default_rng(9)
    for _ in range(200):
        tx, ty, wx, wy, l = rng.uniform(-1.2, 1.2), rng.uniform(-1.2, 1.2), rng.normal(), rng.normal(), rng.uniform(0.1, 1)
        ax, ay, al = rng.normal(size=3)
        vref = rng.normal(size=3) * (rng.uniform(size=3) > 0.3)        # some exactly 0: no friction
        np.testing.assert_allclose(f_hat.compute(tx, ty, wx, wy, l, ax, ay, al, *vref),
                                   paper.f_hat_closed_form(tx, ty, wx, wy, l, ax, ay, al, vref),
                                   rtol=1e-12, atol=1e-15)


def test_holding_the_load_takes_about_minus_one_volt():
    """At rest with theta = 0: f_dl = -r_l m g, u_l = -r_l m g / K_el ~ -1 V (eqs. 9 and 14)."""
    model = ControllerModel(ControllerParameters.paper())
    inputs = dict.fromkeys(INPUTS, 0.0)
    inputs.update(l_meas=0.4, l_ref=0.4)
    sample(model, inputs)
    out = outputs(model)
    expected_f = -paper.r("l") * paper.M_LOAD * paper.G
    assert out["f_d_hat_l"] == pytest.approx(expected_f, rel=1e-14)
    assert out["u_l"] == pytest.approx(expected_f / paper.TABLE_1["l"]["K_e"], rel=1e-12)
    assert -1.0 < out["u_l"] < -0.95
    assert out["u_x"] == 0.0 and out["u_y"] == 0.0


# -- a whole sample by hand ------------------------------------------------------------------------
@pytest.mark.parametrize("feedforward", [True, False])
def test_sample_equals_22_plus_27_by_hand(feedforward):
    """u(k) = K (s_ref - s_hat(k)) + u_ff(k), and s_hat(k+1), xi_hat(k+1), computed here."""
    rng = np.random.default_rng(11 if feedforward else 12)
    model = ControllerModel(ControllerParameters.paper(feedforward=feedforward))
    for _ in range(7):   # a non-trivial observer state (and swing rates that change per sample)
        sample(model, random_inputs(rng))
    # the estimates s_hat(k), xi_hat(k) the sample starts from: the outputs of the previous one
    before = outputs(model)
    s_hat = {a: (before[f"{a}_est"], before[f"v_{a}_est"]) for a in AXES}
    xi_hat = {a: (before[f"theta_{a}_est"], before[f"omega_{a}_est"]) for a in ("x", "y")}
    assert all(abs(xi_hat[a][1]) > 1e-3 for a in ("x", "y")), "swing rates must matter in this test"
    inp = random_inputs(rng)
    sample(model, inp)
    out = outputs(model)

    meas = {"x": inp["x_meas"], "y": inp["y_meas"], "l": inp["l_meas"]}
    ref = {a: (inp[f"{a}_ref"], inp[f"v_{a}_ref"]) for a in AXES}
    uc = {a: inp[f"a_{a}_cmd"] for a in AXES}
    f_hat = dict(zip(AXES, paper.f_hat_closed_form(
        inp["theta_x_meas"], inp["theta_y_meas"], xi_hat["x"][1], xi_hat["y"][1], inp["l_meas"],
        uc["x"], uc["y"], uc["l"], [ref[a][1] for a in AXES])))
    for a in AXES:
        a1, b1, bd1 = paper.zoh(a)
        k1, k2 = paper.TABLE_3[a]["K"]
        l1, l2 = paper.TABLE_3[a]["L"]
        d_hat, v_hat = s_hat[a]
        u_fb = k1 * (ref[a][0] - d_hat) + k2 * (ref[a][1] - v_hat)
        u_ff = ((1 - a1) / b1 * ref[a][1] + paper.T_S / b1 * uc[a] + bd1 / b1 * f_hat[a]) if feedforward else 0.0
        u = u_fb + u_ff
        assert abs(u) < paper.U_MAX, "this test is about the unclipped law"
        assert abs(u_fb) > 0.1 and (abs(u_ff) > 0.1 or not feedforward), "both parts must matter"
        assert out[f"f_d_hat_{a}"] == pytest.approx(f_hat[a], rel=1e-12, abs=1e-15)
        assert out[f"u_ff_{a}"] == pytest.approx(u_ff, rel=1e-12, abs=1e-12)
        assert out[f"u_{a}"] == pytest.approx(u, rel=1e-12, abs=1e-12)
        # (23): the observer keeps its W_d f_d_hat term whatever the feedforward switch says
        innovation = meas[a] - d_hat
        assert out[f"{a}_est"] == pytest.approx(d_hat + paper.T_S * v_hat + l1 * innovation, rel=1e-14)
        assert out[f"v_{a}_est"] == pytest.approx(a1 * v_hat + b1 * u - bd1 * f_hat[a] + l2 * innovation,
                                                  rel=1e-12, abs=1e-15)
    for a in ("x", "y"):
        th, om = xi_hat[a]
        innovation = inp[f"theta_{a}_meas"] - th
        assert out[f"theta_{a}_est"] == pytest.approx(th + paper.T_S * om + paper.L_O[0] * innovation, rel=1e-14)
        assert out[f"omega_{a}_est"] == pytest.approx(om + paper.L_O[1] * innovation, rel=1e-14)


def test_u_has_no_feed_through_from_the_measured_position():
    """s_hat(k) is a one-step prediction: d_meas(k) moves s_hat(k+1), not u(k)."""
    rng = np.random.default_rng(5)
    twins = [ControllerModel(ControllerParameters.paper()) for _ in range(2)]
    warm = [random_inputs(rng) for _ in range(4)]
    for model in twins:
        for inp in warm:
            sample(model, inp)
    inp = random_inputs(rng)
    sample(twins[0], inp)
    sample(twins[1], dict(inp, x_meas=inp["x_meas"] + 0.01))
    a, b = outputs(twins[0]), outputs(twins[1])
    assert a["u_x"] == b["u_x"]
    assert b["x_est"] - a["x_est"] == pytest.approx(paper.TABLE_3["x"]["L"][0] * 0.01, rel=1e-9)
    assert b["v_x_est"] - a["v_x_est"] == pytest.approx(paper.TABLE_3["x"]["L"][1] * 0.01, rel=1e-9)


def test_first_sample_starts_the_observers_from_the_measurements():
    model = ControllerModel(ControllerParameters.paper())
    inp = dict.fromkeys(INPUTS, 0.0)
    inp.update(x_meas=0.3, y_meas=-0.2, l_meas=0.45, theta_x_meas=0.02, theta_y_meas=-0.03,
               x_ref=0.3, y_ref=-0.2, l_ref=0.45)
    sample(model, inp)
    out = outputs(model)
    # s_hat(0) = [d_meas(0), 0]: no position error, no innovation, so x_est(1) = x_meas(0)
    assert out["x_est"] == 0.3 and out["y_est"] == -0.2 and out["l_est"] == 0.45
    assert out["u_x"] == pytest.approx(paper.zoh("x")[2] / paper.zoh("x")[1] * out["f_d_hat_x"], rel=1e-12)
    # xi_hat(0) = [theta_meas(0), 0] -> xi_hat(1) = [theta_meas(0), 0]
    assert (out["theta_x_est"], out["omega_x_est"]) == (0.02, 0.0)
    assert (out["theta_y_est"], out["omega_y_est"]) == (-0.03, 0.0)


# -- saturation ------------------------------------------------------------------------------------
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_saturation_gives_exactly_u_max_and_the_observer_stays_consistent(sign):
    """A huge reference error: u = +-24 V exactly, and the observer is fed what was applied.

    The test closes the loop of the x axis around the paper's discrete model with f_d equal to
    the controller's f_d_hat: then the estimation error s - s_hat is identically zero, but
    only if the observer integrates the clipped u (the unclipped one is ~ 1e5 V here).
    """
    model = ControllerModel(ControllerParameters.paper())
    A, B, W, C, K, L = paper.matrices("x")
    s = np.array([0.5, 0.0])
    inp = dict.fromkeys(INPUTS, 0.0)
    inp.update(y_meas=0.5, y_ref=0.5, l_meas=0.4, l_ref=0.4, x_ref=0.5 + sign * 100.0)
    for _ in range(150):
        inp["x_meas"] = s[0]
        sample(model, inp)
        out = outputs(model)
        assert out["u_x"] == sign * paper.U_MAX       # exactly, not approximately
        s = A @ s + B[:, 0] * out["u_x"] + W[:, 0] * out["f_d_hat_x"]
        assert out["x_est"] == pytest.approx(s[0], abs=1e-12)
        assert out["v_x_est"] == pytest.approx(s[1], abs=1e-12)
    # the trolley runs at the drive's top speed K_e/B_e*24 V (minus the friction part)
    v_top = (paper.zoh("x")[1] * paper.U_MAX * sign - paper.zoh("x")[2] * out["f_d_hat_x"]) / (1 - paper.zoh("x")[0])
    assert s[1] == pytest.approx(v_top, rel=1e-6)


# -- refusals ----------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", INPUTS)
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_input_is_refused_and_the_state_is_untouched(name, bad):
    # feedforward off: a NaN reference velocity could otherwise be hidden by the clip
    model = ControllerModel(ControllerParameters.paper(feedforward=False))
    rng = np.random.default_rng(6)
    sample(model, random_inputs(rng))
    before = model.outputs()
    inp = random_inputs(rng)
    inp[name] = bad
    with pytest.raises(ControllerError, match=f"non-finite input refused: {name} = "):
        sample(model, inp)
    assert model.outputs() == before
    assert model.samples == 1


def test_overflowing_inputs_never_give_a_non_finite_state():
    model = ControllerModel(ControllerParameters.paper())
    inp = dict.fromkeys(INPUTS, 0.0)
    inp.update(l_meas=0.4, v_x_ref=1e308)
    with pytest.raises(ControllerError, match="no longer finite"):
        sample(model, inp)


def test_multi_sample_step_runs_n_samples_with_the_inputs_held():
    rng = np.random.default_rng(8)
    a, b = (ControllerModel(ControllerParameters.paper()) for _ in range(2))
    for _ in range(3):
        inp = random_inputs(rng)
        a.step(0.01 + 0.01 + 0.01, [inp[n] for n in INPUTS])  # 0.030000000000000002: within tolerance
        for _ in range(3):
            sample(b, inp)
        assert a.outputs() == b.outputs()
    assert a.samples == 9


@pytest.mark.parametrize("h", [0.015, 0.005, 0.0, -0.01, math.nan, math.inf, 0.02 * (1 + 1e-8)])
def test_non_multiple_step_is_refused(h):
    model = ControllerModel(ControllerParameters.paper())
    inp = dict.fromkeys(INPUTS, 0.0)
    inp.update(l_meas=0.4)
    with pytest.raises(ControllerError, match="not a whole multiple of the sampling time"):
        model.step(h, [inp[n] for n in INPUTS])
    assert model.samples == 0


@pytest.mark.parametrize("h, n", [(0.02 * (1 + 5e-10), 2), (0.01, 1), (1.0, 100)])
def test_step_within_the_relative_tolerance_runs_whole_samples(h, n):
    model = ControllerModel(ControllerParameters.paper())
    inp = dict.fromkeys(INPUTS, 0.0)
    inp.update(l_meas=0.4, l_ref=0.4)
    model.step(h, [inp[name] for name in INPUTS])
    assert model.samples == n


def test_an_absurd_step_is_refused_before_any_sample():
    model = ControllerModel(ControllerParameters.paper())
    with pytest.raises(ControllerError, match="at most 1000000 per doStep"):
        model.step(1e300 * 0.01, [0.4 if name in ("l_meas", "l_ref") else 0.0 for name in INPUTS])
    assert model.samples == 0
