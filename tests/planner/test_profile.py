"""LSPB trolley profile and triangular hoist profile, swing control off (paper section 4.1, Table 2).

Every zone boundary is checked against the closed forms of ``helpers`` (the sampled
reference model summed in closed form, and the continuous LSPB with the documented
half-sample lag), every sample against the sampled closed form, and every transition's end
against its goal.
"""
import math

import pytest

from planner_fmu.model import Planner, PlannerParameters
from planner_fmu.variables import ZONE_ACCELERATING, ZONE_CONSTANT, ZONE_DECELERATING, ZONE_REST

from .helpers import T_S, continuous_lspb, run_core, sampled_hoist, sampled_lspb

#: Table 2 as printed in the paper (a_r, v_r, a_lr, v_lr) -- the planner derives them
PRINTED = {0: (22.5e-3, 9e-2, 50e-3, 10e-2), 1: (75e-3, 15e-2, 100e-3, 10e-2)}

#: plans of the tests: the paper's two rows and a general move in both directions per axis
PLANS = {
    "slow": dict(trajectory=0),
    "fast": dict(trajectory=1),
    "general": dict(x0=0.4, xf=-0.3, y0=0.1, yf=0.32, t_b=1.2, t_f=4.6, l_low=0.6, l_high=0.35,
                    dwell=1.5, repetitions=2),
    "no_y_no_hoist": dict(x0=0.0, xf=0.5, y0=0.2, yf=0.2, t_b=2.0, t_f=6.0, l_low=0.3, l_high=0.3),
    "no_constant_zone": dict(t_b=2.5, t_f=5.0, dwell=0.0),
}


def _plan(params):
    return Planner(PlannerParameters.paper(**params)).plan


@pytest.mark.parametrize("trajectory", [0, 1])
def test_table2_rows_are_reproduced(trajectory):
    plan = _plan(dict(trajectory=trajectory))
    a_r, v_r, a_lr, v_lr = PRINTED[trajectory]
    assert plan.a_rx == pytest.approx(a_r, rel=1e-12) and plan.a_ry == pytest.approx(a_r, rel=1e-12)
    assert plan.v_rx == pytest.approx(v_r, rel=1e-12) and plan.v_ry == pytest.approx(v_r, rel=1e-12)
    assert abs(plan.a_lr) == pytest.approx(a_lr, rel=1e-12) and plan.v_lr == pytest.approx(v_lr, rel=1e-12)
    assert (plan.x0, plan.y0, plan.xf, plan.yf) == (0.05, 0.05, 0.50, 0.50)
    assert (plan.t_b, plan.t_f) == ((4.0, 9.0) if trajectory == 0 else (2.0, 5.0))
    assert (plan.l_low, plan.l_high) == ((0.25, 0.05) if trajectory == 0 else (0.20, 0.10))


def test_each_value_overrides_the_selected_row_alone():
    plan = _plan(dict(trajectory=0, t_f=10.0))
    assert (plan.t_b, plan.t_f, plan.l_low, plan.l_high) == (4.0, 10.0, 0.25, 0.05)
    plan = _plan(dict(trajectory=1, l_high=0.12))
    assert (plan.t_b, plan.t_f, plan.l_low, plan.l_high) == (2.0, 5.0, 0.20, 0.12)
    plan = _plan(dict(trajectory=0, t_b=3.0, l_low=0.3, swing_control=False))
    assert (plan.t_b, plan.t_f, plan.l_low, plan.l_high) == (3.0, 9.0, 0.30, 0.05)


def _transitions(planner, rows):
    """(first row index, n_f, start, goal) of every transition of a swing-off run."""
    plan = planner.plan
    out = []
    for j in range(2 * plan.repetitions):
        forward = j % 2 == 0
        first = j * (plan.n_f + plan.n_w)
        start = (plan.x0, plan.y0) if forward else (plan.xf, plan.yf)
        goal = (plan.xf, plan.yf) if forward else (plan.x0, plan.y0)
        out.append((first, start, goal))
    return out


@pytest.mark.parametrize("name", sorted(PLANS))
def test_every_sample_equals_the_sampled_closed_form(name):
    planner, rows = run_core(swing_control=False, **PLANS[name])
    plan = planner.plan
    for first, (x0, y0), (xf, yf) in _transitions(planner, rows):
        for n in range(plan.n_f + 1):
            row = rows[first + n]
            for axis, d0, d1 in (("x", x0, xf), ("y", y0, yf)):
                d, v, a = sampled_lspb(n, d0, d1 - d0, plan.n_b, plan.n_f)
                assert row[f"{axis}_ref"] == pytest.approx(d, abs=1e-12), (name, axis, n)
                assert row[f"v_{axis}_ref"] == pytest.approx(v, abs=1e-12), (name, axis, n)
                if n < plan.n_f:   # sample n_f commands the dwell or the next transition
                    assert row[f"a_{axis}_cmd"] == pytest.approx(a, abs=1e-12), (name, axis, n)
                    assert row[f"a_{axis}_ref"] == pytest.approx(a, abs=1e-12), (name, axis, n)
                assert row[f"a_{axis}_corr"] == 0.0
            l, v_l = sampled_hoist(n, plan.l_low, plan.l_high, plan.n_b, plan.n_f)
            assert row["l_ref"] == pytest.approx(l, abs=1e-12), (name, n)
            assert row["v_l_ref"] == pytest.approx(v_l, abs=1e-12), (name, n)


@pytest.mark.parametrize("name", sorted(PLANS))
def test_zone_boundaries_equal_the_continuous_lspb_with_the_half_sample_lag(name):
    """At t_b and t_f - t_b the sampled reference lags the LSPB by v_r*T_s/2; at 0 and t_f none."""
    planner, rows = run_core(swing_control=False, **PLANS[name])
    plan = planner.plan
    t_b, t_f = plan.t_b, plan.t_f
    transitions = _transitions(planner, rows)
    for j, (first, (x0, y0), (xf, yf)) in enumerate(transitions):
        # what follows a transition: a dwell, the next transition, or the final rest
        rest_after = plan.n_w > 0 or j == len(transitions) - 1
        for axis, d0, d1 in (("x", x0, xf), ("y", y0, yf)):
            df = d1 - d0
            s = math.copysign(1.0, df) if df else 0.0
            v_r = abs(df) / (t_f - t_b)
            a_r = v_r / t_b
            for tau, lag, zone_before, zone_at, a_before, a_at in (
                    (0.0, 0.0, None, ZONE_ACCELERATING, None, s * a_r),
                    (t_b, v_r * T_S / 2, ZONE_ACCELERATING,
                     ZONE_CONSTANT if plan.n_c else ZONE_DECELERATING, s * a_r, 0.0 if plan.n_c else -s * a_r),
                    (t_f - t_b, v_r * T_S / 2, ZONE_CONSTANT if plan.n_c else ZONE_ACCELERATING,
                     ZONE_DECELERATING, 0.0 if plan.n_c else s * a_r, -s * a_r),
                    (t_f, 0.0, ZONE_DECELERATING, ZONE_REST if rest_after else ZONE_ACCELERATING,
                     -s * a_r, 0.0 if rest_after else None)):
                n = round(tau / T_S)
                if first + n >= len(rows):
                    continue
                row = rows[first + n]
                d, v = continuous_lspb(tau, d0, df, t_b, t_f)
                assert row[f"{axis}_ref"] == pytest.approx(d - s * lag, abs=1e-12), (name, axis, tau)
                assert row[f"v_{axis}_ref"] == pytest.approx(v, abs=1e-12), (name, axis, tau)
                assert row["zone"] == zone_at, (name, tau)
                if a_at is not None:
                    assert row[f"a_{axis}_cmd"] == pytest.approx(a_at, abs=1e-12), (name, axis, tau)
                if zone_before is not None:
                    before = rows[first + n - 1]
                    assert before["zone"] == zone_before, (name, tau)
                    assert before[f"a_{axis}_cmd"] == pytest.approx(a_before, abs=1e-12), (name, axis, tau)


@pytest.mark.parametrize("name", sorted(PLANS))
def test_each_transition_ends_exactly_at_its_goal_and_the_hoist_at_l_low(name):
    planner, rows = run_core(swing_control=False, **PLANS[name])
    plan = planner.plan
    for first, _, (xf, yf) in _transitions(planner, rows):
        end = first + plan.n_f
        if end >= len(rows):   # no dwell after the last transition: the end is the final state
            assert (planner.x, planner.y, planner.l) == pytest.approx((xf, yf, plan.l_low), abs=1e-12)
            assert (planner.vx, planner.vy, planner.vl) == (0.0, 0.0, 0.0)
            continue
        row = rows[end]
        assert abs(row["x_ref"] - xf) <= 1e-12 and abs(row["y_ref"] - yf) <= 1e-12, name
        # at rest exactly: the controller selects its friction term by the sign of v_ref
        assert (row["v_x_ref"], row["v_y_ref"], row["v_l_ref"]) == (0.0, 0.0, 0.0)
        assert abs(row["l_ref"] - plan.l_low) <= 1e-12
        # the hoist reached l_high at the end of the accelerating zone and stayed there
        lift = rows[first + plan.n_b: first + plan.n_f - plan.n_b + 1]
        assert all(abs(r["l_ref"] - plan.l_high) <= 1e-12 and r["v_l_ref"] == 0.0 for r in lift), name
        assert min(r["l_ref"] for r in rows[first:end]) == pytest.approx(plan.l_high, abs=1e-12)
        peak = max(abs(r["v_l_ref"]) for r in rows[first:end])
        assert peak == pytest.approx(2 * abs(plan.l_low - plan.l_high) / plan.t_b, abs=1e-12)
    # the exact-rest residuals removed were rounding errors only
    assert planner.rest_residual < 1e-13


def test_dwell_holds_the_reference_still():
    planner, rows = run_core(swing_control=False)
    plan = planner.plan
    dwell = rows[plan.n_f: plan.n_f + plan.n_w]
    assert {r["zone"] for r in dwell} == {ZONE_REST}
    assert len({(r["x_ref"], r["y_ref"], r["l_ref"]) for r in dwell}) == 1
    assert all(r["v_x_ref"] == r["v_y_ref"] == r["v_l_ref"] == 0.0 for r in dwell)
    assert all(r["a_x_cmd"] == r["a_y_cmd"] == r["a_l_cmd"] == 0.0 for r in dwell)


def test_limits_of_the_plan_are_respected():
    for params in PLANS.values():
        planner, rows = run_core(swing_control=False, **params)
        plan = planner.plan
        assert max(max(abs(r["v_x_ref"]), abs(r["v_y_ref"])) for r in rows) <= plan.v_max
        assert max(max(abs(r["a_x_cmd"]), abs(r["a_y_cmd"])) for r in rows) <= plan.a_max
