"""A drawn range that breaks eq. (43) is refused before any run, naming the constraint."""
import pytest

from orchestration.cosim.errors import ConfigError
from orchestration.studies.sweep import load_sweep_file, make_tasks
from orchestration.studies.sweep.constraints import eq43_margin

# fast trajectory: t_b = 2 s, l_high = 0.10 m, k_theta = 0.17 m/(s.rad): |l_low - l_high| <= 0.1133 m
PLANNER = {"trajectory": 1, "t_b": 0.0, "l_low": 0.0, "l_high": 0.0, "swing_control": True, "enforce_eq43": True,
           "k_theta_x": 0.17, "k_theta_y": 0.17}


def test_margin_of_eq43():
    assert eq43_margin(PLANNER) == pytest.approx(0.17 - 1.5 * 2 * 0.10 / 2.0)
    assert eq43_margin({**PLANNER, "l_low": 0.30}) == pytest.approx(0.17 - 1.5 * 0.20)
    assert eq43_margin({**PLANNER, "l_low": 0.30, "swing_control": False}) is None
    assert eq43_margin({**PLANNER, "l_low": 0.30, "enforce_eq43": False}) is None
    assert eq43_margin({**PLANNER, "trajectory": 0}) == pytest.approx(0.17 - 1.5 * 2 * 0.20 / 4.0)


def test_a_range_that_breaks_eq43_is_refused_before_any_run(sweep_file):
    path = sweep_file('runs = 200\nseed = 1\n[distributions]\n"planner.l_low" = { uniform = [0.15, 0.30] }\n')
    with pytest.raises(ConfigError) as err:
        make_tasks(load_sweep_file(path))
    message = str(err.value)
    assert "eq. (43)" in message and "planner.l_low = 0.3" in message and "\n" not in message
    assert " of 200 drawn runs would be refused" in message


def test_a_corner_breaks_it_even_when_no_draw_does(sweep_file):
    # a gain drawn low with a range of l_low drawn high: only the corner (0.12, 0.22) breaks it
    body = ('runs = 3\nseed = 0\n[distributions]\n"planner.l_low" = { uniform = [0.15, 0.22] }\n'
            '"planner.k_theta_x" = { uniform = [0.12, 0.4] }\n')
    with pytest.raises(ConfigError, match=r"planner.l_low = 0.22, planner.k_theta_x = 0.12"):
        make_tasks(load_sweep_file(sweep_file(body)))


def test_a_range_within_eq43_or_without_swing_control_runs(sweep_file):
    ok = '[distributions]\n"planner.l_low" = { uniform = [0.15, 0.21] }\n'
    assert len(make_tasks(load_sweep_file(sweep_file("runs = 4\n" + ok)))) == 4
    off = ('runs = 4\n[distributions]\n"planner.l_low" = { uniform = [0.15, 0.30] }\n'
           '"planner.swing_control" = { choice = [false] }\n')
    assert len(make_tasks(load_sweep_file(sweep_file(off)))) == 4
