"""The shaping planner's experiment: timeline, references, refusals (the pure core)."""
import math

import pytest

from planner_fmu.profile import PlannerError
from shaper_planner_fmu.model import ShaperError, ShaperParameters, ShaperPlanner, make_shaped_plan
from shaper_planner_fmu.variables import STEP_OUTPUTS, ZONE_REST

T = 0.01
G = 9.81
I = {name: STEP_OUTPUTS.index(name) for name in STEP_OUTPUTS}


def run(**params):
    planner = ShaperPlanner(ShaperParameters.paper(**params))
    rows = []
    while True:
        rows.append(planner.step(1))
        if rows[-1][I["finished"]]:
            break
    return planner, rows


def test_defaults_are_the_papers_fast_moves_shaped_by_zv_at_the_mean_rope():
    plan = make_shaped_plan(ShaperParameters.paper())
    assert plan.shaper.name == "ZV" and plan.l_design == pytest.approx(0.15)
    assert plan.plan.t_b == 2.0 and plan.plan.t_f == 5.0 and plan.plan.repetitions == 3
    t_half = math.pi * math.sqrt(0.15 / G)
    assert plan.shaper_duration == pytest.approx(t_half, abs=1e-12)
    assert plan.move.n == math.ceil((5.0 + t_half) / T)
    assert plan.outputs() == (plan.shaper_duration, plan.move.n * T, pytest.approx(0.15))


@pytest.mark.parametrize("shaper", [0, 1, 2])
@pytest.mark.parametrize("mode", [0, 1])
def test_the_timeline_moves_by_the_shaped_moves(shaper, mode):
    planner, rows = run(shaper=shaper, frequency_mode=mode, repetitions=2)
    s = planner.shaped
    n, n_w = s.move.n, s.n_w
    assert n_w == 400
    assert len(rows) == 4 * (n + n_w)
    assert rows[-1][I["t_end"]] == pytest.approx(4 * (n + n_w) * T)
    assert [r[I["finished"]] for r in rows].index(True) == len(rows) - 1
    for j in range(4):
        start = j * (n + n_w)
        moving = rows[start:start + n]
        dwell = rows[start + n:start + n + n_w]
        assert all(r[I["zone"]] != ZONE_REST for r in moving)
        assert all(r[I["zone"]] == ZONE_REST for r in dwell)
        assert {r[I["transition"]] for r in moving + dwell} == {j + 1}
        goal = (0.5, 0.5) if j % 2 == 0 else (0.05, 0.05)
        assert (dwell[0][I["x_ref"]], dwell[0][I["y_ref"]]) == goal            # exactly at the goal
        assert all(r[I["v_x_ref"]] == 0.0 and r[I["a_x_cmd"]] == 0.0 for r in dwell)
        assert dwell[0][I["l_ref"]] == pytest.approx(0.20, abs=1e-15)
    # after the end: at rest on the start
    planner.step(1)
    assert planner.sample(planner.k)[:4] == (0.05, 0.0, 0.05, 0.0)


@pytest.mark.parametrize("mode", [0, 1])
def test_the_references_obey_the_reference_model(mode):
    _, rows = run(shaper=1, frequency_mode=mode, repetitions=1)
    worst = 0.0
    for a, b in zip(rows, rows[1:]):
        for d, v, acc in (("x_ref", "v_x_ref", "a_x_cmd"), ("y_ref", "v_y_ref", "a_y_cmd"),
                          ("l_ref", "v_l_ref", "a_l_cmd")):
            worst = max(worst, abs(b[I[d]] - a[I[d]] - T * a[I[v]]), abs(b[I[v]] - a[I[v]] - T * a[I[acc]]))
    assert worst < 1e-14                       # to rounding of positions of 0.5 m


def test_the_hoist_profile_is_the_paper_planners():
    from planner_fmu.model import Planner, PlannerParameters
    from planner_fmu.variables import STEP_OUTPUTS as PO

    _, rows = run(shaper=2, repetitions=1)
    paper = Planner(PlannerParameters.paper(swing_control=False, repetitions=1))
    for k in range(500):
        out = paper.step(1, 0.0, 0.0, 0.0, 0.0)
        assert rows[k][I["l_ref"]] == out[PO.index("l_ref")]
        assert rows[k][I["a_l_cmd"]] == out[PO.index("a_l_cmd")]
        assert rows[k][I["a_x_ref"]] == pytest.approx(out[PO.index("a_x_ref")], abs=1e-15)


def test_scheduled_shaper_duration_is_the_delay_at_l_low():
    plan = make_shaped_plan(ShaperParameters.paper(shaper=1, frequency_mode=1))
    assert plan.shaper_duration == pytest.approx(2.0 * math.pi * math.sqrt(0.20 / G), abs=1e-9)
    assert plan.l_design == 0.0


@pytest.mark.parametrize("params, words", [
    ({"shaper": 3}, ["shaper = 3", "0 = ZV, 1 = ZVD, 2 = EI"]),
    ({"shaper": -1}, ["shaper = -1"]),
    ({"frequency_mode": 2}, ["frequency_mode = 2", "fixed", "scheduled"]),
    ({"l_design": -0.1}, ["l_design = -0.1", "> 0"]),
    ({"l_design": math.inf}, ["l_design = inf"]),
    ({"shaper": 1, "l_design": 0.30}, ["shaper = 1 (ZVD)", "l_design = 0.3 m", "does not fit",
                                       "constant-velocity zone"]),
    ({"shaper": 2, "trajectory": 0, "l_design": 0.26}, ["shaper = 2 (EI)", "does not fit"]),
    ({"t_b": 2.005}, ["t_b = 2.005", "multiple"]),                       # the paper planner's refusal
    ({"xf": 2.0}, ["cruise speed", "v_max"]),
])
def test_refusals_name_the_parameter_and_why(params, words):
    with pytest.raises(ShaperError) as err:
        make_shaped_plan(ShaperParameters.paper(**params))
    assert isinstance(err.value, PlannerError)
    for word in words:
        assert word in str(err.value)


def test_a_long_enough_constant_zone_fits_a_long_design():
    # ZVD at 0.30 m (T_d = 1.099 s) fits a move with a 2 s constant-velocity zone
    plan = make_shaped_plan(ShaperParameters.paper(shaper=1, l_design=0.30, t_f=6.0))
    assert plan.shaper_duration == pytest.approx(2.0 * math.pi * math.sqrt(0.30 / G))


def test_steps_and_times_are_refused_like_the_papers_planner():
    planner = ShaperPlanner(ShaperParameters.paper(), t0=1.0)
    with pytest.raises(ShaperError, match="not a whole multiple"):
        planner.samples_in(0.015)
    assert planner.samples_in(0.03) == 3
    planner.check_time(1.0)
    with pytest.raises(ShaperError, match="sample 0"):
        planner.check_time(1.01)
    planner.step(3)
    planner.check_time(1.03)
    assert planner.t_end == pytest.approx(1.0 + planner.shaped.n_total * T)


def test_the_paper_planners_parameters_are_the_same_moves_without_swing_control():
    from dataclasses import fields

    from planner_fmu.profile import ExperimentParameters, PlannerParameters

    p = ShaperParameters.paper(trajectory=0, t_b=3.0, t_f=8.0, l_low=0.3, l_high=0.1, x0=0.1, y0=0.2, xf=0.7,
                               yf=0.5, repetitions=2, dwell=2.5, T_s=0.01)
    q = p.planner_parameters()
    moves = [f.name for f in fields(ExperimentParameters)]
    assert {n: getattr(q, n) for n in moves} == {n: getattr(p, n) for n in moves}
    assert q == PlannerParameters.paper(**{n: getattr(p, n) for n in moves}, swing_control=False)
    assert q.swing_control is False and q.v_max == PlannerParameters.paper().v_max
