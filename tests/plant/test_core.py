"""Physics of the plant core: invariants, hand-computed cases, stiction."""
import math

import numpy as np
import pytest

from crane_plant_fmu.model import PlantError, PlantModel, PlantParameters

H = 0.01


def run(model, steps, u=(0.0, 0.0, 0.0), wind=(0.0, 0.0)):
    """Step the core with held inputs; return the states after every step (steps, 10)."""
    model.set_inputs(*u, *wind)
    out = []
    for _ in range(steps):
        model.step(H)
        out.append(model.s)
    return np.array(out)


def hold_voltage(p: PlantParameters) -> float:
    """v_l = -r_l m g / K_el: the hoist voltage that balances the load at rest (eqs. 9 and 14)."""
    return -p.r_gl * p.R_pl * p.m * p.g / p.K_el


# -- energy ------------------------------------------------------------------------------------
def large_free_swing(**overrides):
    """20 s of a large 3D swing while the rope pays out and reels in (no damping, friction or
    input; a free hoist with a heavy drum): (parameters, states, energies, relative energy drift)."""
    p = PlantParameters.paper(B_ex=0.0, B_ey=0.0, B_el=0.0, friction=False, J_el=66e-4 * 100,
                              theta_x0=0.6, theta_y0=-0.4, omega_x0=0.5, l0=0.4, v_l0=-0.01, **overrides)
    model = PlantModel(p)
    e0 = model.energy()
    states = []
    energies = []
    for _ in range(2000):                      # 20 s
        model.step(H)
        states.append(model.s)
        energies.append(model.energy())
    drift = np.max(np.abs(np.array(energies) - e0)) / abs(e0)
    return p, np.array(states), np.array(energies), drift


def test_energy_is_conserved_without_damping_friction_and_input():
    _, states, _, drift = large_free_swing()
    assert drift <= 1e-6, f"relative energy drift {drift:.2e}"
    assert states[:, 2].max() - states[:, 2].min() > 0.1           # the rope length really moved
    assert np.abs(states[:, 3]).max() > 0.3 and np.abs(states[:, 4]).max() > 0.3


def test_energy_never_increases_through_stick_and_slip():
    p = PlantParameters.paper(theta_x0=0.9, theta_y0=0.8, l0=0.35)
    model = PlantModel(p)
    energies = [model.energy()]
    stuck_steps = [0, 0, 0]
    moving_steps = [0, 0, 0]
    for _ in range(2000):                      # 20 s
        model.step(H)
        energies.append(model.energy())
        for i, d in enumerate(model.direction):
            (stuck_steps if d == 0 else moving_steps)[i] += 1
    steps = np.diff(energies)
    # While every drive sticks the load is a conservative pendulum and RK4's truncation error
    # (measured: 1.8e-9 J at 10 ms sub-steps, shrinking as h^4) is the only change.  Energy
    # pumped by a stopped trolley is of another order: a 0.1 deg swing of this load is 4e-6 J.
    assert steps.max() <= 1e-8, f"energy rose by {steps.max():.3e} J in one step"
    assert steps[steps > 0].sum() <= 1e-7, "energy gains must not accumulate"
    assert model.events >= 10, "the test must see repeated sticking"
    assert min(stuck_steps[:2]) > 0 and min(moving_steps[:2]) > 0
    assert energies[-1] < energies[0] - 0.01


def test_stuck_trolley_leaves_the_swing_a_pendulum_with_fixed_pivot():
    # below breakaway the trolley must not creep, and the swing must not gain amplitude
    p = PlantParameters.paper(theta_x0=0.1, l0=0.5)
    model = PlantModel(p)
    states = run(model, 1000, u=(0.0, 0.0, hold_voltage(p)))
    assert np.all(states[:, 0] == p.x0) and np.all(states[:, 5] == 0.0)
    assert np.all(states[:, 2] == p.l0)
    assert np.abs(states[:, 3]).max() <= 0.1 + 1e-9
    # fixed pivot: the period is that of the simple pendulum of this amplitude
    period = measured_period(states[:, 3])
    t0 = 2 * math.pi * math.sqrt(p.l0 / p.g) * (1 + 0.1 ** 2 / 16)
    assert abs(period - t0) / t0 < 2e-3


# -- swing period ------------------------------------------------------------------------------
def measured_period(theta, h=H):
    """Mean period from linearly interpolated upward zero crossings."""
    s = np.sign(theta)
    idx = np.where((s[:-1] < 0) & (s[1:] >= 0))[0]
    times = [(i + theta[i] / (theta[i] - theta[i + 1])) * h for i in idx]
    return float(np.mean(np.diff(times)))


@pytest.mark.parametrize("axis", ["x", "y"])
def test_small_angle_swing_period(axis):
    huge = 1e9
    p = PlantParameters.paper(friction=False, J_ex=huge, J_ey=huge, J_el=huge, l0=0.3,
                              **{f"theta_{axis}0": 0.005})
    model = PlantModel(p)
    states = run(model, 3000)
    theta = states[:, 3 if axis == "x" else 4]
    expected = 2 * math.pi * math.sqrt(p.l0 / p.g)
    assert abs(measured_period(theta) - expected) / expected < 0.005
    # and much closer than the bound: the only deviations are amplitude and integration error
    assert abs(measured_period(theta) - expected) / expected < 1e-4


# -- static hoist and breakaway ------------------------------------------------------------
def test_holding_voltage_holds_the_load_without_friction():
    p = PlantParameters.paper(friction=False)
    model = PlantModel(p)
    states = run(model, 500, u=(0.0, 0.0, hold_voltage(p)))
    assert np.abs(states[:, 2] - p.l0).max() < 1e-12
    assert hold_voltage(p) == pytest.approx(-0.98, abs=0.01)


def test_hoist_voltage_sign():
    # more negative than the holding voltage lifts the load (l decreases), less lowers it
    p = PlantParameters.paper(friction=False)
    up = run(PlantModel(p), 100, u=(0.0, 0.0, hold_voltage(p) - 1.0))
    down = run(PlantModel(p), 100, u=(0.0, 0.0, hold_voltage(p) + 1.0))
    assert up[-1, 2] < p.l0 - 1e-3 and down[-1, 2] > p.l0 + 1e-3


def breakaway_voltages(p: PlantParameters, axis: int):
    """(positive, negative) voltage at which a drive at rest with the load hanging still breaks away."""
    K = (p.K_ex, p.K_ey, p.K_el)[axis]
    a1 = (p.alpha1_x, p.alpha1_y, p.alpha1_l)[axis]
    a2 = (p.alpha2_x, p.alpha2_y, p.alpha2_l)[axis]
    # holding torque K u - r F; at rest F_x = F_y = 0 and F_l = -m g
    load = p.r_gl * p.R_pl * p.m * p.g if axis == 2 else 0.0
    return (a1 - load) / K, (-a2 - load) / K


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_just_under_breakaway_stays_exactly_still_just_over_moves(axis):
    p = PlantParameters.paper()
    hold = [0.0, 0.0, hold_voltage(p)]
    for sign, v_break in zip((1, -1), breakaway_voltages(p, axis)):
        for factor, moves in ((1 - 1e-3, False), (1 + 1e-3, True)):
            u = list(hold)
            # scale the distance from the voltage that needs no friction at all
            u[axis] = hold[axis] + (v_break - hold[axis]) * factor
            model = PlantModel(p)
            states = run(model, 200, u=tuple(u))
            start = (p.x0, p.y0, p.l0)[axis]
            if moves:
                assert sign * (states[-1, axis] - start) > 1e-6, (axis, sign)
            else:
                assert np.all(states[:, axis] == start) and np.all(states[:, 5 + axis] == 0.0), (axis, sign)
                assert np.all(states[:, 3:5] == 0.0)


def test_unpowered_hoist_slips_because_load_exceeds_its_friction():
    # Table 1: r_l m g = 1.38e-3 N.m > alpha1_l = 1.3e-3 N.m, so the load sinks slowly at 0 V
    p = PlantParameters.paper()
    states = run(PlantModel(p), 300)
    assert states[-1, 2] > p.l0 and states[-1, 7] > 0


# -- symmetry ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("friction", [True, False])
def test_drive_along_y_never_excites_theta_x(friction):
    p = PlantParameters.paper(friction=friction)
    model = PlantModel(p)
    model_mirror = PlantModel(p)
    for k in range(600):
        u_y = 8.0 * math.sin(0.02 * k) + (5.0 if k < 100 else 0.0)
        model.set_inputs(0.0, u_y, hold_voltage(p))
        model_mirror.set_inputs(0.0, -u_y, hold_voltage(p))
        model.step(H)
        model_mirror.step(H)
        assert model.s[3] == 0.0 and model.s[8] == 0.0 and model.s[0] == p.x0
        if not friction:   # friction is direction-dependent, so only the frictionless plant is mirror-symmetric
            assert model.s[4] == -model_mirror.s[4]
    assert abs(model.s[4]) > 1e-3


# -- external force on the load ---------------------------------------------------------------
@pytest.mark.parametrize("fx,fy", [(0.5, 0.0), (0.0, -0.4)])
def test_wind_equilibrium_angle(fx, fy):
    huge = 1e9
    p = PlantParameters.paper(friction=False, J_ex=huge, J_ey=huge, J_el=huge)
    m_g = p.m * p.g
    # equilibrium: rope along (F_w, -m g): tan(theta_x) = F_x/(m g); theta_y likewise
    theta_x = math.atan2(fx, m_g)
    theta_y = math.atan2(fy, math.hypot(m_g, fx))
    model = PlantModel(PlantParameters.paper(friction=False, J_ex=huge, J_ey=huge, J_el=huge,
                                             theta_x0=theta_x, theta_y0=theta_y))
    model.set_inputs(0.0, 0.0, 0.0, fx, fy)
    acc = model.derivatives(model.s)[5:]
    assert abs(acc[3]) < 1e-10 and abs(acc[4]) < 1e-10   # g-sized terms cancel to round-off
    # the wrong sign of the wind would make the swing accelerate away from there
    model.s = (*model.s[:3], 0.0, 0.0, *model.s[5:])
    acc0 = model.derivatives(model.s)[5:]
    assert np.sign(acc0[3]) == np.sign(fx) and np.sign(acc0[4]) == np.sign(fy)


# -- sensors ----------------------------------------------------------------------------------------
def test_encoders_count_whole_pulses_through_the_pulleys():
    p = PlantParameters.paper()
    model = PlantModel(p)
    res = (2 * math.pi * p.R_px / 4096, 2 * math.pi * p.R_py / 4096, 2 * math.pi * p.R_pl / 4096,
           2 * math.pi / 4096, 2 * math.pi / 4096)
    assert res[0] == pytest.approx(57.5e-6, rel=1e-3) and res[2] == pytest.approx(20.7e-6, rel=1e-2)
    assert res[3] == pytest.approx(1.534e-3, rel=1e-3)
    model.set_inputs(6.0, -4.0, -2.0)
    for _ in range(150):
        model.step(H)
        meas = model.measurements()
        true = model.s[:5]
        for i in range(5):
            counts = (meas[i] - model.origin[i]) / res[i]
            assert abs(counts - round(counts)) < 1e-6
            assert abs(meas[i] - true[i]) <= res[i] / 2 + 1e-15
    assert model.measurements()[0] != model.s[0]


# -- valid region -------------------------------------------------------------------------------
def test_reeling_the_rope_in_to_zero_is_an_error():
    p = PlantParameters.paper(l0=0.05)
    model = PlantModel(p)
    model.set_inputs(0.0, 0.0, -24.0)
    with pytest.raises(PlantError, match="rope length"):
        for _ in range(1000):
            model.step(H)


def test_swing_over_the_horizontal_is_an_error():
    p = PlantParameters.paper(friction=False, omega_x0=12.0, l0=0.3)
    model = PlantModel(p)
    with pytest.raises(PlantError, match="theta_x"):
        for _ in range(200):
            model.step(H)


def test_unknown_parameter_is_refused():
    with pytest.raises(KeyError, match="no_such"):
        PlantParameters.paper(no_such=1.0)
