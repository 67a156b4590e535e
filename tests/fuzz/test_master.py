"""Fuzzing the master: random parameter overrides (and a hostile wind schedule) on the paper's loop.

Every run must end in exactly one of three ways:

* a complete run: every step taken, every recorded value finite;
* ``ConfigError`` before the first step, for a value of the wrong type, whose message names
  the component and parameter;
* ``SimulationError`` that names the component, the time (``t = ...``, consistent with the
  steps recorded) and the FMU's own log message, with status fmi2Error (never fatal), and
  partial results marked incomplete that hold only finite values.

Anything else (another exception, a crash, a hang) fails the test.  Deterministic
(``derandomize``); the FMUs are the session's fresh builds.
"""
from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from orchestration.cosim.config import Schedule
from orchestration.cosim.errors import ConfigError, SimulationError
from orchestration.cosim.master import Master
from orchestration.cosim.system import load_component
from orchestration.crane.scenarios import ROLES, paper_case

from . import strategies as S

EXAMPLES = 200
STEP = 0.01

#: values no FMI type accepts from a scenario: strings, None, lists, and non-integral or bool
#: values where an Integer or Boolean is due
BAD_TYPES = ("abc", None, [1.0], {"a": 1}, 1.5, 1)


def _value(variable):
    wrong = st.sampled_from(BAD_TYPES)
    return st.one_of(S.values_for(variable), S.values_for(variable), S.values_for(variable),
                     S.values_for(variable), S.values_for(variable), S.values_for(variable), wrong)


def _overrides(parameters):
    by_name = {v.name: v for v in parameters}

    @st.composite
    def draw(draw_):
        names = draw_(st.lists(st.sampled_from(sorted(by_name)), unique=True, min_size=1, max_size=3))
        return {n: draw_(_value(by_name[n])) for n in names}

    return draw()


def test_fuzz_master(build):
    """≥ 100 random configurations of the closed loop: complete, ConfigError or a clean SimulationError."""
    fmus = {role: build(role) for role in ROLES}
    parameters = {role: [v for v in load_component(role, path).model_description.modelVariables
                         if v.causality == "parameter"] for role, path in fmus.items()}
    outcomes = {"complete": 0, "config": 0, "simulation": 0}
    failures = {}
    midrun = []
    started = time.perf_counter()

    configs = st.fixed_dictionaries({
        # each component keeps the paper's configuration two times out of three
        "parameters": st.fixed_dictionaries({role: S.weighted((2, st.just({})), (1, _overrides(parameters[role])))
                                             for role in ROLES}),
        "stop_time": st.sampled_from((1.0, 2.0, 3.0)),
        "coupling": st.sampled_from(("gauss-seidel", "jacobi")),
        # a wind gust from a random time on, hostile half of the time: failures in mid-run
        "wind": S.weighted((1, st.none()), (1, st.tuples(st.floats(0.01, 1.0),
                                                         st.one_of(S.real_values(0.0), st.sampled_from(S.SPECIAL))))),
    })

    @settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
    @given(case=configs)
    # an infinite wind force from 0.5 s on (refused before the first step, or by the plant's doStep)
    @example(case={"parameters": {r: {} for r in ROLES}, "stop_time": 1.0, "coupling": "gauss-seidel",
                   "wind": (0.5, math.inf)})
    # a DBL_MAX gust: the plant's state leaves the floats mid-step
    @example(case={"parameters": {r: {} for r in ROLES}, "stop_time": 1.0, "coupling": "jacobi",
                   "wind": (0.5, S.BIG)})
    # a wrongly typed value, and a refused one
    @example(case={"parameters": {"planner": {"trajectory": 1.5}, "controller": {}, "plant": {}},
                   "stop_time": 1.0, "coupling": "gauss-seidel", "wind": None})
    @example(case={"parameters": {"planner": {}, "controller": {"m": 0.0}, "plant": {}},
                   "stop_time": 1.0, "coupling": "gauss-seidel", "wind": None})
    def run(case):
        outcome, detail = _run_one(fmus, case)
        outcomes[outcome] += 1
        if detail:
            failures[detail] = failures.get(detail, 0) + 1
            if not detail.endswith("at t = 0.00"):
                midrun.append(detail)

    run()
    elapsed = time.perf_counter() - started
    print(f"\nmaster: {sum(outcomes.values())} runs in {elapsed:.1f} s: {outcomes}")
    for detail, count in sorted(failures.items(), key=lambda kv: -kv[1])[:15]:
        print(f"  {count:4d}  {detail}")
    assert sum(outcomes.values()) >= EXAMPLES
    # every outcome is exercised, so each branch of the checks below ran
    assert all(count >= 5 for count in outcomes.values()), outcomes
    # and some failures happen mid-run (after steps were recorded), not only at initialization
    assert len(midrun) >= 5, failures


def _run_one(fmus, case):
    """Run one configuration; return (outcome, where it failed) after checking the outcome."""
    params = {role: dict(values) for role, values in paper_case(fmus=fmus).parameters.items()}
    for role, values in case["parameters"].items():
        params.setdefault(role, {}).update(values)
    schedules = []
    if case["wind"] is not None:
        at, force = case["wind"]
        schedules = [Schedule("plant.f_wind_x", [0.0, at], [0.0, force])]
    cfg = replace(paper_case(fmus=fmus, coupling=case["coupling"]), parameters=params, schedules=schedules,
                  stop_time=case["stop_time"], stop_when=None)
    n_max = int(round(case["stop_time"] / STEP))
    try:
        master = Master(cfg)
    except ConfigError as err:
        message = str(err)
        assert message, "ConfigError without a message"
        named = [f"{role}.{name}" for role, values in case["parameters"].items() for name in values]
        if case["wind"] is not None and not math.isfinite(case["wind"][1]):
            named.append("plant.f_wind_x")       # a non-finite schedule value is refused up front
        assert any(n in message for n in named), f"ConfigError does not name a parameter of {named}: {message}"
        return "config", None
    try:
        results = master.run()
    except SimulationError as err:
        message, partial = str(err), err.results
        assert err.component in ROLES, message
        assert message.startswith(f"{err.component} failed at t = {err.time:.2f} s ("), message
        assert err.status == 3, f"status {err.status} (3 = fmi2Error expected, 4 = fatal): {message}"
        assert err.log and err.log != "no message logged" and err.log in message, message
        assert partial is not None and partial.complete is False and partial.error == message
        assert 0.0 <= err.time <= case["stop_time"], message
        # the time named is the time of the step that failed: steps recorded before it
        assert abs(partial.steps * STEP - err.time) < 1e-9, (partial.steps, message)
        assert partial.data.shape[0] in (0, partial.steps + 1), (partial.data.shape, partial.steps)
        assert np.isfinite(partial.data).all(), f"non-finite values recorded before: {message}"
        return "simulation", f"{err.component} {err.function} at t = {err.time:.2f}"
    assert results.complete and results.error is None
    assert results.steps == n_max and results.data.shape[0] == n_max + 1
    bad = [c for c, ok in zip(results.columns, np.isfinite(results.data).all(axis=0)) if not ok]
    assert not bad, f"complete run with non-finite values in {bad}: {case}"
    return "complete", None


def test_a_nan_in_a_schedule_is_not_silently_dropped(build):
    """A schedule value NaN (TOML allows ``nan``) must be refused (ConfigError or SimulationError)."""
    fmus = {role: build(role) for role in ROLES}
    cfg = replace(paper_case(fmus=fmus), schedules=[Schedule("plant.f_wind_x", [0.0, 0.5], [0.0, math.nan])],
                  stop_time=1.0, stop_when=None)
    with pytest.raises((ConfigError, SimulationError)):
        Master(cfg).run()
