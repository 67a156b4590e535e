"""Scenario files (TOML) and the paper's cases."""
import numpy as np
import pytest

from orchestration.cosim.errors import ConfigError
from orchestration.cosim.master import Master
from orchestration.crane.scenarios import PAPER_CASES, load_scenario_file, paper_case


def write(tmp_path, text, name="s.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_paper_cases_set_the_switches():
    for scenario, expected in (("I", (False, False)), ("II", (True, False)), ("III", (True, True))):
        cfg = paper_case("slow", scenario)
        assert (cfg.presets["controller"]["feedforward"], cfg.presets["planner"]["swing_control"]) == expected
        assert cfg.presets["planner"]["trajectory"] == 0
        assert cfg.parameters == {}          # the paper's switches are presets, never forced on an FMU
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
    assert cfg.parameters == {"plant": {"m": 1.2}, "controller": {"m": 0.8}}
    assert cfg.presets == {"controller": {"feedforward": True},
                           "planner": {"swing_control": False, "trajectory": 0}}
    assert cfg.components["plant"] == fmus["plant"]
    sched = cfg.schedules[0]
    assert list(sched.sample(np.array([0.0, 4.99, 5.0, 5.2, 5.5, 9.0]))) == [0.0, 0.0, 0.7, 0.7, 0.0, 0.0]


@pytest.mark.parametrize("text,fragment", [
    ("trajectory = ", "not valid TOML"),
    ("stoptime = 3.0", "unknown key(s) stoptime"),
    ("[fmus]\ncrane = 'x.fmu'", "unknown role 'crane'"),
    ("[parameters.hoist]\nm = 1", "unknown role 'hoist'"),
    ("[[schedule]]\ninput = 'plant.f_wind_x'\ntimes = [0.0]", "missing values"),
    ("[[schedule]]\ninput = 'plant.f_wind_x'\ntimes = [0.0]\nvalues = [1]\nshape = 'ramp'", "unknown key(s) shape"),
    ("[[schedule]]\ninput = 'plant.f_wind_x'\ntimes = ['a']\nvalues = [1]", "lists of numbers"),
    ("[[schedule]]\ninput = 'plant.f_wind_x'\ntimes = [true]\nvalues = [1]", "lists of numbers"),
    ("stop_time = '10'", "s.toml: stop_time must be a number of seconds, got '10'"),
    ("stop_time = true", "s.toml: stop_time must be a number of seconds, got True"),
    ("[rename.controller]\nvoltage_x = 1", "[rename.controller] voltage_x must map to a contract name string"),
    ("[rename.crane]\nx = 'y'", "[rename.crane] names unknown role 'crane'"),
    ("trajectory = 1", "s.toml: trajectory must be a string, got 1"),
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


def test_every_problem_of_a_file_is_listed_at_once(tmp_path):
    path = write(tmp_path, "stop_time = 'ten'\n[fmus]\ncrane = 'x.fmu'\n[parameters.hoist]\nm = 1\n")
    with pytest.raises(ConfigError) as err:
        load_scenario_file(path)
    assert err.value.problems == ["s.toml: stop_time must be a number of seconds, got 'ten'",
                                  "s.toml: [fmus] names unknown role 'crane'; roles are planner, controller, plant",
                                  "s.toml: [parameters.hoist] names unknown role 'hoist'; roles are planner, "
                                  "controller, plant"]


def test_rename_tables_reach_the_configuration(tmp_path):
    path = write(tmp_path, '[rename.controller]\nvoltage_x = "u_x"\nvoltage_y = "u_y"\n')
    _, cfg = load_scenario_file(path)
    assert cfg.renames == {"controller": {"voltage_x": "u_x", "voltage_y": "u_y"}}


@pytest.mark.parametrize("value,message", [
    ('"1.2"', "plant.m is Real: it takes a number, not '1.2'"),
    ("true", "plant.m is Real: it takes a number, not True"),
])
def test_wrongly_typed_parameters_are_refused_at_start_up(tmp_path, fmus, value, message):
    _, cfg = load_scenario_file(write(tmp_path, f"[parameters.plant]\nm = {value}\n"))
    cfg.components.update(fmus)
    with pytest.raises(ConfigError) as err:
        Master(cfg)
    assert err.value.problems == [message]
