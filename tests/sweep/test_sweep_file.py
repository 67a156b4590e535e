"""Sweep files: parsing, checks against the model descriptions, seeded samples, gusts."""
import numpy as np
import pytest

from orchestration.cli import main as cli
from orchestration.cosim.errors import ConfigError
from orchestration.studies.sweep import (
    GUST_TARGETS,
    METRICS,
    Row,
    Task,
    crashed_row,
    draw_samples,
    judge,
    load_sweep_file,
    make_tasks,
    noise_seed_of,
    run_config,
)

BODY = """
runs = 5
seed = 7
[distributions]
"plant.m" = { uniform = [0.2, 2.0] }
"plant.alpha*" = { scale = [0.5, 1.5] }
"plant.encoder_noise" = { uniform = [0, 2] }
"plant.sensor_fault" = { choice = [0, 1, 2] }
[gust]
amplitude = { uniform = [0.0, 0.3] }
direction = 90
start = { uniform = [0.5, 3.0] }
duration = { normal = [0.3, 0.05] }
"""


def test_samples_are_drawn_in_file_order_from_the_seed(sweep_file, fmus):
    spec = load_sweep_file(sweep_file(BODY))
    assert spec.columns == ["plant.m", "plant.alpha1_x", "plant.alpha2_x", "plant.alpha1_y", "plant.alpha2_y",
                            "plant.alpha1_l", "plant.alpha2_l", "plant.encoder_noise", "plant.sensor_fault",
                            "gust.amplitude", "gust.direction", "gust.start", "gust.duration", "plant.noise_seed"]
    samples = draw_samples(spec)
    assert samples == draw_samples(load_sweep_file(spec.path))          # same file, same samples
    rng = np.random.default_rng(7)
    assert [s["plant.m"] for s in samples] == list(rng.uniform(0.2, 2.0, 5))
    assert [s["plant.alpha1_x"] for s in samples] == [0.0023 * f for f in rng.uniform(0.5, 1.5, 5)]
    for s in samples:
        assert 0.2 <= s["plant.m"] <= 2.0
        assert 0.5 * 0.0011 <= s["plant.alpha2_y"] <= 1.5 * 0.0011
        assert s["plant.sensor_fault"] in (0, 1, 2) and isinstance(s["plant.sensor_fault"], int)
        assert s["gust.direction"] == 90.0
    assert [s["plant.noise_seed"] for s in samples] == [noise_seed_of(7, i) for i in range(5)]
    assert len({s["plant.noise_seed"] for s in samples}) == 5
    other = draw_samples(load_sweep_file(sweep_file(BODY.replace("seed = 7", "seed = 8"), name="other")))
    assert [s["plant.m"] for s in other] != [s["plant.m"] for s in samples]


def test_a_sample_becomes_parameters_and_a_gust_schedule(sweep_file):
    spec = load_sweep_file(sweep_file(BODY))
    sample = draw_samples(spec)[0]
    cfg = run_config(spec, sample)
    assert cfg.parameters["plant"]["m"] == sample["plant.m"]
    assert cfg.parameters["plant"]["noise_seed"] == sample["plant.noise_seed"]
    assert "m" not in cfg.parameters.get("controller", {})                # the controller keeps its 0.8 kg
    assert cfg.parameters["planner"]["repetitions"] == 1
    by_target = {s.target: s for s in cfg.schedules}
    assert set(by_target) == set(GUST_TARGETS)
    a, t0, d = sample["gust.amplitude"], sample["gust.start"], sample["gust.duration"]
    t = np.array([0.0, t0 - 0.01, t0, t0 + d - 0.01, t0 + d + 0.01])
    assert np.allclose(by_target["plant.f_wind_y"].sample(t), [0, 0, a, a, 0])
    assert np.allclose(by_target["plant.f_wind_x"].sample(t), 0, atol=1e-12 * a)
    tasks = make_tasks(spec)                                           # the master accepts the system
    assert [t.index for t in tasks] == list(range(5))
    assert tasks[0].parameters == sample and tasks[0].settling == {"position_mm": 1.0, "swing_deg": None}


def test_nested_tables_and_fixed_noise_seed(sweep_file):
    spec = load_sweep_file(sweep_file("""
        runs = 2
        [distributions.plant]
        m = { uniform = [0.5, 1.0] }
        [parameters.plant]
        noise_seed = 4
        encoder_noise = 1.0
        """))
    assert spec.columns == ["plant.m"]                                 # noise_seed fixed: no column
    assert all(run_config(spec, s).parameters["plant"]["noise_seed"] == 4 for s in draw_samples(spec))


def test_scenario_file_as_base(sweep_file, tmp_path):
    (tmp_path / "case.toml").write_text('trajectory = "slow"\nscenario = "II"\n[parameters.plant]\nm = 1.1\n')
    spec = load_sweep_file(sweep_file('scenario_file = "case.toml"\nruns = 1\n', top=""))
    assert spec.base.presets["planner"]["trajectory"] == 0
    assert spec.base.presets["planner"]["swing_control"] is False
    assert spec.base.parameters["plant"]["m"] == 1.1
    assert spec.base.parameters["planner"]["repetitions"] == 1


WIND = '[[schedule]]\ninput = "plant.f_wind_x"\ntimes = [0.0, 1.0]\nvalues = [0.0, 0.1]\n'

BAD = [
    ("runs = 2\nrepetitions = 3\n", "unknown key(s) repetitions"),
    ("runs = 2\n[distributions]\n\"plant.nope\" = { uniform = [0, 1] }\n", "has no parameter 'nope'"),
    ("runs = 2\n[distributions]\n\"crane.m\" = { uniform = [0, 1] }\n", "unknown component 'crane'"),
    ("runs = 2\n[distributions]\n\"plant.x_meas\" = { uniform = [0, 1] }\n", "is not a parameter (causality output)"),
    ("runs = 2\n[distributions]\n\"plant.zz*\" = { uniform = [0, 1] }\n", "matches no parameter"),
    ("runs = 2\n[distributions]\n\"plant.m\" = { lognormal = [0, 1] }\n", "unknown distribution 'lognormal'"),
    ("runs = 2\n[distributions]\n\"plant.m\" = { uniform = [2, 1] }\n", "lo <= hi"),
    ("runs = 2\n[distributions]\n\"plant.B_ex\" = { uniform = [-1, 1] }\n", "outside its valid range"),
    ("runs = 2\n[distributions]\n\"plant.sensor_fault\" = { uniform = [0, 2] }\n", "is Integer: use choice"),
    ("runs = 2\n[distributions]\n\"plant.sensor_fault\" = { choice = [0, 3] }\n", "outside its valid range"),
    ("runs = 2\n[distributions]\n\"planner.l_low\" = { scale = [0.9, 1.1] }\n", "nonzero nominal value"),
    ("runs = 2\n[distributions]\n\"plant.alpha*\" = { scale = [0.5, 1.5] }\n"
     "\"plant.alpha1_x\" = { scale = [0.9, 1.1] }\n", "plant.alpha1_x is drawn twice"),
    ("runs = 2\n[distributions]\n\"plant.noise_seed\" = { choice = [1, 2] }\n", "derived from the seed"),
    ("runs = 2\n[distributions]\nm = { uniform = [0.2, 2] }\n", "must be \"component.parameter\""),
    ("runs = 2\n[gust]\namplitude = 1\nstart = 1\nduration = 1\nwhen = 3\n", "[gust] has unknown key(s) when"),
    ("runs = 2\n[gust]\namplitude = 1\nstart = { uniform = [-1, 1] }\nduration = 1\n", "gust.start must be >= 0"),
    ("runs = 2\n[gust]\namplitude = 1\n", "[gust] needs duration, start"),
    ("runs = 0\n", "runs must be a positive integer"),
    ("seed = 1\n", "runs must be a positive integer"),
    ("runs = 2\nseed = -1\n", "seed must be a non-negative integer"),
    ("runs = 2\n[bounds]\nend_error_mm = 1\nmax_u = 3\n", "[bounds] has unknown key(s) max_u"),
    ("runs = 2\n[parameters.crane]\nm = 1\n", "unknown role 'crane'"),
    ("runs = = 2\n", "is not valid TOML"),
    ("name = \"../up\"\nruns = 2\n", "sweep name '../up' may only use"),
]


@pytest.mark.parametrize("body,expected", BAD, ids=[b[1] for b in BAD])
def test_bad_sweep_files_are_one_line_errors(sweep_file, body, expected):
    with pytest.raises(ConfigError) as err:
        load_sweep_file(sweep_file(body))
    assert expected in str(err.value) and "\n" not in str(err.value)


def test_fmus_table_names_roles(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text('runs = 1\n[fmus]\ncrane = "x.fmu"\n')
    with pytest.raises(ConfigError, match="unknown role 'crane'"):
        load_sweep_file(path)
    path.write_text('runs = 1\n[fmus]\nplant = "missing.fmu"\n')
    with pytest.raises(ConfigError, match="missing.fmu does not exist"):
        load_sweep_file(path)


def test_gust_and_a_base_schedule_on_the_same_input(sweep_file, tmp_path):
    (tmp_path / "windy.toml").write_text(WIND)
    with pytest.raises(ConfigError, match="both drive plant.f_wind_x"):
        load_sweep_file(sweep_file('scenario_file = "windy.toml"\nruns = 1\n'
                                   "[gust]\namplitude = 1\nstart = 1\nduration = 1\n", top=""))


def test_scenario_file_and_trajectory_are_exclusive(sweep_file, tmp_path):
    (tmp_path / "case.toml").write_text('scenario = "II"\n')
    with pytest.raises(ConfigError, match="exclusive"):
        load_sweep_file(sweep_file('scenario_file = "case.toml"\nruns = 1\n'))


def test_a_bad_value_type_is_caught_before_anything_runs(sweep_file):
    # fixed parameters go through the master's checks (types, names) in make_tasks
    with pytest.raises(ConfigError, match="planner.repetitions is Integer"):
        make_tasks(load_sweep_file(sweep_file("runs = 1\n", tables="[parameters.planner]\nrepetitions = 1.5\n")))


def test_cli_reports_a_bad_file_in_one_line(sweep_file, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    path = sweep_file("runs = 2\n[distributions]\n\"plant.mass\" = { uniform = [0.2, 2] }\n")
    assert cli.main(["sweep", "--config", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("crane: error: ") and err.count("\n") == 1
    assert "has no parameter 'mass'" in err
    assert not (tmp_path / "results").exists()                       # nothing written
    assert cli.main(["sweep", "--config", str(path), "--workers", "2", "--scheduler", "tcp://127.0.0.1:1"]) == 2
    assert "with --scheduler" in capsys.readouterr().err
    assert cli.main(["sweep", "--config", str(tmp_path / "missing.toml")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_noise_seed_of_is_31_bits_and_depends_on_seed_and_index():
    seeds = {noise_seed_of(s, i) for s in range(3) for i in range(100)}
    assert len(seeds) == 300 and all(0 <= x < 2 ** 31 for x in seeds)
    assert noise_seed_of(1, 5) == noise_seed_of(1, 5)


def test_bounds_judge_complete_runs_only():
    bounds = {"end_error_mm": 1.0, "u_V": 24.0}
    ok = Row(0, "complete", max_end_of_transition_error_mm=0.07, max_abs_u_V=19.8)
    assert judge(ok, bounds) == (True, "")
    bad = Row(1, "complete", max_end_of_transition_error_mm=1.4, max_abs_u_V=24.0)
    assert judge(bad, bounds) == (False, "end-of-transition error 1.400 mm > 1 mm; max |u| 24.00 V reached the "
                                         "24 V limit")
    none = Row(2, "complete", max_end_of_transition_error_mm=None, max_abs_u_V=3.0)
    assert judge(none, bounds) == (False, "no transition ended")
    assert judge(Row(3, "failed", cause="x"), bounds) == (None, "")


def test_tasks_and_rows_are_typed_and_read_like_the_old_dictionaries(sweep_file):
    spec = load_sweep_file(sweep_file("runs = 1\n"))
    task = make_tasks(spec)[0]
    assert isinstance(task, Task)
    as_dict = {"index": 0, "config": task.config, "parameters": dict(task.parameters), "settling": dict(spec.settling)}
    assert Task.of(as_dict) == task and Task.of(task) is task
    row = crashed_row(as_dict, "worker crashed")
    assert row == Row(0, "crashed", "worker crashed", dict(task.parameters))
    assert row["status"] == "crashed" and row.get("peak_swing_deg") is None and row.get("nope", 1) == 1
    assert list(row.metrics()) == list(METRICS)
    with pytest.raises(KeyError):
        row["nope"]
