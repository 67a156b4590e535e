"""Hypothesis strategies for FMU fuzzing: hostile numbers, parameter overrides, step sequences.

Every strategy draws from the variables' own model description (``fmpy`` model variables),
so a parameter added to a table is fuzzed without touching these tests.  The model
description declares only inclusive bounds; the edges of an excluded one (``m > 0``) come
from the variable table when the caller passes its ranges (``bounds``).
"""
from __future__ import annotations

import math
import sys

from hypothesis import strategies as st

NAN, INF = math.nan, math.inf
HUGE = 1e300
BIG = sys.float_info.max
TINY = sys.float_info.min          # smallest normal
DENORMAL = 5e-324                  # smallest subnormal

#: numbers that break naive code: NaN, +-inf, signed zeros, huge, tiny, subnormal
SPECIAL = (NAN, -NAN, INF, -INF, 0.0, -0.0, HUGE, -HUGE, BIG, -BIG, 1e10, -1e10,
           TINY, -TINY, DENORMAL, -DENORMAL, 1e-300, -1e-300, 1e-10, -1.0, 1.0)

INT32_MIN, INT32_MAX = -2**31, 2**31 - 1

#: communication step sizes: the master's, other whole multiples of 0.01 s, and hostile ones: not
#: > 0, absurdly long, and (sample and hold for a discrete FMU) odd ones and ones too short for a sample
GOOD_STEPS = (0.01, 0.01, 0.01, 0.02, 0.03, 0.05, 0.1)
BAD_STEPS = (0.0, -0.0, -0.01, -1.0, NAN, INF, -INF, HUGE, -HUGE, BIG, 1e10, DENORMAL, 1e-300,
             0.015, 0.0100001, 0.01 * (1 + 1e-7), 0.005, 2.2e-12)


def weighted(*choices):
    """``weighted((3, a), (1, b))``: a with probability 3/4, b with 1/4 (``one_of`` is uniform)."""
    total = sum(w for w, _ in choices)

    def pick(i):
        for w, strategy in choices:
            if i < w:
                return strategy
            i -= w
        raise AssertionError(i)

    return st.integers(0, total - 1).flatmap(pick)


def _float(v) -> float:
    return float(v) if v is not None else None


def real_values(start=None, lo=None, hi=None):
    """A Real value for a variable with start value ``start`` and range [lo, hi] (None: unbounded).

    Mixes the special values, the range boundaries and their neighbours (open bounds are the
    classic off-by-one), plausible values near the start value, its negative, ordinary
    magnitudes and any float at all.
    """
    start = 0.0 if start is None else float(start)
    branches = [
        st.sampled_from(SPECIAL),
        st.floats(-1e3, 1e3),
        st.floats(allow_nan=True, allow_infinity=True),
        st.floats(0.5, 2.0).map(lambda f: start * f if start else f - 1.25),
        st.floats(0.5, 2.0).map(lambda f: -start * f if start else 1.25 - f),
    ]
    edges = []
    for bound in (lo, hi):
        if bound is not None and math.isfinite(bound):
            edges += [bound, math.nextafter(bound, -INF), math.nextafter(bound, INF)]
    if edges:
        branches.append(st.sampled_from(edges))
    return st.one_of(branches)


def integer_values(start=None, lo=None, hi=None):
    """An Integer value: near the range and the start value, the int32 extremes, any int32."""
    near = [v for v in (lo, hi, start) if v is not None]
    centre = int(near[0]) if near else 0
    return st.one_of(
        st.sampled_from(sorted({0, 1, -1, 2, 3, INT32_MIN, INT32_MAX} | {int(v) + d for v in near for d in (-1, 0, 1)})),
        st.integers(centre - 5, centre + 5),
        st.integers(INT32_MIN, INT32_MAX),
    )


def values_for(variable, bounds=None):
    """Strategy for one fmpy model variable, by its type, start and range.

    ``bounds``: the variable's (min, max) from its table, excluded bounds included; default
    the model description's (inclusive) ones.
    """
    if variable.type == "Real":
        lo, hi = bounds if bounds is not None else (variable.min, variable.max)
        return real_values(_float(variable.start), _float(lo), _float(hi))
    if variable.type == "Integer":
        lo = int(variable.min) if variable.min is not None else None
        hi = int(variable.max) if variable.max is not None else None
        return integer_values(int(variable.start) if variable.start is not None else None, lo, hi)
    if variable.type == "Boolean":
        return st.booleans()
    raise ValueError(f"no strategy for {variable.type} variable {variable.name}")


def assignments(variables, max_size: int, bounds=None):
    """A list of (name, value): a random subset (in random order) of ``variables``.

    ``bounds``: {name: (min, max)} from the variable tables (see :func:`values_for`).
    """
    by_name = {v.name: v for v in variables}
    bounds = bounds or {}

    @st.composite
    def draw(draw_):
        names = draw_(st.lists(st.sampled_from(sorted(by_name)), unique=True, max_size=max_size))
        return [(n, draw_(values_for(by_name[n], bounds.get(n)))) for n in names]

    return draw()


def step_sizes():
    """The master's step sizes (80 %), odd ones in (0, 0.1] (10 %), hostile ones (10 %)."""
    return weighted((80, st.sampled_from(GOOD_STEPS)), (10, st.floats(1e-4, 0.1)), (10, st.sampled_from(BAD_STEPS)))


def start_times():
    """The experiment's start time: 0 (80 %), another one (15 %), a hostile one (5 %)."""
    return weighted((80, st.just(0.0)), (15, st.floats(-100.0, 100.0)),
                    (5, st.sampled_from((NAN, INF, -INF, HUGE, -HUGE))))


def step_times():
    """A step's communication point: None = in order (95 %), else a wrong or hostile one."""
    return weighted((95, st.just(None)), (5, st.sampled_from((NAN, INF, -INF, -1.0, 0.0, 1e300))))
