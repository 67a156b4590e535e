"""Re-planning of the decelerating zone (paper section 5, Steps 1-3 / Fig. 6), every branch.

Swing-rate estimates are injected so that the corrected reference falls behind or runs
ahead of the plan by a chosen amount; each scenario must take its branch of Fig. 6, stay
within v_max and a_max at every sample, end exactly at the goal, land the hoist on l_low
and shift every later event by t_b' - t_b.  The decelerating time is checked to be the
shortest one the flowchart allows, found here by brute force.
"""
import pytest

from planner_fmu.replan import replan_deceleration
from planner_fmu.variables import (
    BRANCH_ACCELERATION,
    BRANCH_BOTH,
    BRANCH_NONE,
    BRANCH_NOT_YET,
    BRANCH_VELOCITY,
    ZONE_ACCELERATING,
    ZONE_CONSTANT,
    ZONE_DECELERATING,
)

from .helpers import T_S, run_core, sampled_hoist

V_MAX, A_MAX = 0.3, 0.2
#: a general plan with a short blend (t_b = 1 s < v_max/a_max), where a_max can bind
SHORT = dict(t_b=1.0, t_f=3.0, x0=0.0, xf=0.3, y0=0.1, yf=0.25, l_low=0.2, l_high=0.15)


def _block(zones, wx, wy):
    """Constant swing rates (wx, wy) [rad/s] in the given zones of the first transition."""
    return _blocks({zone: (wx, wy) for zone in zones})


def _blocks(by_zone):
    """Swing rates {zone: (wx, wy)} [rad/s] in the first transition, 0 elsewhere."""
    def rates(planner):
        if planner.transition == 1:
            return by_zone.get(planner.zone, (0.0, 0.0))
        return 0.0, 0.0
    return rates


ACC, CONST, BOTH_ZONES = (ZONE_ACCELERATING,), (ZONE_CONSTANT,), (ZONE_ACCELERATING, ZONE_CONSTANT)

SCENARIOS = {
    # name: (plan, injected rates, branch, reference behind (+1) or ahead (-1) of the plan)
    "none_behind": ({}, _block(ACC, -0.05, -0.04), BRANCH_NONE, +1),
    "none_ahead": ({}, _block(ACC, 0.4, 0.2), BRANCH_NONE, -1),
    "velocity_behind": ({}, _block(ACC, -0.3, -0.3), BRANCH_VELOCITY, +1),
    "velocity_ahead": (dict(xf=0.3, yf=0.3), _block(ACC, 0.578, 0.1), BRANCH_VELOCITY, -1),
    "acceleration_behind": (SHORT, _block(CONST, -0.4, -0.1), BRANCH_ACCELERATION, +1),
    "acceleration_ahead": (dict(SHORT, xf=0.2), _block(BOTH_ZONES, 0.529, 0.1), BRANCH_ACCELERATION, -1),
    "both_behind": (SHORT, _block(ACC, -0.5, -0.2), BRANCH_BOTH, +1),
    "both_ahead": (dict(SHORT, xf=0.15, yf=0.2),
                   _blocks({ZONE_ACCELERATING: (0.676, 0.1), ZONE_CONSTANT: (0.588, 0.0)}), BRANCH_BOTH, -1),
}


def _shortest_n(dx, dy, n_b, v_rx, v_ry, branch):
    """Brute force: the shortest even decelerating time the flowchart's rules allow."""
    def fits(n, vx_lim, vy_lim):
        span = (n + 1) * T_S   # the sampled reference covers v_c*(t_b' + T_s)/2 (replan docstring)
        return abs(2 * dx / span) <= vx_lim and abs(2 * dy / span) <= vy_lim
    n = n_b
    if branch in (BRANCH_VELOCITY, BRANCH_BOTH):
        while not fits(n, V_MAX, V_MAX):
            n += 2
    if branch in (BRANCH_ACCELERATION, BRANCH_BOTH):
        while not fits(n, v_rx, v_ry):
            n += 2
    return n


@pytest.fixture(scope="module", params=sorted(SCENARIOS))
def scenario(request):
    params, rates, branch, direction = SCENARIOS[request.param]
    planner, rows = run_core(rates=rates, repetitions=2, dwell=1.0, **params)
    nominal, _ = run_core(swing_control=False, repetitions=2, dwell=1.0, **params)
    return request.param, planner, rows, nominal, branch, direction


def test_branch_of_fig6(scenario):
    name, planner, rows, nominal, branch, direction = scenario
    plan = planner.plan
    k_d, first = planner.replans[0]
    assert k_d == plan.n_f - plan.n_b
    assert first.branch == branch, name
    assert rows[k_d - 1]["replan_branch"] == BRANCH_NOT_YET and rows[k_d]["replan_branch"] == branch
    # the reference really fell behind (+1) or ran ahead (-1) of the planned one in x
    drift = nominal.plan.xf - rows[k_d]["x_ref"] - (nominal.plan.xf - _nominal_x(nominal, k_d))
    assert direction * drift > 0.0, name
    # no injection in the later transitions: their re-plannings find no violation
    assert [r.branch for _, r in planner.replans[1:]] == [BRANCH_NONE] * 3


def nominal_rows_of(nominal_planner):
    """Samples of the nominal run (the planner stopped at its end, plus the one tail sample)."""
    return range(nominal_planner.k)


def _nominal_x(nominal_planner, k):
    p = nominal_planner.plan
    n_b, n_f = p.n_b, p.n_f
    from .helpers import sampled_lspb
    return sampled_lspb(k, p.x0, p.xf - p.x0, n_b, n_f)[0]


def test_reference_ends_at_the_goal_within_the_limits(scenario):
    name, planner, rows, _, branch, _ = scenario
    plan = planner.plan
    k_d, r = planner.replans[0]
    end = k_d + r.n
    assert abs(rows[end]["x_ref"] - plan.xf) <= 1e-9 and abs(rows[end]["y_ref"] - plan.yf) <= 1e-9, name
    assert abs(rows[end]["x_ref"] - plan.xf) <= 1e-12 and abs(rows[end]["y_ref"] - plan.yf) <= 1e-12, name
    assert (rows[end]["v_x_ref"], rows[end]["v_y_ref"]) == (0.0, 0.0)
    # never beyond the rig's limits, at any sample of the experiment
    assert max(max(abs(q["v_x_ref"]), abs(q["v_y_ref"])) for q in rows) <= V_MAX, name
    assert max(max(abs(q["a_x_cmd"]), abs(q["a_y_cmd"])) for q in rows) <= A_MAX, name
    # the decelerating zone commands the constant a_c with swing control off
    dec = rows[k_d:end]
    assert {q["zone"] for q in dec} == {ZONE_DECELERATING}
    assert all(q["a_x_cmd"] == r.a_xc and q["a_y_cmd"] == r.a_yc and q["a_x_corr"] == q["a_y_corr"] == 0.0
               for q in dec)
    assert rows[end]["zone"] != ZONE_DECELERATING
    if branch in (BRANCH_ACCELERATION, BRANCH_BOTH):
        # the fall-back keeps each axis within its planned cruise speed and acceleration
        assert abs(r.v_xc) <= plan.v_rx and abs(r.v_yc) <= plan.v_ry
        assert abs(r.a_xc) <= plan.a_rx and abs(r.a_yc) <= plan.a_ry


def test_decelerating_time_is_the_shortest_allowed(scenario):
    name, planner, rows, _, branch, _ = scenario
    plan = planner.plan
    k_d, r = planner.replans[0]
    dx, dy = plan.xf - rows[k_d - 1]["x_ref"] - T_S * rows[k_d - 1]["v_x_ref"], \
        plan.yf - rows[k_d - 1]["y_ref"] - T_S * rows[k_d - 1]["v_y_ref"]
    assert r.n == _shortest_n(dx, dy, plan.n_b, plan.v_rx, plan.v_ry, branch), name
    assert rows[k_d]["t_b_replan"] == pytest.approx(r.n * T_S, abs=1e-12)
    if branch == BRANCH_NONE:
        assert r.n == plan.n_b and planner.replan_count == 0
    else:
        assert r.n > plan.n_b and planner.replan_count == 1 and rows[-1]["replan_count"] == 1


def test_hoist_descent_is_replanned_over_the_new_time_and_lands_on_l_low(scenario):
    name, planner, rows, _, _, _ = scenario
    plan = planner.plan
    k_d, r = planner.replans[0]
    n_f_new = plan.n_f - plan.n_b + r.n
    t_new = r.n * T_S
    a_l = 4 * (plan.l_low - plan.l_high) / t_new ** 2
    for n in range(n_f_new + 1):
        l, v_l = sampled_hoist(n, plan.l_low, plan.l_high, plan.n_b, plan.n_f, n_d=r.n)
        assert rows[n]["l_ref"] == pytest.approx(l, abs=1e-12), (name, n)
        assert rows[n]["v_l_ref"] == pytest.approx(v_l, abs=1e-12), (name, n)
    for n in range(k_d, k_d + r.n):
        expected = a_l if n - k_d < r.n // 2 else -a_l
        assert rows[n]["a_l_cmd"] == pytest.approx(expected, rel=1e-12), (name, n)
    assert abs(rows[n_f_new]["l_ref"] - plan.l_low) <= 1e-12 and rows[n_f_new]["v_l_ref"] == 0.0
    assert min(q["l_ref"] for q in rows[:n_f_new]) == pytest.approx(plan.l_high, abs=1e-12)


def test_later_events_shift_by_the_extension(scenario):
    name, planner, rows, nominal, _, _ = scenario
    plan = planner.plan
    k_d, r = planner.replans[0]
    shift = r.n - plan.n_b
    assert planner.t_end == pytest.approx(nominal.t_end + shift * T_S, abs=1e-12)
    assert rows[-1]["t_end"] == pytest.approx(planner.t_end)
    assert len(rows) == len(nominal_rows_of(nominal)) + shift
    starts = [q["k"] for a, q in zip(rows, rows[1:]) if q["transition"] != a["transition"]]
    nominal_starts = [j * (plan.n_f + plan.n_w) for j in range(1, 4)]
    assert starts == [s + shift for s in nominal_starts], name
    # the later decelerating zones start later by the same shift
    later = [k for k, _ in planner.replans[1:]]
    assert later == [k + shift for k, _ in nominal.replans[1:]]
    assert later == [s + plan.n_f - plan.n_b for s in starts]
    # and every later transition ends on its goal
    for start in starts:
        end = start + plan.n_f
        goal = (plan.x0, plan.y0) if rows[start]["transition"] % 2 == 0 else (plan.xf, plan.yf)
        assert (rows[end]["x_ref"], rows[end]["y_ref"]) == pytest.approx(goal, abs=1e-12)


# -- the flowchart alone, on random remaining distances ------------------------------------------
def _euler(d, v, a, n):
    """The reference model (24)-(25) over n samples of constant a, step by step."""
    for _ in range(n):
        d, v = d + T_S * v, v + T_S * a
    return d, v


@pytest.mark.parametrize("n_b, v_r", [(100, 0.15), (200, 0.15), (400, 0.09), (60, 0.05)])
def test_flowchart_on_random_distances(n_b, v_r):
    import numpy as np

    rng = np.random.default_rng(n_b)
    seen = set()
    a_r = v_r / (n_b * T_S)
    for dx, dy in rng.uniform(-0.5, 0.5, (400, 2)):
        r = replan_deceleration(dx, dy, n_b, T_S, V_MAX, A_MAX, v_r, v_r)
        # the branch, decided independently from the conditions of Fig. 6
        span = (n_b + 1) * T_S
        velocity = max(abs(2 * dx / span), abs(2 * dy / span)) > V_MAX
        n1 = _shortest_n(dx, dy, n_b, v_r, v_r, BRANCH_VELOCITY if velocity else BRANCH_NONE)
        v1 = max(abs(2 * dx), abs(2 * dy)) / ((n1 + 1) * T_S)
        acceleration = v1 / (n1 * T_S) > A_MAX
        branch = {(False, False): BRANCH_NONE, (True, False): BRANCH_VELOCITY,
                  (False, True): BRANCH_ACCELERATION, (True, True): BRANCH_BOTH}[velocity, acceleration]
        assert r.branch == branch, (dx, dy)
        seen.add(branch)
        assert r.n % 2 == 0 and r.n == _shortest_n(dx, dy, n_b, v_r, v_r, branch), (dx, dy)
        for delta, v, a in ((dx, r.v_xc, r.a_xc), (dy, r.v_yc, r.a_yc)):
            assert abs(v) <= V_MAX and abs(a) <= A_MAX
            if branch in (BRANCH_ACCELERATION, BRANCH_BOTH):
                assert abs(v) <= v_r and abs(a) <= a_r
            d_end, v_end = _euler(0.0, v, a, r.n)
            assert d_end == pytest.approx(delta, abs=1e-12) and v_end == pytest.approx(0.0, abs=1e-14)
    if n_b == 100:   # the short blend reaches every branch
        assert seen == {BRANCH_NONE, BRANCH_VELOCITY, BRANCH_ACCELERATION, BRANCH_BOTH}


def test_no_drift_reproduces_the_planned_deceleration():
    """From the planned position the sampled Step 1 gives back the cruise speed exactly."""
    for n_b, v_r in ((200, 0.15), (400, 0.09), (120, 0.2)):
        remaining = v_r * (n_b * T_S + T_S) / 2     # what the sampled LSPB leaves for the zone
        r = replan_deceleration(remaining, -remaining, n_b, T_S, V_MAX, A_MAX, v_r, v_r)
        assert r.branch == BRANCH_NONE and r.n == n_b
        assert r.v_xc == pytest.approx(v_r, rel=1e-14) and r.v_yc == pytest.approx(-v_r, rel=1e-14)
        assert r.a_xc == pytest.approx(-v_r / (n_b * T_S), rel=1e-14)


def test_axis_without_planned_motion_falls_back_to_an_admissible_speed():
    """A y drift on a pure x move (v_ry = 0) cannot use its cruise speed: min(v_max, a_max*t_b)."""
    params = dict(x0=0.0, xf=0.3, y0=0.2, yf=0.2, t_b=1.0, t_f=3.0, l_low=0.2, l_high=0.15)
    rates = _blocks({ZONE_ACCELERATING: (0.0, -0.6), ZONE_CONSTANT: (0.0, 0.3)})
    planner, rows = run_core(rates=rates, repetitions=1, **params)
    k_d, r = planner.replans[0]
    plan = planner.plan
    assert plan.v_ry == 0.0 and plan.v_fy == pytest.approx(min(V_MAX, A_MAX * 1.0))
    assert r.branch in (BRANCH_ACCELERATION, BRANCH_BOTH)
    end = k_d + r.n
    assert (rows[end]["x_ref"], rows[end]["y_ref"]) == pytest.approx((0.3, 0.2), abs=1e-12)
    assert max(abs(q["v_y_ref"]) for q in rows) <= V_MAX and max(abs(q["a_y_cmd"]) for q in rows) <= A_MAX
