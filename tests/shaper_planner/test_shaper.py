"""The shapers' impulses and residual curves, against closed forms computed by hand."""
import math

import pytest

from shaper_planner_fmu.shaper import SHAPER_NAMES, V_TOL, by_code, ei, residual, residual_analytic, zv, zvd

SHAPERS = [zv(), zvd(), ei()]


@pytest.mark.parametrize("shaper", SHAPERS, ids=lambda s: s.name)
def test_impulses_are_positive_and_sum_to_one(shaper):
    assert all(a > 0.0 for a in shaper.amplitudes)
    assert math.fsum(shaper.amplitudes) == pytest.approx(1.0, abs=1e-15)
    assert shaper.phases[0] == 0.0 and list(shaper.phases) == sorted(shaper.phases)


def test_the_impulses_of_the_undamped_shapers():
    # zeta = 0: K = 1, T_d = 2 pi/omega; phases are omega*t_i
    assert zv().amplitudes == (0.5, 0.5) and zv().phases == (0.0, math.pi)
    assert zvd().amplitudes == (0.25, 0.5, 0.25) and zvd().phases == (0.0, math.pi, 2.0 * math.pi)
    assert ei().amplitudes == pytest.approx(((1 + V_TOL) / 4, (1 - V_TOL) / 2, (1 + V_TOL) / 4))
    assert ei().amplitudes == pytest.approx((0.2625, 0.475, 0.2625))
    assert ei().phases == (0.0, math.pi, 2.0 * math.pi)
    assert [by_code(c).name for c in SHAPER_NAMES] == ["ZV", "ZVD", "EI"]


def test_times_and_duration_at_a_frequency():
    omega = math.sqrt(9.81 / 0.2)          # the rope of 0.2 m: T_d = 0.897 s
    t_d = 2.0 * math.pi / omega
    assert zv().times(omega) == pytest.approx((0.0, t_d / 2))
    assert zvd().duration(omega) == pytest.approx(t_d) and ei().duration(omega) == pytest.approx(t_d)
    assert t_d == pytest.approx(0.8971, abs=1e-4)


@pytest.mark.parametrize("shaper", [zv(), zvd()], ids=lambda s: s.name)
def test_zv_and_zvd_cancel_the_vibration_at_the_design_frequency(shaper):
    # |sum A_i exp(j theta_i)|: 1/2 - 1/2 and 1/4 - 1/2 + 1/4
    assert residual(shaper, 1.0) == pytest.approx(0.0, abs=1e-15)


def test_ei_leaves_v_tol_at_the_design_frequency_and_nothing_at_its_two_zeros():
    assert residual(ei(), 1.0) == pytest.approx(V_TOL, abs=1e-15)      # (1+V)/2 - (1-V)/2
    # zeros where cos(pi r) = -(1 - V)/(1 + V): r = 1 -+ acos((1 - V)/(1 + V))/pi
    offset = math.acos((1 - V_TOL) / (1 + V_TOL)) / math.pi
    assert offset == pytest.approx(0.1400, abs=1e-4)
    for r in (1.0 - offset, 1.0 + offset):
        assert residual(ei(), r) == pytest.approx(0.0, abs=1e-12)
    # and it stays below V_tol between them: the insensitive band
    for i in range(101):
        r = 1.0 - offset + 2.0 * offset * i / 100
        assert residual(ei(), r) <= V_TOL + 1e-12


@pytest.mark.parametrize("shaper", SHAPERS, ids=lambda s: s.name)
def test_the_residual_follows_the_analytic_sensitivity_curve(shaper):
    for i in range(-50, 51):
        r = 1.0 + i / 100.0                 # -50 % ... +50 % frequency error
        assert residual(shaper, r) == pytest.approx(residual_analytic(shaper.name, r), abs=1e-12)


def test_hand_values_of_the_sensitivity_curves():
    # ZV |cos(pi r/2)|, ZVD cos^2(pi r/2) at 20 % frequency error
    assert residual(zv(), 0.8) == pytest.approx(math.cos(0.4 * math.pi)) == pytest.approx(0.30902, abs=1e-5)
    assert residual(zv(), 1.2) == pytest.approx(0.30902, abs=1e-5)
    assert residual(zvd(), 1.2) == pytest.approx(0.30902 ** 2, abs=1e-5)
    # EI at r = 1.2: |0.475 + 0.525 cos(1.2 pi)| = |0.475 - 0.42473|
    assert residual(ei(), 1.2) == pytest.approx(0.05027, abs=1e-5)
    # no shaping at all at r = 0: every impulse in phase
    for s in SHAPERS:
        assert residual(s, 0.0) == pytest.approx(1.0)
