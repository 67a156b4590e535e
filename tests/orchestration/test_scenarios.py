"""Scenario files (TOML) and the paper's cases."""
import pytest

from orchestration.master import Master
from orchestration.scenarios import PAPER_CASES, load_scenario_file, paper_case
from orchestration.system import ConfigError


def write(tmp_path, text, name="s.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_paper_cases_set_the_switches():
    for scenario, expected in (("I", (False, False)), ("II", (True, False)), ("III", (True, True))):
        cfg = paper_case("slow", scenario)
        assert (cfg.parameters["controller"]["feedforward"], cfg.parameters["planner"]["swing_control"]) == expected
        assert cfg.parameters["planner"]["trajectory"] == 0
    assert set(PAPER_CASES) == {"I", "II", "III"}
    with pytest.raises(ConfigError, match="unknown scenario 'IV'"):
        paper_case("fast", "IV")
    with pytest.raises(ConfigError, match="unknown trajectory"):
        paper_case("medium", "I")


def test_a_full_scenario_file(tmp_path, fmus):
    path = write(tmp_path, f"""
name = "gust"
trajectory = "slow"
scenario = "II"
coupling = "jacobi"
stop_time = 12.0

[fmus]
plant = "{fmus['plant']}"

[parameters.plant]
m = 1.2

[parameters.controller]
m = 0.8

[[schedule]]
input = "plant.f_wind_x"
times = [0.0, 5.0, 5.5]
values = [0.0, 0.7, 0.0]
""")
    name, cfg = load_scenario_file(path)
    assert name == "gust" and cfg.coupling == "jacobi" and cfg.stop_time == 12.0 and cfg.stop_when is None
    assert cfg.parameters["plant"] == {"m": 1.2}
    assert cfg.parameters["controller"] == {"feedforward": True, "m": 0.8}
    assert cfg.parameters["planner"]["trajectory"] == 0
    assert cfg.components["plant"] == fmus["plant"]
    sched = cfg.schedules[0]
    import numpy as np
    assert list(sched.sample(np.array([0.0, 4.99, 5.0, 5.2, 5.5, 9.0]))) == [0.0, 0.0, 0.7, 0.7, 0.0, 0.0]


@pytest.mark.parametrize("text,fragment", [
    ("trajectory = ", "not valid TOML"),
    ("stoptime = 3.0", "unknown key(s) stoptime"),
    ("[fmus]\ncrane = 'x.fmu'", "unknown role 'crane'"),
    ("[parameters.hoist]\nm = 1", "unknown role 'hoist'"),
    ("[[schedule]]\ninput = 'plant.f_wind_x'\ntimes = [0.0]", "missing values"),
    ("[[schedule]]\ninput = 'plant.f_wind_x'\ntimes = [0.0]\nvalues = [1]\nshape = 'ramp'", "unknown key(s) shape"),
    ("[[schedule]]\ninput = 'plant.f_wind_x'\ntimes = ['a']\nvalues = [1]", "must be numbers"),
    ("coupling = 'parallel'", "unknown coupling"),
    ("scenario = 'IV'", "unknown scenario"),
])
def test_bad_scenario_files_are_refused(tmp_path, text, fragment):
    with pytest.raises(ConfigError) as err:
        load_scenario_file(write(tmp_path, text))
    assert fragment in str(err.value)


def test_unknown_parameter_in_a_file_is_refused_at_start_up(tmp_path, fmus):
    path = write(tmp_path, "[parameters.plant]\nmass = 1.0\n")
    _, cfg = load_scenario_file(path)
    cfg.components.update(fmus)
    with pytest.raises(ConfigError, match="has no variable 'mass'"):
        Master(cfg)


def test_missing_file_is_refused(tmp_path):
    with pytest.raises(ConfigError, match="does not exist"):
        load_scenario_file(tmp_path / "none.toml")
