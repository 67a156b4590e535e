"""``orchestration.crane.overrides`` and ``orchestration.crane.naming``: the ``--set`` and ``--rename``
items, how overrides merge into a configuration, and the names of runs."""
from pathlib import Path

import pytest

from orchestration.cosim.config import SystemConfig
from orchestration.cosim.errors import ConfigError
from orchestration.crane.naming import case_name, run_name
from orchestration.crane.overrides import merged, parse_rename, parse_set, with_parameters, with_renames


def test_set_values_are_toml_values():
    assert parse_set(["plant.m=1.2", "controller.feedforward=false", "planner.trajectory = 0",
                      'plant.name="a b"', "plant.m=2"]) == {
        "plant": {"m": 2, "name": "a b"}, "controller": {"feedforward": False}, "planner": {"trajectory": 0}}


@pytest.mark.parametrize("item,message", [
    ("plant.m", "--set 'plant.m': write ROLE.PARAMETER=VALUE, e.g. plant.m=1.2"),
    ("m=1", "--set 'm=1': write ROLE.PARAMETER=VALUE, e.g. plant.m=1.2"),
    ("crane.m=1", "--set 'crane.m=1': unknown role 'crane'; roles are planner, controller, plant"),
    ("plant.m=one", "--set 'plant.m=one': 'one' is not a value (a number, true/false, or a quoted string)"),
])
def test_malformed_set_items_are_named(item, message):
    with pytest.raises(ConfigError) as err:
        parse_set([item])
    assert str(err.value) == message


def test_renames_and_their_refusals():
    assert parse_rename(["controller.voltage_x=u_x", " controller.voltage_y = u_y "]) == {
        "controller": {"voltage_x": "u_x", "voltage_y": "u_y"}}
    form = "write ROLE.FMU_NAME=CONTRACT_NAME, e.g. controller.voltage_x=u_x"
    for item, message in (("controller.voltage_x=", f"--rename 'controller.voltage_x=': {form}"),
                          ("bogus.x=", f"--rename 'bogus.x=': {form}"),      # the form first, then the role
                          ("bogus.x=u_x", "--rename 'bogus.x=u_x': unknown role 'bogus'; roles are planner, "
                                          "controller, plant")):
        with pytest.raises(ConfigError) as err:
            parse_rename([item])
        assert str(err.value) == message


def test_merged_is_new_and_later_values_win():
    base = {"plant": {"m": 1.0, "l_hook": 0.0}}
    out = merged(base, {"plant": {"m": 2.0}, "planner": {"repetitions": 1}}, {"plant": {"m": 3.0}})
    assert out == {"plant": {"m": 3.0, "l_hook": 0.0}, "planner": {"repetitions": 1}}
    assert base == {"plant": {"m": 1.0, "l_hook": 0.0}}            # the base is not changed
    out["plant"]["m"] = 9.0
    assert base["plant"]["m"] == 1.0


def test_overrides_go_into_the_configuration():
    cfg = SystemConfig(components={"plant": Path("P.fmu")}, parameters={"plant": {"m": 1.0}},
                       renames={"controller": {"a": "u_x"}})
    cfg2 = with_renames(with_parameters(cfg, {"plant": {"l_hook": 0.05}}), {"controller": {"b": "u_y"}})
    assert cfg2.parameters == {"plant": {"m": 1.0, "l_hook": 0.05}}
    assert cfg2.renames == {"controller": {"a": "u_x", "b": "u_y"}}
    assert cfg.parameters == {"plant": {"m": 1.0}} and cfg.renames == {"controller": {"a": "u_x"}}


def test_run_names_say_what_ran():
    assert case_name("fast", "III") == "fast-III"
    assert run_name("fast-III") == "fast-III"
    assert run_name("fast-III", coupling="gauss-seidel", engine="fmpy") == "fast-III"
    assert run_name("fast-III", coupling="jacobi") == "fast-III-jacobi"
    assert run_name("fast-III", {"planner": Path("/x/ZV.fmu"), "controller": "PD.fmu"}, "jacobi", "libcosim") == \
        "fast-III-planner-ZV-controller-PD-jacobi-libcosim"
    # a coupling chosen over a scenario file's own is named, even the default one
    assert run_name("gust", coupling="gauss-seidel", explicit_coupling=True) == "gust-gauss-seidel"
    assert run_name("gust", coupling=None, explicit_coupling=True) == "gust"
