"""Every run of the paper's cases against its golden file (``tests/golden``, written by ``make golden``).

The tolerance is relative 1e-9 on every metric and on six summaries of every recorded column
(first, last, min, max, sum, sum of squares): a change from 0.076 mm to 0.077 mm fails, and so
does any change of any trajectory.  No looser tolerance is needed on this platform: the runs are
deterministic, and the only differences seen are in the last bits of sums of metrics.
"""
import pytest

from tests.golden import CASES, MACHINE_KEYS, differences, load, summary


@pytest.mark.parametrize("case", list(CASES))
def test_run_matches_its_golden_file(runs, case):
    trajectory, scenario, coupling = CASES[case]
    key = (trajectory, scenario) if coupling == "gauss-seidel" else (trajectory, scenario, "jacobi")
    results, metrics = runs[key]
    problems = differences(load(case), summary(results, metrics))
    assert problems == [], "\n".join(problems[:20]) + "\n(rewrite with make golden if intended)"


def test_the_comparison_catches_a_tenth_of_a_millimetre():
    golden = load("fast-III")
    changed = {**golden, "metrics": {**golden["metrics"],
                                     "max_end_of_transition_error_mm": golden["metrics"]["max_end_of_transition_error_mm"]
                                     * (1 + 2e-9)}}
    assert differences(golden, changed) == [
        f".metrics.max_end_of_transition_error_mm: {changed['metrics']['max_end_of_transition_error_mm']!r}, "
        f"golden {golden['metrics']['max_end_of_transition_error_mm']!r}"]
    assert 0.07 < golden["metrics"]["max_end_of_transition_error_mm"] < 0.08
    assert not MACHINE_KEYS & set(golden["metrics"])
