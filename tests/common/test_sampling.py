"""cranefmi.sampling: whole samples of a step, the time of the current sample (pure, no FMU)."""
import math

import pytest

from cranefmi.errors import ModelError
from cranefmi.sampling import MAX_SAMPLES_PER_STEP, MULTIPLE_RTOL, check_sample_time, samples_in


class CoreError(ModelError):
    """A core's own error class, as the controller and the planner pass theirs."""


@pytest.mark.parametrize("h, T_s, n", [
    (0.01, 0.01, 1), (1.0, 0.01, 100), (0.01 + 0.01 + 0.01, 0.01, 3),   # 0.030000000000000002
    (0.02 * (1 + 5e-10), 0.01, 2), (0.02 * (1 - 5e-10), 0.01, 2), (0.5, 0.1, 5), (3e-6, 1e-6, 3),
])
def test_a_whole_multiple_within_the_tolerance_is_its_sample_count(h, T_s, n):
    assert samples_in(h, T_s) == n


@pytest.mark.parametrize("h", [0.015, 0.005, 0.0, -0.01, 0.02 * (1 + 1e-8), 0.02 * (1 - 1e-8),
                               math.nan, math.inf, -math.inf])
def test_anything_else_is_refused_with_the_cores_error_and_name(h):
    with pytest.raises(CoreError, match=r"not a whole multiple of the sampling time T_s = 0\.01 s") as info:
        samples_in(h, 0.01, CoreError, "the core")
    assert str(info.value).endswith("the core runs whole samples only")
    assert f"h = {h!r} s" in str(info.value)


def test_the_tolerance_is_relative_to_h():
    """1e-9 of h: a long step may be off by more in absolute terms than a short one."""
    assert MULTIPLE_RTOL == 1e-9
    assert samples_in(100.0 * (1 + 0.9e-9), 0.01) == 10_000
    with pytest.raises(ModelError):
        samples_in(100.0 * (1 + 1.1e-9), 0.01)


def test_the_default_error_is_model_error():
    with pytest.raises(ModelError, match="a discrete-time model runs whole samples only"):
        samples_in(0.015, 0.01)


def test_more_samples_than_the_limit_are_refused():
    assert samples_in(MAX_SAMPLES_PER_STEP * 0.5, 0.5) == MAX_SAMPLES_PER_STEP
    with pytest.raises(CoreError, match=f"is {MAX_SAMPLES_PER_STEP + 1} samples .* at most {MAX_SAMPLES_PER_STEP} "
                                        "per doStep"):
        samples_in((MAX_SAMPLES_PER_STEP + 1) * 0.5, 0.5, CoreError)
    with pytest.raises(CoreError, match="per doStep"):
        samples_in(1e300, 0.01, CoreError)                # 1e302 samples: refused, not run for hours


@pytest.mark.parametrize("t0, k, T_s", [(0.0, 0, 0.01), (0.0, 1234, 0.01), (2.5, 7, 0.01), (-1.0, 100, 0.01),
                                        (1e6, 3, 0.01)])
def test_the_time_of_sample_k_is_accepted_within_the_tolerance(t0, k, T_s):
    t = t0 + k * T_s
    check_sample_time(t, t0, k, T_s)
    check_sample_time(t + 0.5e-9 * max(abs(t), T_s), t0, k, T_s)
    # a master that adds h at every step lands within the tolerance too
    acc = t0
    for _ in range(k):
        acc += T_s
    check_sample_time(acc, t0, k, T_s)


@pytest.mark.parametrize("t", [0.02, 0.04, 0.03 + 1e-6, 0.0, -0.03, math.nan, math.inf])
def test_a_gap_a_repeat_or_a_rollback_is_refused(t):
    with pytest.raises(CoreError, match=r"but the core is at sample 3 \(t = 0\.03 s\): communication points"):
        check_sample_time(t, 0.0, 3, 0.01, CoreError, "the core")


def test_near_zero_time_is_judged_against_T_s():
    """At t = 0 the tolerance is 1e-9 T_s, not 1e-9 of zero."""
    check_sample_time(1e-13, 0.0, 0, 0.01)
    with pytest.raises(ModelError, match="the model is at sample 0"):
        check_sample_time(1e-10, 0.0, 0, 0.01)
