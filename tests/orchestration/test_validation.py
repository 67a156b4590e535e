"""Start-up validation of the system: connections by name, units, contract, parameters."""
import pytest

from orchestration.cosim.config import Schedule
from orchestration.cosim.errors import ConfigError
from orchestration.cosim.master import Master
from orchestration.cosim.system import connect, load_component
from orchestration.crane.rules import CRANE_RULES
from orchestration.crane.scenarios import FREE_INPUTS, paper_case
from tests.helpers.fakes import build_fake_plant


def test_reference_system_connects_every_input_once(fmus):
    infos = [load_component(role, path) for role, path in fmus.items()]
    conns = connect(infos, FREE_INPUTS, CRANE_RULES).connections
    targets = [str(c.target) for c in conns]
    assert len(targets) == len(set(targets))
    fed = set(targets) | set(FREE_INPUTS)
    for info in infos:
        for name in info.ports("input"):
            assert f"{info.name}.{name}" in fed
    # the contract, spot-checked
    pairs = {(str(c.source), str(c.target)) for c in conns}
    assert ("plant.theta_x_meas", "controller.theta_x_meas") in pairs
    assert ("controller.u_l", "plant.u_l") in pairs
    assert ("controller.omega_y_est", "planner.omega_y_est") in pairs
    assert ("planner.a_x_cmd", "controller.a_x_cmd") in pairs
    assert len(conns) == 21


def test_plant_lacking_a_contract_output_is_named(fmus, tmp_path):
    fake = build_fake_plant(tmp_path, "nometa", drop={"theta_x_meas"})
    cfg = paper_case(fmus={**fmus, "plant": fake})
    with pytest.raises(ConfigError) as err:
        Master(cfg)
    message = str(err.value)
    assert message == ("plant FMU FakePlantNometa.fmu lacks required output 'theta_x_meas' of the contract "
                       "(role plant)")


def test_plant_lacking_a_contract_input_is_named(fmus, tmp_path):
    fake = build_fake_plant(tmp_path, "nouy", drop={"u_y"})
    with pytest.raises(ConfigError, match=r"lacks required input 'u_y'"):
        Master(paper_case(fmus={**fmus, "plant": fake}))


@pytest.mark.parametrize("params,fragment", [
    ({"plant": {"no_such": 1.0}}, "has no variable 'no_such'"),
    ({"plant": {"x": 1.0}}, "plant.x is a output, not a parameter"),
    ({"planner": {"trajectory": 0.5}}, "planner.trajectory is Integer: it takes an integer, not 0.5"),
    ({"planner": {"trajectory": True}}, "planner.trajectory is Integer: it takes an integer, not True"),
    ({"controller": {"feedforward": 1}}, "controller.feedforward is Boolean: it takes true or false, not 1"),
    ({"crane": {"m": 1.0}}, "unknown component 'crane'"),
])
def test_bad_parameter_overrides_are_refused(fmus, params, fragment):
    cfg = paper_case(fmus=fmus)
    merged = {role: dict(v) for role, v in cfg.parameters.items()}
    for role, values in params.items():
        merged.setdefault(role, {}).update(values)
    cfg.parameters = merged
    with pytest.raises(ConfigError, match=fragment):
        Master(cfg)


def test_schedule_must_target_a_free_real_input(fmus):
    cfg = paper_case(fmus=fmus)
    cfg.schedules = [Schedule("plant.u_x", [0.0], [1.0])]
    with pytest.raises(ConfigError, match="plant.u_x follows the scenario but controller.u_x feeds it"):
        Master(cfg)
    cfg.schedules = [Schedule("plant.no_input", [0.0], [1.0])]
    with pytest.raises(ConfigError, match="does not exist"):
        Master(cfg)
    cfg.schedules = [Schedule("plant.f_wind_x", [1.0, 0.5], [1.0, 0.0])]
    with pytest.raises(ConfigError, match="increasing"):
        Master(cfg)


def test_unknown_coupling_is_refused(fmus):
    cfg = paper_case(fmus=fmus)
    cfg.coupling = "parallel"
    with pytest.raises(ConfigError, match="unknown coupling"):
        Master(cfg)


def test_missing_fmu_file_is_named(fmus, tmp_path):
    with pytest.raises(ConfigError, match="does not exist"):
        Master(paper_case(fmus={**fmus, "controller": tmp_path / "none.fmu"}))


def test_a_description_is_read_once_per_version_of_its_file(tmp_path):
    """A sweep validates the same FMUs every run: the description is cached by path,
    modification time and size, so a rewritten FMU at the same path is read anew."""
    import os

    from tests.helpers.descriptions import description_fmu

    path = description_fmu(tmp_path, "Cached", "controller")
    first, again = load_component("controller", path), load_component("controller", path)
    assert first.model_description is again.model_description
    assert "u_x" in first.ports("output")
    first.ports("output").clear()           # callers get their own dict of ports
    assert "u_x" in first.ports("output")
    stat = path.stat()
    description_fmu(tmp_path, "Cached", "controller", drop={"u_y"})
    os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns + 1_000_000))  # even within one clock tick
    rebuilt = load_component("controller", path)
    assert rebuilt.model_description is not first.model_description
    assert "u_y" not in rebuilt.ports("output") and "u_y" in first.ports("output")
