"""Fuzzing each FMU through fmpy: hostile parameters, inputs, step sizes and times.

For each FMU of the catalogue, hypothesis draws ``EXAMPLES`` cases: a subset of the parameters
overridden with values mixing NaN, +-inf, 0, negative, huge (1e300, DBL_MAX), tiny and
subnormal numbers, the range boundaries and plausible values; some inputs set in
initialization mode; a start time; then 1-8 doSteps, each with some inputs set (now and then
a parameter too, which must be refused once initialized) and a step size that is usually the
master's, sometimes an odd one (not a multiple of 0.01 s) and sometimes 0, negative, NaN, inf
or huge, occasionally at a wrong or non-finite time.  The cases that broke an FMU before it
was fixed (``REGRESSIONS``) run first, every time.

Every FMI call must return fmi2OK or fmi2Error (never fmi2Fatal: pythonfmu would have lost
the instance and the next call would crash this process), every fmi2Error must come with a
logged message that says what failed, and after every doStep the Real outputs must be finite.
A parameter is refused at fmi2Set* exactly where its table says the value is invalid; an input
never is, and a doStep is refused while an input holds an invalid value (see ``harness`` for
the full list of rules).  The run is deterministic (``derandomize``),
so CI sees the same cases every time.  One instance per FMU is reused through fmi2Reset, and
freed at the end: the process must still be alive and the instance free cleanly.
"""
from __future__ import annotations

import math
import os
import time

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from orchestration.cosim.fmu import FmuInstance
from tests.helpers.catalogue import KEYS, table

from . import strategies as S
from .harness import FmuFuzzer

#: cases per FMU (at least 1000); CRANE_FUZZ_EXAMPLES overrides it for exploring
EXAMPLES = int(os.environ.get("CRANE_FUZZ_EXAMPLES", 1000))

FUZZ_SETTINGS = settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None,
                         suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                                HealthCheck.filter_too_much])


@pytest.fixture(scope="module")
def fuzzers(build):
    """``fuzzers(role)`` -> an FmuFuzzer on one instance of that FMU, freed after the module."""
    cache = {}

    def get(role):
        if role not in cache:
            cache[role] = FmuFuzzer(FmuInstance(build(role), f"fuzz-{role}"), table(role))
        return cache[role]

    yield get
    for fuzzer in cache.values():
        fuzzer.inst.close()


def _some(variables, max_size: int, bounds: dict):
    """Assignments to some of ``variables`` (none, for an FMU that has none of that kind)."""
    return S.assignments(variables, max_size=max_size, bounds=bounds) if variables else st.just([])


def cases(fuzzer: FmuFuzzer):
    """(params, init_inputs, start_time, steps) for one FMU."""
    bounds = fuzzer.bounds
    late = S.weighted((9, st.just([])), (1, _some(fuzzer.parameters, 1, bounds)))
    step = st.tuples(_some(fuzzer.inputs, 3, bounds), late, S.step_sizes(), S.step_times())
    return st.tuples(
        _some(fuzzer.parameters, 4, bounds),
        _some(fuzzer.inputs, 2, bounds),
        S.start_times(),
        st.lists(step, min_size=1, max_size=8),
    )


BIG, NAN, INF = S.BIG, S.NAN, S.INF
_STEP = ([], [], 0.01, None)

#: cases that broke an FMU before it was fixed (each fails, or hangs, on the FMUs of commit
#: f34d7b9); hypothesis runs them first, every time (an FMU without any runs none)
REGRESSIONS: dict[str, list] = {
    "plant": [
        # doStep(h = 1e300): ~1e302 RK4 sub-steps, the host hung
        ([], [], 0.0, [([], [], 1e300, None)]),
        # h = NaN / inf: "internal error ValueError/OverflowError" instead of a reason
        ([], [], 0.0, [([], [], NAN, None)]), ([], [], 0.0, [([], [], INF, None)]),
        # h = 0 and h < 0 were accepted (integrating backwards); FMI wants h > 0
        ([], [], 0.0, [([], [], 0.0, None)]), ([], [], 0.0, [([], [], -0.01, None)]),
        # a DBL_MAX wind force: sin(inf) mid-step, "internal error ValueError: math domain error"
        ([], [], 0.0, [([("f_wind_x", BIG)], [], 0.01, None)]),
        # energy = -inf / NaN was output with fmi2OK (m, g, initial rates near DBL_MAX)
        ([("m", BIG)], [], 0.0, [_STEP]), ([("g", BIG)], [], 0.0, [_STEP]),
        ([("omega_x0", BIG)], [], 0.0, [_STEP]), ([("v_l0", 1e200)], [], 0.0, [_STEP]),
        # r_g*R_p underflowing to 0 or overflowing: "initialization refused: float division by zero"
        ([("R_px", S.DENORMAL)], [], 0.0, [_STEP]), ([("r_gy", 1e300), ("R_py", 1e300)], [], 0.0, [_STEP]),
        # a non-finite start time was accepted
        ([], [], NAN, [_STEP]),
    ],
    "controller": [
        # doStep(h = 1e300): 1e302 samples, the host hung
        ([], [], 0.0, [([], [], 1e300, None)]), ([("T_s", 1e-6)], [], 0.0, [([], [], 1e300, None)]),
        # a doStep at t = inf was accepted
        ([], [], 0.0, [_STEP, ([], [], 0.01, INF)]),
        # (already refused cleanly before the fixes: kept as guards)
        ([], [], 0.0, [([], [], NAN, None)]), ([("r_gx", BIG), ("R_px", BIG)], [], 0.0, [_STEP]),
        # K_el = DBL_MAX: B*K = inf, numpy refused the eigenvalues ("Array must not contain infs")
        ([("K_el", BIG)], [], 0.0, [_STEP]),
    ],
    "planner": [
        # T_s = 1e-300: one 0.01 s doStep is 1e298 samples, the host hung; so did h = 1e300
        ([("T_s", 1e-300)], [], 0.0, [_STEP]), ([], [], 0.0, [([], [], 1e300, None)]),
        # T_s = DBL_MIN: t_b/T_s = inf, "cannot convert float infinity to integer"
        ([("T_s", S.TINY)], [], 0.0, [_STEP]),
        # h = NaN: "internal error ValueError: cannot convert float NaN to integer"
        ([], [], 0.0, [([], [], NAN, None)]),
        # start time NaN: t_end = NaN was output with fmi2OK
        ([], [], NAN, [_STEP]),
        # l_low near DBL_MAX: a_l_cmd, plan_v_lr, plan_a_lr = inf with fmi2OK
        ([("l_low", BIG), ("swing_control", False)], [], 0.0, [_STEP]),
        # k_theta_x * omega_x_est overflows: a_x_cmd = a_x_corr = inf with fmi2OK
        ([("k_theta_x", BIG)], [], 0.0, [([("omega_x_est", BIG)], [], 0.01, None)]),
    ],
}

#: every declared bound is inclusive (a value exactly at it initializes and steps),
#: and an input is never refused at fmi2Set*: a host's placeholder (0, NaN) before
#: initialization is stored, the doStep that would use it is refused, a valid value repairs it
_HALF_PI = math.pi / 2
REGRESSIONS["plant"] += [
    ([("max_substep", 1e-6)], [], 0.0, [_STEP]), ([("encoder_noise", 1e6)], [], 0.0, [_STEP]),
    ([], [("u_x", NAN)], 0.0, [_STEP, ([("u_x", 1.0)], [], 0.01, None), _STEP]),
    ([], [], 0.0, [([("f_wind_y", -INF)], [], 0.01, None), ([("f_wind_y", 0.0)], [], 0.01, None)]),
]
REGRESSIONS["controller"] += [
    ([("B_ex", 0.0), ("alpha1_l", 0.0)], [], 0.0, [_STEP]),
    ([], [("l_meas", 0.0), ("x_meas", 0.0)], 0.0, [_STEP, ([("l_meas", 0.2)], [], 0.01, None), _STEP]),
    ([], [("theta_x_meas", NAN)], 0.0, [_STEP, ([("theta_x_meas", 0.0)], [], 0.01, None)]),
    ([], [], 0.0, [_STEP, ([("theta_y_meas", -_HALF_PI)], [], 0.01, None), ([("theta_y_meas", 0.1)], [], 0.01, None)]),
]
REGRESSIONS["planner"] += [
    ([("dwell", 0.0), ("trajectory", 0)], [], 0.0, [_STEP]),
    ([], [("theta_y_est", _HALF_PI)], 0.0, [_STEP, ([("theta_y_est", 0.0)], [], 0.01, None), _STEP]),
    ([], [("omega_x_est", NAN)], 0.0, [([("omega_x_est", 0.0)], [], 0.01, None)]),
]


#: defects the fuzzing found in an FMU and its package has yet to fix, each with the case that
#: shows it (in REGRESSIONS): that FMU is not fuzzed until the entry goes (the first one hangs)
KNOWN_DEFECTS = {
    "shaper_planner": "exitInitializationMode samples the hoist profile one planner sample at a time "
                      "(shaper_planner_fmu.model._hoist_profile): T_s = 1e-6 s takes minutes, a smaller T_s "
                      "hangs the host instead of being refused",
    "lqr_controller": "B_el = 5e-324 (a valid value): the first doStep fails with 'internal error "
                      "ZeroDivisionError: float division by zero' instead of a refusal naming the parameter",
}
REGRESSIONS["shaper_planner"] = [([("T_s", 1e-6)], [], 0.0, [_STEP])]
REGRESSIONS["lqr_controller"] = [([("B_el", S.DENORMAL)], [], 0.0, [_STEP])]


def _fuzz(fuzzer: FmuFuzzer, role: str):
    started = time.perf_counter()

    def run(case):
        fuzzer.run_case(*case)

    for case in reversed(REGRESSIONS.get(role, [])):
        run = example(case=case)(run)
    run = FUZZ_SETTINGS(given(case=cases(fuzzer))(run))

    run()
    stats = fuzzer.stats
    elapsed = time.perf_counter() - started
    print(f"\n{fuzzer.inst.md.modelName}: {stats['cases']} cases in {elapsed:.1f} s; "
          f"initialized {stats['initialized']}, refused {stats['init_refused']}; "
          f"steps ok {stats['steps_ok']}, refused {stats['steps_error']} ({stats['steps_refused_inputs']} for "
          f"their inputs); sets refused {stats['sets_refused']}")
    for key, count in sorted(stats["messages"].items(), key=lambda kv: -kv[1])[:25]:
        print(f"  {count:5d}  {key}")
    return stats


@pytest.mark.parametrize("role", [
    pytest.param(key, marks=pytest.mark.xfail(reason=KNOWN_DEFECTS[key], run=False)) if key in KNOWN_DEFECTS
    else key for key in KEYS])
def test_fuzz_fmu(fuzzers, role):
    """≥ 1000 hostile cases on the FMU: only fmi2OK or fmi2Error with a reason, never fatal or NaN.

    Also checks that the fuzzing reached the model: a good share of the cases initialize
    and step successfully, and a good share are refused (both outcomes are exercised).
    """
    fuzzer = fuzzers(role)
    stats = _fuzz(fuzzer, role)
    assert stats["cases"] >= EXAMPLES
    assert stats["initialized"] >= EXAMPLES // 5, stats
    assert stats["steps_ok"] >= EXAMPLES // 2 and stats["steps_error"] >= EXAMPLES // 10, stats
    if fuzzer.inputs:
        assert stats["steps_refused_inputs"] >= EXAMPLES // 20, stats
    # some initializations are refused: joint constraints between parameters, or valid values
    # whose products leave the range of floats (the plant's parameters have no joint constraints)
    assert stats["init_refused"] >= EXAMPLES // 50, stats
    # the instance survived everything: it still runs the default configuration
    steps_ok = stats["steps_ok"]
    fuzzer.run_case([], [], 0.0, [([], [], 0.01, None)] * 3)
    assert fuzzer.stats["steps_ok"] == steps_ok + 3
