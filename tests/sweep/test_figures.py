"""The sweep's scatters show every run (failed ones and ones without a value too) and draw a
category as a category."""
import math

import pytest

from orchestration.studies.sweep import load_sweep_file
from orchestration.studies.sweep.figures import _positions, _scatter_panel, categories
from orchestration.viz.figure import pyplot

BODY = '''runs = 6
[distributions]
"plant.sensor_fault" = { choice = [2, 0, 1] }
"plant.m" = { uniform = [0.5, 1.0] }
'''


@pytest.fixture
def spec(sweep_file):
    return load_sweep_file(sweep_file(BODY))


def rows():
    """Six rows: two within the bounds, one that missed, one never settled, one failed, one crashed."""
    base = {"within_bounds": True, "missed": "", "cause": ""}
    out = []
    for i, (status, fault, m, settle, within) in enumerate((
            ("complete", 0, 0.6, 4.9, True), ("complete", 1, 0.7, 4.8, True), ("complete", 2, 0.8, 6.2, False),
            ("complete", 2, 0.9, None, False), ("failed", 1, 0.55, None, None), ("crashed", 0, 0.95, None, None))):
        out.append({**base, "index": i, "status": status, "plant.sensor_fault": fault, "plant.m": m,
                    "settling_time_s": settle, "within_bounds": within})
    return out


def offsets(ax):
    return {c.get_label(): len(c.get_offsets()) for c in ax.collections}


def test_a_choice_is_a_category_in_the_file_s_order(spec):
    assert categories(spec, "plant.sensor_fault") == [2, 0, 1]
    assert categories(spec, "plant.m") is None
    x = _positions(spec, "plant.sensor_fault", rows())
    # each run near its category's tick (2 -> 0, 0 -> 1, 1 -> 2), never between two of them
    assert [round(v) for v in x] == [1, 2, 0, 0, 2, 1]
    assert all(abs(v - round(v)) <= 0.15 + 1e-12 for v in x)
    assert list(_positions(spec, "plant.m", rows())) == [0.6, 0.7, 0.8, 0.9, 0.55, 0.95]


def test_every_run_is_on_the_scatter(spec):
    fig, ax = pyplot.subplots()
    _scatter_panel(ax, spec, rows(), "plant.sensor_fault", "settling_time_s")
    assert offsets(ax) == {"within bounds": 2, "missed a bound": 1, "never settled": 1, "failed or crashed": 2}
    assert [t.get_text() for t in ax.get_xticklabels()] == ["2", "0", "1"]
    assert ax.get_title() == "3 of 6 runs, 1 without a value, 2 failed"
    assert "(category)" in ax.get_xlabel()
    fig2, ax2 = pyplot.subplots()
    _scatter_panel(ax2, spec, rows(), "plant.m", "settling_time_s")
    assert sum(offsets(ax2).values()) == 6 and "(category)" not in ax2.get_xlabel()
    # the failed and crashed runs sit at their drawn value on the bottom edge
    failed = next(c for c in ax2.collections if c.get_label() == "failed or crashed")
    assert sorted(failed.get_offsets()[:, 0]) == [0.55, 0.95]
    assert all(math.isclose(y, 0.03) for y in failed.get_offsets()[:, 1])
    pyplot.close("all")
