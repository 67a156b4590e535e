"""Timeline of the experiment (paper section 6.2): forward, dwell, return, dwell, three times."""
import pytest

from cranefmi.errors import ModelError
from planner_fmu.model import Planner, PlannerError, PlannerParameters
from planner_fmu.replan import ReplanError
from planner_fmu.variables import ZONE_ACCELERATING, ZONE_CONSTANT, ZONE_DECELERATING, ZONE_REST

from .helpers import T_S, run_core


def _zone_runs(rows):
    """[(zone, transition, first time, last time + T_s)] of consecutive equal (zone, transition)."""
    runs = []
    for r in rows:
        key = (r["zone"], r["transition"])
        t = r["k"] * T_S
        if runs and tuple(runs[-1][:2]) == key:
            runs[-1][3] = t + T_S
        else:
            runs.append([*key, t, t + T_S])
    return [(z, j, round(a, 9), round(b, 9)) for z, j, a, b in runs]


def _expected(t_b, t_f, dwell, repetitions):
    out, t = [], 0.0
    for j in range(1, 2 * repetitions + 1):
        out += [(ZONE_ACCELERATING, j, t, t + t_b), (ZONE_CONSTANT, j, t + t_b, t + t_f - t_b),
                (ZONE_DECELERATING, j, t + t_f - t_b, t + t_f), (ZONE_REST, j, t + t_f, t + t_f + dwell)]
        t += t_f + dwell
    return [(z, j, round(a, 9), round(b, 9)) for z, j, a, b in out]


@pytest.mark.parametrize("swing", [False, True])
def test_fast_experiment_timeline(swing):
    """Cycle 18 s; the third forward transition starts at 36 s, its constant zone ends at 39 s."""
    planner, rows = run_core(swing_control=swing, tail=0)
    runs = _zone_runs(rows)
    assert runs == _expected(2.0, 5.0, 4.0, 3)
    assert [j for j in range(1, 7) if (ZONE_ACCELERATING, j) in {(z, jj) for z, jj, _, _ in runs}] == list(range(1, 7))
    third_forward = [r for r in runs if r[1] == 5]
    assert third_forward[0][2] == 36.0
    assert (ZONE_CONSTANT, 5, 38.0, 39.0) in third_forward
    assert rows[3899]["zone"] == ZONE_CONSTANT and rows[3900]["zone"] == ZONE_DECELERATING
    assert planner.t_end == 54.0 and len(rows) == 5400
    # the odd transitions go to the goal, the even ones back to the start
    assert rows[500]["x_ref"] == pytest.approx(0.5, abs=1e-12)
    assert rows[1400]["x_ref"] == pytest.approx(0.05, abs=1e-12)


def test_slow_experiment_timeline():
    planner, rows = run_core(trajectory=0, swing_control=False, tail=0)
    assert _zone_runs(rows) == _expected(4.0, 9.0, 4.0, 3)
    assert planner.t_end == 78.0 and len(rows) == 7800


@pytest.mark.parametrize("params, t_b, t_f, dwell, reps", [
    (dict(repetitions=1, dwell=0.0), 2.0, 5.0, 0.0, 1),
    (dict(repetitions=2, dwell=1.25, t_b=1.0, t_f=3.5), 1.0, 3.5, 1.25, 2),
])
def test_custom_timeline(params, t_b, t_f, dwell, reps):
    planner, rows = run_core(swing_control=False, tail=0, **params)
    expected = [r for r in _expected(t_b, t_f, dwell, reps) if r[2] != r[3]]   # no empty dwell
    assert _zone_runs(rows) == expected
    assert planner.t_end == pytest.approx(reps * 2 * (t_f + dwell), abs=1e-12)


def test_finished_rises_with_the_step_that_reaches_the_end():
    """finished is true after doStep(t_k, h) iff t_k + h >= t_end: first after doStep(53.99)."""
    planner = Planner(PlannerParameters.paper())
    assert planner.initial_outputs()[-1] is False
    k_end = 5400
    for k in range(k_end - 1):
        assert planner.step(1, 0.0, 0.0, 0.0, 0.0)[-1] is False, k
    out = planner.step(1, 0.0, 0.0, 0.0, 0.0)        # doStep(53.99, 0.01): reaches 54.00
    assert out[-1] is True and planner.t == pytest.approx(54.0)
    # after the end: at rest at the start, zone 0, still finished
    for _ in range(3):
        out = planner.step(1, 0.0, 0.3, 0.0, -0.2)   # swing rates no longer move the reference
        assert out[-1] is True
    x, vx, y, vy, l, vl, ax, ay, al = out[:9]
    assert (x, y, l) == pytest.approx((0.05, 0.05, 0.20), abs=1e-12) and (vx, vy, vl, ax, ay, al) == (0,) * 6
    assert out[14] == ZONE_REST and out[15] == 6


def test_finished_with_a_multi_sample_step():
    planner = Planner(PlannerParameters.paper(repetitions=1))
    n = 7
    finished_at = None
    while finished_at is None:
        k = planner.k
        if planner.step(n, 0.0, 0.0, 0.0, 0.0)[-1]:
            finished_at = k
    # the step [t_k, t_k + 7 T_s] that first reaches t_end = 18 s
    assert finished_at < 1800 <= finished_at + n


def test_multi_sample_step_equals_single_samples_with_held_inputs():
    """doStep(t_k, n T_s) runs n samples with the inputs held and outputs the last, k + n - 1."""
    a = Planner(PlannerParameters.paper())
    b = Planner(PlannerParameters.paper())
    n = 5
    for block in range(500):
        wx, wy = 0.2 * ((block % 7) - 3) / 3, -0.1 * ((block % 5) - 2) / 2
        tx, ty = 0.02 * ((block % 3) - 1), -0.015 * ((block % 4) - 1.5)
        out_a = a.step(n, tx, wx, ty, wy)
        outs_b = [b.step(1, tx, wx, ty, wy) for _ in range(n)]
        assert out_a[:-2] == outs_b[-1][:-2]
        assert out_a[-2:] == outs_b[-1][-2:]
    assert (a.x, a.vx, a.y, a.vy, a.l, a.vl, a.k) == (b.x, b.vx, b.y, b.vy, b.l, b.vl, b.k)


def test_refusals_of_the_core_are_model_errors():
    """A plan, a step size or a communication point refused by the core is a ModelError, logged as it is."""
    assert issubclass(PlannerError, ModelError) and issubclass(ReplanError, ModelError)
    with pytest.raises(PlannerError, match="t_f"):
        Planner(PlannerParameters.paper(t_f=1.0))
    planner = Planner(PlannerParameters.paper(), t0=2.0)
    assert planner.samples_in(0.03) == 3
    with pytest.raises(PlannerError, match="the planner runs whole samples only"):
        planner.samples_in(0.015)
    planner.check_time(2.0)
    planner.step(3, 0.0, 0.0, 0.0, 0.0)
    planner.check_time(2.03)
    for t in (2.0, 2.02, 2.04):                       # a repeat, a rollback, a gap
        with pytest.raises(PlannerError, match=r"the planner is at t = 2.03 s \(sample 3\)"):
            planner.check_time(t)
