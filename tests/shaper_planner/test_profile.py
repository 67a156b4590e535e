"""One shaped move: the convolution of a known profile, the reference model, the scheduled phase."""
import cmath
import math

import pytest

from planner_fmu.model import Planner, PlannerParameters
from planner_fmu.variables import STEP_OUTPUTS
from shaper_planner_fmu.profile import Phase, fit_problem, lspb_velocity, shape_move, shaped_velocity
from shaper_planner_fmu.shaper import Shaper, ei, zv, zvd

T = 0.01
G = 9.81
T_B, T_F = 2.0, 5.0                      # the fast trajectory of Table 2
#: omega = 2 pi rad/s: T_d/2 = 0.5 s, 50 samples
OMEGA = 2.0 * math.pi
IDENTITY = Shaper("identity", (1.0,), (0.0,))


def test_lspb_velocity_is_the_papers_profile():
    v_r = 1.0 / (T_F - T_B)
    assert lspb_velocity(-0.1, T_B, T_F) == 0.0 and lspb_velocity(T_F, T_B, T_F) == 0.0
    assert lspb_velocity(1.0, T_B, T_F) == pytest.approx(v_r / 2)
    assert lspb_velocity(2.5, T_B, T_F) == pytest.approx(v_r)
    assert lspb_velocity(4.5, T_B, T_F) == pytest.approx(v_r / 4)


def test_the_identity_shaper_is_sample_for_sample_the_paper_planners_reference():
    move = shape_move(IDENTITY, Phase.fixed(OMEGA), T_B, T_F, T)
    # a unit displacement, within the rig's limits
    planner = Planner(PlannerParameters.paper(swing_control=False, x0=0.0, xf=1.0, y0=0.0, yf=1.0, v_max=1.0,
                                              a_max=1.0))
    ix, iv, ia = (STEP_OUTPUTS.index(n) for n in ("x_ref", "v_x_ref", "a_x_cmd"))
    assert move.n == 500
    for k in range(move.n):
        out = planner.step(1, 0.0, 0.0, 0.0, 0.0)
        assert move.P[k] == pytest.approx(out[ix], abs=1e-14)
        assert move.V[k] == pytest.approx(out[iv], abs=1e-14)
        assert move.A[k] == pytest.approx(out[ia], abs=1e-12)
    assert move.zones == (1,) * 200 + (2,) * 100 + (3,) * 200


def test_zv_convolution_of_the_lspb_by_hand():
    """ZV at omega = 2 pi: half the LSPB now, half of it 0.5 s (50 samples) later."""
    move = shape_move(zv(), Phase.fixed(OMEGA), T_B, T_F, T)
    v_r, a_r = 1.0 / 3.0, 1.0 / 6.0
    assert move.n == 550                                  # t_f + T_d/2 = 5.5 s
    assert move.scale == pytest.approx(1.0, abs=1e-12)
    for k, expected in ((0, 0.0), (10, 0.5 * a_r * 0.1), (49, 0.5 * a_r * 0.49),
                        (60, 0.5 * a_r * 0.6 + 0.5 * a_r * 0.1),         # both copies accelerating
                        (210, 0.5 * v_r + 0.5 * a_r * 1.6),               # first cruising, second not
                        (260, v_r),                                       # both cruising
                        (320, v_r - 0.5 * a_r * 0.2),                     # first decelerating
                        (540, 0.5 * a_r * 0.1)):                          # the second's tail
        assert move.V[k] == pytest.approx(expected, abs=1e-12), k
    # the accelerations are the sample averages of the shaped (piecewise constant) acceleration
    assert move.A[0] == pytest.approx(0.5 * a_r) and move.A[100] == pytest.approx(a_r)
    assert move.A[270] == pytest.approx(0.0, abs=1e-12) and move.A[400] == pytest.approx(-a_r)
    # the reference model: P(k+1) = P(k) + T V(k), exactly at the goal with zero velocity
    for k in range(move.n - 1):
        assert move.P[k + 1] == pytest.approx(move.P[k] + T * move.V[k], abs=1e-15)
    assert move.P[-1] + T * move.V[-1] == pytest.approx(1.0, abs=1e-13)
    assert sum(move.A) * T == pytest.approx(-move.V[0], abs=1e-13)       # the velocity returns to 0
    # zones: accelerating until the second copy's blend ends (2.5 s), decelerating from 3 s
    assert move.zones.count(1) == 250 and move.zones.count(2) == 50 and move.zones.count(3) == 250


@pytest.mark.parametrize("shaper", [zv(), zvd(), ei()], ids=lambda s: s.name)
def test_fixed_shaping_is_the_superposition_of_delayed_copies(shaper):
    omega = math.sqrt(G / 0.15)
    move = shape_move(shaper, Phase.fixed(omega), T_B, T_F, T)
    for k in range(0, move.n, 7):
        t = k * T
        expected = sum(a * lspb_velocity(t - p / omega, T_B, T_F) for a, p in zip(shaper.amplitudes, shaper.phases))
        assert move.V[k] == pytest.approx(expected, abs=1e-12)
    assert move.n == math.ceil((T_F + shaper.duration(omega)) / T)
    assert max(move.V) == pytest.approx(1.0 / 3.0)


@pytest.mark.parametrize("shaper", [zv(), zvd(), ei()], ids=lambda s: s.name)
def test_scheduled_on_a_constant_rope_is_the_fixed_shaper(shaper):
    l = 0.2
    fixed = shape_move(shaper, Phase.fixed(math.sqrt(G / l)), T_B, T_F, T)
    scheduled = shape_move(shaper, Phase.scheduled([l] * 800, T, G), T_B, T_F, T)
    assert scheduled.n == fixed.n
    for a, b in zip(fixed.V, scheduled.V):
        assert a == pytest.approx(b, abs=1e-12)


def _hoist(l_low=0.20, l_high=0.10):
    planner = Planner(PlannerParameters.paper(swing_control=False, l_low=l_low, l_high=l_high))
    i = STEP_OUTPUTS.index("l_ref")
    return [planner.step(1, 0.0, 0.0, 0.0, 0.0)[i] for _ in range(501)]


def test_the_phase_over_a_linear_rope_in_closed_form():
    ropes = _hoist() + [0.2] * 300
    phase = Phase.scheduled(ropes, T, G)
    # against a fine midpoint quadrature of sqrt(g/l(t)) with l linear between samples
    for t in (0.37, 1.234, 2.5, 4.99, 6.0):
        n = 4000
        total = 0.0
        for i in range(n):
            s = (i + 0.5) * t / n
            j = int(s / T)
            l = ropes[j] + (ropes[j + 1] - ropes[j]) * (s / T - j)
            total += math.sqrt(G / l) * t / n
        assert phase.at(t) == pytest.approx(total, rel=1e-7)
        assert phase.inverse(phase.at(t)) == pytest.approx(t, abs=1e-12)
    # past the grid: the last rope's frequency
    end = (len(ropes) - 1) * T
    assert phase.at(end + 0.3) - phase.at(end) == pytest.approx(0.3 * math.sqrt(G / 0.2))


@pytest.mark.parametrize("shaper", [zv(), zvd()], ids=lambda s: s.name)
def test_scheduled_copies_cancel_in_the_pendulums_phase(shaper):
    """sum_k A(k) exp(-j phi(t_k)) T: the excitation of the swing, measured in its own phase
    (the time-varying pendulum's residual, up to the slow change of its amplitude)."""
    ropes = _hoist() + [0.2] * 300
    phase = Phase.scheduled(ropes, T, G)

    def excitation(move):
        return abs(sum(a * cmath.exp(-1j * phase.at((k + 0.5) * T)) for k, a in enumerate(move.A)) * T)

    unshaped = excitation(shape_move(IDENTITY, phase, T_B, T_F, T))
    shaped = excitation(shape_move(shaper, phase, T_B, T_F, T))
    fixed = excitation(shape_move(shaper, Phase.fixed(math.sqrt(G / 0.15)), T_B, T_F, T))
    assert shaped < 0.02 * unshaped            # cancelled in the pendulum's own phase
    assert shaped < 0.2 * fixed                # a fixed design at the mean length cannot do that


def test_scheduled_move_reaches_the_goal_and_cruises_at_nearly_v_r():
    phase = Phase.scheduled(_hoist() + [0.2] * 300, T, G)
    move = shape_move(zvd(), phase, T_B, T_F, T)
    assert move.P[-1] + T * move.V[-1] == pytest.approx(1.0, abs=1e-13)
    assert 0.98 < move.scale < 1.0                          # the warp's distance, corrected
    assert max(move.V) == pytest.approx(move.scale / 3.0, rel=1e-9)
    # the copies of the accelerating blend end T_d(l_high) after t_b: the rope is at 0.10 m there
    assert move.t_accel_end == pytest.approx(T_B + 2.0 * math.pi * math.sqrt(0.10 / G), abs=1e-9)
    assert move.t_end == pytest.approx(T_F + 2.0 * math.pi * math.sqrt(0.20 / G), abs=1e-9)


def test_a_shaper_that_outlasts_the_constant_velocity_zone_does_not_fit():
    # ZVD at l = 0.3 m lasts T_d = 1.099 s > t_f - 2 t_b = 1 s
    assert fit_problem(zvd(), Phase.fixed(math.sqrt(G / 0.3)), T_B, T_F) is not None
    assert fit_problem(zv(), Phase.fixed(math.sqrt(G / 0.3)), T_B, T_F) is None      # 0.55 s
    assert fit_problem(zvd(), Phase.fixed(math.sqrt(G / 0.2)), T_B, T_F) is None     # 0.897 s
    message = fit_problem(zvd(), Phase.fixed(math.sqrt(G / 0.3)), T_B, T_F)
    assert "constant-velocity zone t_f - 2*t_b = 1 s" in message


def test_shaped_velocity_before_the_copies_start():
    phase = Phase.scheduled([0.2] * 100, T, G)
    assert shaped_velocity(0.0, zv(), phase, T_B, T_F) == 0.0
    assert phase.copy_time(0.1, math.pi) == -math.inf
