"""A misspelt name is refused with the closest known names; ``crane --version`` says what is installed.

Each kind of name a user types is tried once through the command line, with exit code 2 and
the one error line: scenario-file keys (top level and ``[[schedule]]``), roles (``[fmus]``,
``--set``, ``--allow-unconnected``), variables (``--set`` parameters, ``--rename``), the
benchmark's strategies, and inputs allowed unconnected.
"""
from importlib import metadata

import pytest

from orchestration.cosim.names import close_matches, did_you_mean
from tests.helpers.cli import crane, error_line, fmu_args


def test_the_closest_names_only_when_close():
    assert did_you_mean("paramters", ["parameters", "rename", "fmus"]) == " (did you mean 'parameters'?)"
    assert did_you_mean("X_MEAS", ["x_meas", "x_ref"]) == " (did you mean 'x_meas'?)"   # case is ignored
    assert did_you_mean("wind", ["x_meas", "u_x"]) == ""
    assert close_matches("u_xx", ["u_y", "u_x", "v_x_ref"]) == ["u_x"]          # best first, only the close


def refused(*args, **kwargs) -> str:
    code, _, err = crane(*args, **kwargs)
    assert code == 2, err
    return error_line(err)


@pytest.fixture
def scenario(tmp_path):
    def write(text: str):
        path = tmp_path / "outsider.toml"
        path.write_text(text)
        return path

    return write


def test_a_misspelt_scenario_key(fmus, scenario):
    line = refused("run", "--config", scenario("paramters = 1\n"), *fmu_args(fmus))
    assert line.startswith("outsider.toml: unknown key(s) paramters (did you mean 'parameters'?); known: ")
    line = refused("run", "--config", scenario('[[schedule]]\ninput = "plant.f_wind_x"\ntims = [0.0]\n'
                                               "values = [1.0]\n"), *fmu_args(fmus))
    assert "unknown key(s) tims (did you mean 'times'?)" in line


def test_a_misspelt_role(fmus, scenario):
    line = refused("run", "--config", scenario('[fmus]\ncontoller = "x.fmu"\n'), *fmu_args(fmus))
    assert "names unknown role 'contoller' (did you mean 'controller'?)" in line
    assert "unknown role 'plnt' (did you mean 'plant'?)" in refused("run", "--set", "plnt.m=1.2", *fmu_args(fmus))
    assert "unknown role 'contoller' (did you mean 'controller'?)" in refused(
        "run", "--allow-unconnected", "contoller.xm", *fmu_args(fmus))


def test_a_misspelt_variable(fmus):
    assert refused("run", "--set", "controller.feedfoward=true", *fmu_args(fmus)) == (
        "controller (CraneController.fmu) has no variable 'feedfoward' (did you mean 'feedforward'?)")
    line = refused("run", "--rename", "controller.u_xx=u_x", *fmu_args(fmus))
    assert line.startswith("rename controller.u_xx = 'u_x': controller FMU CraneController.fmu has no variable "
                           "'u_xx' (did you mean 'u_x' or ")
    assert refused("run", "--allow-unconnected", "controller.x_mes", *fmu_args(fmus)) == (
        "allowed unconnected input controller.x_mes does not exist (no such component input) "
        "(did you mean 'controller.x_meas' or 'controller.y_meas'?)")


def test_a_misspelt_strategy(tmp_path):
    line = refused("benchmark", "--strategies", "ZVD-fixd,paper-III", "--no-robustness", "--out", tmp_path / "b")
    assert line.startswith("unknown strategy 'ZVD-fixd' (did you mean 'ZVD-fixed' or 'ZV-fixed'?); strategies are ")
    assert not (tmp_path / "b").exists()


def test_version_is_the_installed_distributions():
    code, out, err = crane("--version")
    assert code == 0, err
    assert out.strip() == f"crane {metadata.version('crane-cosim')} (crane-cosim)"
