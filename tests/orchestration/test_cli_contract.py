"""The command line of a swap: stop time, renames, presets, output names, kept results."""
import json

import numpy as np
import pytest

from orchestration.cli import main as cli
from orchestration.crane.scenarios import paper_case
from orchestration.store.folder import read_csv
from tests.helpers.cli import crane, error_line, fmu_args


def config(*argv):
    args = cli.make_parser().parse_args(["run", *map(str, argv)])
    return cli._config_from_args(args)


def test_stop_time_on_the_command_line_ends_the_run_there(fmus, tmp_path):
    code, stdout, stderr = crane("run", "--stop-time", "1.5", "--no-figures", "--out", tmp_path, *fmu_args(fmus))
    assert code == 0, stderr
    results = read_csv(tmp_path / "results.csv")
    assert results.steps == 150 and results.time[-1] == pytest.approx(1.5, abs=1e-12)
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["stop_rule"] == "stop time 1.5 s" and metrics["steps"] == 150


@pytest.mark.parametrize("value,message", [
    ("ten", "argument --stop-time: 'ten' is not a number of seconds"),
    ("inf", "argument --stop-time: 'inf' is not a finite number of seconds"),
    ("1e9", "stop_time = 1e+09 s is outside its valid range [0.01, 1e+06] s (at least one and at most 1e+08 "
            "steps of 0.01 s)"),
])
def test_absurd_stop_times_on_the_command_line_are_refused(fmus, tmp_path, value, message):
    code, _, stderr = crane("run", "--stop-time", value, "--out", tmp_path / "o", *fmu_args(fmus))
    assert code == 2 and error_line(stderr) == message
    assert not (tmp_path / "o").exists()


def test_rename_on_the_command_line_records_the_contract_name(fmus, tmp_path):
    code, _, stderr = crane("run", "--stop-time", "0.5", "--no-figures", "--out", tmp_path,
                            "--rename", "controller.u_ff_x=feedforward_x", *fmu_args(fmus))
    assert code == 0, stderr
    header = (tmp_path / "results.csv").read_text().splitlines()[0].split(",")
    assert "controller.feedforward_x" in header and "controller.u_ff_x" not in header
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["renames"] == {"controller": {"u_ff_x": "feedforward_x"}}


def test_a_rename_that_breaks_the_contract_is_refused(fmus, tmp_path):
    code, _, stderr = crane("run", "--out", tmp_path / "o", "--rename", "controller.u_x=volts_x", *fmu_args(fmus))
    assert code == 2
    assert error_line(stderr) == ("controller FMU CraneController.fmu lacks required output 'u_x' of the contract "
                                  "(role controller); the FMU's u_x is renamed to 'volts_x': drop that rename")


@pytest.mark.parametrize("item,message", [
    ("controller.voltage_x", "--rename 'controller.voltage_x': write ROLE.FMU_NAME=CONTRACT_NAME, e.g. "
                             "controller.voltage_x=u_x"),
    ("crane.voltage_x=u_x", "--rename 'crane.voltage_x=u_x': unknown role 'crane'; roles are planner, controller, "
                            "plant"),
])
def test_malformed_renames_are_refused(tmp_path, item, message):
    code, _, stderr = crane("run", "--out", tmp_path / "o", "--rename", item)
    assert code == 2 and error_line(stderr) == message


def test_set_on_the_command_line_is_an_explicit_parameter(fmus, tmp_path):
    _, cfg = config("--set", "plant.m=1.2", "--set", "controller.feedforward=false")
    assert cfg.parameters == {"plant": {"m": 1.2}, "controller": {"feedforward": False}}
    code, _, stderr = crane("run", "--out", tmp_path / "o", "--set", "plant.mass=1.2", *fmu_args(fmus))
    assert code == 2 and error_line(stderr) == "plant (CranePlant.fmu) has no variable 'mass'"
    code, _, stderr = crane("run", "--out", tmp_path / "o", "--set", 'plant.m="1.2"', *fmu_args(fmus))
    assert code == 2 and error_line(stderr) == "plant.m is Real: it takes a number, not '1.2'"


def test_output_folder_names_say_what_ran(tmp_path):
    assert config()[0] == "fast-III"
    assert config("--coupling", "jacobi")[0] == "fast-III-jacobi"
    assert config("--scenario", "I", "--trajectory", "slow")[0] == "slow-I"
    assert config("--controller", tmp_path / "PD.fmu")[0] == "fast-III-controller-PD"
    assert config("--planner", "ZV.fmu", "--controller", "PD.fmu", "--coupling", "jacobi")[0] == \
        "fast-III-planner-ZV-controller-PD-jacobi"
    assert config("--engine", "libcosim")[0] == "fast-III-libcosim"
    scenario = tmp_path / "gust.toml"
    scenario.write_text('coupling = "jacobi"\n')
    assert config("--config", scenario)[0] == "gust"
    assert config("--config", scenario, "--coupling", "jacobi")[0] == "gust-jacobi"


def test_a_failure_in_post_processing_keeps_the_completed_run(fmus, tmp_path, monkeypatch):
    def broken(self, results):
        raise ValueError("'planner.zone' is not in list")

    monkeypatch.setattr("orchestration.store.recorder.Recorder.metrics", broken)
    cfg = paper_case(fmus=fmus)
    cfg.stop_when, cfg.stop_time = None, 1.0
    with pytest.raises(cli.PostProcessingError) as err:
        cli.run_case("broken", cfg, tmp_path, figures=False, quiet=True)
    assert str(err.value) == (f"post-processing failed (ValueError: 'planner.zone' is not in list); "
                              f"{tmp_path / 'results.csv'} is complete")
    results = read_csv(tmp_path / "results.csv")
    assert results.steps == 100 and np.isfinite(results.data).all()
    assert (tmp_path / "error.txt").read_text() == str(err.value) + "\n"
    assert not (tmp_path / "metrics.json").exists() and not list(tmp_path.glob(".*.tmp"))


def test_the_cli_exits_1_after_a_post_processing_failure(fmus, tmp_path, monkeypatch, capsys):
    monkeypatch.setattr("orchestration.store.recorder.Recorder.metrics", lambda self, results: 1 / 0)
    code = cli.main(["run", "--stop-time", "0.2", "--no-figures", "--out", str(tmp_path), *map(str, fmu_args(fmus))])
    assert code == 1
    assert capsys.readouterr().err.splitlines() == [
        f"crane: error: post-processing failed (ZeroDivisionError: division by zero); "
        f"{tmp_path / 'results.csv'} is complete"]
    assert read_csv(tmp_path / "results.csv").steps == 20
