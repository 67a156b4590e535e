"""Anti-sway strategies end to end on the built FMUs: the shapers against their theory, the benchmark.

(a) A single move without hoisting, at small amplitude (the fast trajectory's blends, a 2 s
constant-velocity zone, the rope at 0.20 m): the residual swing of the shaped move over that of
the unshaped LSPB (Scenario II), with the shaper designed for a frequency off by -20 % ... +20 %
(``l_design = l r^2``, r = actual/design frequency), follows each shaper's analytic curve
within 2 percentage points.  (b) At the nominal length every shaper leaves less than a tenth of
the unshaped residual.
"""
import math
import os
import signal
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from orchestration.analysis import find_transitions
from orchestration.cli import main as cli
from orchestration.cosim.errors import ConfigError
from orchestration.cosim.master import Master
from orchestration.crane.scenarios import paper_case
from orchestration.studies import benchmark
from orchestration.studies.benchmark import command as benchmark_command
from shaper_planner_fmu.shaper import residual_analytic

L = 0.20
G = 9.81
#: the move: fast blends (t_b = 2 s), t_f = 6 s (a 2 s constant zone holds even ZVD at r = 0.8), no hoisting
MOVE = {"repetitions": 1, "l_low": L, "l_high": L, "t_f": 6.0}
#: through the first move's dwell (the longest shaped move ends by 7.2 s, its dwell 4 s later)
STOP = 11.5
RATIOS = (0.8, 0.9, 1.0, 1.1, 1.2)
SHAPERS = {"ZV": 0, "ZVD": 1, "EI": 2}


@pytest.fixture(scope="session")
def strategy_fmus(build):
    """{CATALOGUE key: path} of every FMU the benchmark uses, freshly built."""
    return {key: build(key) for key in benchmark.FMU_KEYS}


def _run(fmus, planner_key, planner_params):
    cfg = paper_case("fast", "II", fmus={"plant": fmus["plant"], "controller": fmus["controller"],
                                         "planner": fmus[planner_key]})
    cfg = replace(cfg, parameters={"planner": planner_params}, stop_time=STOP, stop_when=None)
    return Master(cfg).run()


def _residual(r):
    """The load's residual swing in the plane over the first move's dwell: the mean of
    sqrt(theta_x^2 + theta_y^2 + (omega_x^2 + omega_y^2)/w^2), w = sqrt(g/l) [rad]."""
    transitions, source = find_transitions(r)
    assert source == "zones"
    first = transitions[0]
    rows = slice(first.dwell[0] + 1, first.dwell[1] + 2)       # plant rows of the dwell
    w2 = G / L
    amp = np.sqrt(r["plant.theta_x"][rows] ** 2 + r["plant.theta_y"][rows] ** 2
                  + (r["plant.omega_x"][rows] ** 2 + r["plant.omega_y"][rows] ** 2) / w2)
    return float(amp.mean())


@pytest.fixture(scope="session")
def unshaped(strategy_fmus):
    r = _run(strategy_fmus, "planner", dict(MOVE))
    residual = _residual(r)
    # small amplitude: about 1.2 deg in the plane (0.86 deg per axis), the blends' lean is 0.33 deg
    assert 0.5 < math.degrees(residual) < 2.0
    return residual


@pytest.mark.parametrize("name", list(SHAPERS))
def test_shaper_residual_follows_its_sensitivity_curve(strategy_fmus, unshaped, name):
    errors = {}
    for ratio in RATIOS:
        params = dict(MOVE, shaper=SHAPERS[name], frequency_mode=0, l_design=L * ratio ** 2)
        measured = _residual(_run(strategy_fmus, "shaper_planner", params)) / unshaped
        errors[ratio] = (measured, residual_analytic(name, ratio))
    worst = max(abs(m - a) for m, a in errors.values())
    assert worst <= 0.02, errors


@pytest.mark.parametrize("mode", [0, 1], ids=["fixed", "scheduled"])
@pytest.mark.parametrize("name", list(SHAPERS))
def test_every_shaper_leaves_below_a_tenth_at_the_nominal_length(strategy_fmus, unshaped, name, mode):
    r = _run(strategy_fmus, "shaper_planner", dict(MOVE, shaper=SHAPERS[name], frequency_mode=mode))
    # the residual when the move ends (the planner's first sample at rest) and over its dwell
    first = find_transitions(r)[0][0]
    w2 = G / L
    at_end = math.sqrt(r["plant.theta_x"][first.end] ** 2 + r["plant.theta_y"][first.end] ** 2
                       + (r["plant.omega_x"][first.end] ** 2 + r["plant.omega_y"][first.end] ** 2) / w2)
    assert at_end < 0.1 * unshaped
    assert _residual(r) < 0.1 * unshaped


# -- the benchmark ------------------------------------------------------------------------------------
@pytest.mark.parametrize("kwargs, words", [
    ({"strategies": ["paper-II", "ZZV"]}, ["unknown strategy 'ZZV'", "ZVD-fixed"]),
    ({"l_design": 0.0}, ["l_design = 0.0", "> 0"]),
    ({"l_design": -0.1}, ["l_design = -0.1"]),
    ({"l_design": 0.5, "strategies": ["ZVD-fixed"]}, ["strategy ZVD-fixed", "does not fit", "l_design = 0.5 m"]),
    ({"points": 1}, ["--points = 1"]),
])
def test_benchmark_refuses_bad_input_at_start_up(strategy_fmus, tmp_path, kwargs, words):
    with pytest.raises(ConfigError) as err:
        benchmark.run_benchmark("fast", fmus=strategy_fmus, out=tmp_path, robustness=False, **kwargs)
    for word in words:
        assert word in str(err.value), str(err.value)
    assert "\n" not in str(err.value)
    assert list(tmp_path.iterdir()) == []                 # nothing run, nothing written


def test_benchmark_table_is_deterministic_and_ranks_the_strategies(strategy_fmus, tmp_path):
    names = ["paper-II", "paper-III", "ZVD-scheduled", "LQR"]
    runs = [benchmark.run_benchmark("fast", fmus=strategy_fmus, out=tmp_path / str(i), strategies=names,
                                    robustness=False, figures=i == 0) for i in range(2)]
    for name in ("benchmark.csv", "benchmark.md"):
        assert (tmp_path / "0" / name).read_bytes() == (tmp_path / "1" / name).read_bytes()
    assert (tmp_path / "0" / "swing_overlay.png").stat().st_size > 0
    assert (tmp_path / "0" / "benchmark_bars.png").stat().st_size > 0
    t = runs[0].table
    assert list(t) == names
    ii = t["paper-II"]
    # shaping and the LQR both leave a fraction of Scenario II's residual swing, within 1 mm
    assert t["ZVD-scheduled"]["residual_end_dwell_deg"] < 0.1 * ii["residual_end_dwell_deg"]
    assert t["LQR"]["residual_end_dwell_deg"] < 0.2 * ii["residual_end_dwell_deg"]
    for name in names:
        assert t[name]["end_error_mm"] < 1.0 and t[name]["max_abs_u_xy_V"] < 24.0
    # the shaped move lasts longer by its shaper's duration; the paper's moves are 5 s
    assert ii["move_duration_s"] == pytest.approx(5.0)
    assert t["ZVD-scheduled"]["move_duration_s"] == pytest.approx(5.0 + 2 * math.pi * math.sqrt(0.2 / G), abs=0.011)
    # the paper's Scenario II never settles within 0.2 deg in its dwells; the shaper does at once
    assert ii["settle_s"] is None and t["ZVD-scheduled"]["settle_s"] < 6.5
    md = (tmp_path / "0" / "benchmark.md").read_text()
    assert "| paper-II |" in md and "never" in md


def test_benchmark_robustness_runs_on_the_sweep_engine(strategy_fmus, tmp_path):
    run = benchmark.run_benchmark("fast", fmus=strategy_fmus, out=tmp_path, strategies=["paper-II", "ZVD-fixed"],
                                  points=2, workers=1, figures=True)
    axes = ["mass", "gust"] + (["l_hook"] if benchmark.plant_declares(strategy_fmus, "l_hook") else [])
    assert len(run.robustness) == 2 * 2 * len(axes)
    assert all(r["status"] == "complete" for r in run.robustness), [r["cause"] for r in run.robustness]
    if "l_hook" not in axes:
        assert run.skipped and "l_hook" in run.skipped[0]
    rows = (tmp_path / "robustness.csv").read_text().splitlines()
    assert rows[0].startswith("axis,value,strategy,status,residual_swing_deg")
    assert len(rows) == 1 + len(run.robustness)
    for axis in axes:
        assert (tmp_path / f"robustness_{axis}.png").exists()
    by = {(r["parameters"]["axis"], r["parameters"]["value"], r["parameters"]["strategy"]): r for r in run.robustness}
    # the mass axis: 0.5 and 2 times the controller's 0.8 kg; a gust of 1 N swings the load more than none
    assert ("mass", 0.4, "paper-II") in by and ("mass", 1.6, "ZVD-fixed") in by
    for s in ("paper-II", "ZVD-fixed"):
        assert by[("gust", 1.0, s)]["residual_swing_deg"] > by[("gust", 0.0, s)]["residual_swing_deg"]


def test_an_interrupted_benchmark_keeps_the_earlier_one(strategy_fmus, tmp_path, monkeypatch):
    """SIGINT while the table runs: exit 130 for the CLI, the earlier benchmark's files as they were."""
    out = tmp_path / "bench"
    out.mkdir()
    (out / "benchmark.csv").write_text("an earlier benchmark\n")
    original = benchmark.run_table

    def interrupted_table(*args, **kwargs):
        os.kill(os.getpid(), signal.SIGINT)
        return original(*args, **kwargs)

    monkeypatch.setattr(benchmark_command, "run_table", interrupted_table)
    code = cli.main(["benchmark", "--strategies", "paper-III", "--no-robustness", "--no-figures", "--out", str(out),
                     "--fmu-dir", str(Path(strategy_fmus["plant"]).parent)])
    assert code == 130
    assert (out / "benchmark.csv").read_text() == "an earlier benchmark\n"
    assert (out / "error.txt").read_text().startswith("benchmark interrupted before its files were written")
    assert not list(out.glob(".*.tmp"))
