"""``Planner.step_at`` (what the FMU's doStep calls) is ``samples_in``, ``check_time`` and ``step``.

It writes the first sample's ``advance`` out; here both ways run whole experiments side by side
-- every branch of Fig. 6, steps of one and of several samples, swing angles as well as rates --
and must agree bit for bit in every output and in the state after every step, and refuse the
same step sizes and communication points with the same message.
"""
import math
import re
import struct

import pytest

from cranefmi.sampling import refuse_step_size
from planner_fmu.model import Planner, PlannerError, PlannerParameters

from .test_replan import SCENARIOS

H = 0.01
STATE = ("k", "x", "vx", "y", "vy", "l", "vl", "zone", "count", "length", "transition", "k_end", "done",
         "branch", "replan_count", "t_b_replan", "rest_residual")


def bits(values):
    """The exact bits of the outputs (floats and ints; 0.0 and -0.0 differ)."""
    return [struct.pack("d", v) if isinstance(v, float) else v for v in values]


@pytest.mark.parametrize("name", sorted(SCENARIOS))
@pytest.mark.parametrize("t0", [0.0, 1.25])
def test_step_at_is_samples_in_check_time_and_step(name, t0):
    params, rates, _branch, _direction = SCENARIOS[name]
    a = Planner(PlannerParameters.paper(repetitions=2, dwell=1.0, **params), t0=t0)
    b = Planner(PlannerParameters.paper(repetitions=2, dwell=1.0, **params), t0=t0)
    j = 0
    while not b.done or j < 5:
        n = 3 if j % 13 == 7 else 1
        wx, wy = rates(b)
        tx, ty = 0.01 * math.sin(0.1 * j), -0.02 * math.cos(0.07 * j)
        t = t0 + b.k * H
        out_a = a.step_at(t, n * H, (tx, wx, ty, wy))
        b.check_time(t)
        out_b = b.step(b.samples_in(n * H), tx, wx, ty, wy)
        assert bits(out_a) == bits(out_b), (name, j)
        assert [getattr(a, s) for s in STATE] == [getattr(b, s) for s in STATE], (name, j)
        j += 1
    assert a.replans == b.replans


@pytest.mark.parametrize("t, h", [(0.02, H), (0.0, H), (math.nan, H), (math.inf, H),
                                  (0.01, 0.0), (0.01, -H), (0.01, math.nan), (0.01, math.inf)])
def test_step_at_refuses_what_they_refuse(t, h):
    a, b = Planner(PlannerParameters.paper()), Planner(PlannerParameters.paper())
    for p in (a, b):
        p.step(1, 0.0, 0.0, 0.0, 0.0)
    with pytest.raises(PlannerError) as refused:
        b.check_time(t) if math.isfinite(h) and h == H else refuse_step_size(h, PlannerError)
    with pytest.raises(PlannerError, match=f"^{re.escape(str(refused.value))}$"):
        a.step_at(t, h, (0.0, 0.0, 0.0, 0.0))
    assert a.k == b.k == 1
