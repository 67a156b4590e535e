"""The crane CLI end to end: files written, one-line errors, no complete-looking partial runs."""
import json

import pytest
from fmpy import read_model_description

from orchestration.store.folder import read_csv
from orchestration.viz import plots
from tests.helpers.cli import crane, fmu_args
from tests.helpers.fakes import build_fake_plant


@pytest.fixture(scope="module")
def fast_run(fmus, tmp_path_factory):
    out = tmp_path_factory.mktemp("run") / "fast-III"
    code, stdout, stderr = crane("run", "--trajectory", "fast", "--scenario", "III", "--out", out, *fmu_args(fmus))
    return code, stdout, stderr, out


def test_run_writes_results_metrics_and_figures(fast_run, fmus):
    code, stdout, stderr, out = fast_run
    assert code == 0, stderr
    header = (out / "results.csv").read_text().splitlines()[0].split(",")
    expected = ["time"]
    for role in ("planner", "controller", "plant"):
        md = read_model_description(str(fmus[role]))
        expected += [f"{role}.{v.name}" for v in md.modelVariables if v.causality == "output"]
    assert sorted(header) == sorted(expected)
    metrics = json.loads((out / "metrics.json").read_text())
    for key in ("peak_swing_deg", "transitions", "rms_tracking_error_mm", "max_abs_u_V",
                "max_swing_observer_error_deg", "replan_count", "wall_time_s", "real_time_factor"):
        assert key in metrics
    assert len(metrics["transitions"]) == 6
    assert {"end_error_mm", "dwell_end_error_mm", "peak_swing_deg"} <= set(metrics["transitions"][0])
    for n in (8, 9, 10, 11, 12, 13):
        assert len(list(out.glob(f"fig{n:02d}_*.png"))) == 1
    assert "peak swing" in stdout and str(out / "results.csv") in stdout


def test_plot_redraws_the_figures(fast_run):
    *_, out = fast_run
    for png in out.glob("fig*.png"):
        png.unlink()
    code, stdout, stderr = crane("plot", out)
    assert code == 0, stderr
    assert sorted(p.name for p in out.glob("fig*.png")) == sorted(plots.FIGURES)


def one_line_error(code, stderr, expected_code):
    assert code == expected_code
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    return lines[0]


def test_unknown_scenario(tmp_path):
    line = one_line_error(*crane("run", "--scenario", "IV", "--out", tmp_path)[::2], 2)
    assert "IV" in line


def test_malformed_toml(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("trajectory = \n")
    line = one_line_error(*crane("run", "--config", path, "--out", tmp_path / "o")[::2], 2)
    assert "bad.toml" in line and "TOML" in line


def test_unknown_parameter(tmp_path, fmus):
    path = tmp_path / "p.toml"
    path.write_text("[parameters.controller]\nk9_x = 1.0\n")
    code, _, stderr = crane("run", "--config", path, "--out", tmp_path / "o", *fmu_args(fmus))
    assert "k9_x" in one_line_error(code, stderr, 2)


def test_fmu_lacking_a_contract_variable(tmp_path, fmus):
    fake = build_fake_plant(tmp_path, "cli", drop={"theta_y_meas"})
    code, _, stderr = crane("run", "--out", tmp_path / "o", *fmu_args({**fmus, "plant": fake}))
    line = one_line_error(code, stderr, 2)
    assert "theta_y_meas" in line and "FakePlantCli.fmu" in line


def test_unit_mismatch(tmp_path, fmus):
    """The one CLI-level check of the unit rule (the rule itself: tests/orchestration/test_contract_rules.py)."""
    fake = build_fake_plant(tmp_path, "clim", units={"u_l": "mV"})
    code, _, stderr = crane("run", "--out", tmp_path / "o", *fmu_args({**fmus, "plant": fake}))
    assert one_line_error(code, stderr, 2) == ("crane: error: unit mismatch: controller.u_l [V] feeds plant.u_l [mV] "
                                               "(CraneController.fmu -> FakePlantClim.fmu)")


def test_component_error_mid_run_names_it_and_keeps_the_earlier_run(tmp_path, fmus):
    out = tmp_path / "o"
    out.mkdir()
    (out / "results.csv").write_text("an earlier, complete run\n")
    (out / "metrics.json").write_text("{}\n")
    path = tmp_path / "gust.toml"
    # a 60 N gust throws the 0.8 kg load over the horizontal: the plant refuses to go on
    path.write_text('[[schedule]]\ninput = "plant.f_wind_x"\ntimes = [0.0, 1.0]\nvalues = [0.0, 60.0]\n')
    code, _, stderr = crane("run", "--config", path, "--out", out, *fmu_args(fmus))
    line = one_line_error(code, stderr, 1)
    assert "plant failed at t = 1." in line and "theta_x" in line and "valid region" in line
    # the failed run never replaces (or deletes) the earlier complete one, and says so
    assert (out / "results.csv").read_text() == "an earlier, complete run\n"
    assert (out / "metrics.json").read_text() == "{}\n"
    assert not list(out.glob("fig*.png")) and not list(out.glob(".*.tmp"))
    assert (out / "error.txt").read_text() == (
        line.removeprefix("crane: error: ") + "\n"
        + "results.csv and the other files beside it are those of the previous complete run\n")
    partial = read_csv(out / "results.partial.csv")
    assert not partial.complete and 1.0 < partial.time[-1] < 1.2

def test_plot_draws_partial_results_beside_a_complete_run(tmp_path, fmus):
    out = tmp_path / "o"
    path = tmp_path / "gust.toml"
    path.write_text('[[schedule]]\ninput = "plant.f_wind_x"\ntimes = [0.0, 1.0]\nvalues = [0.0, 60.0]\n')
    code, _, _ = crane("run", "--config", path, "--out", out, *fmu_args(fmus))
    assert code == 1 and (out / "results.partial.csv").exists()
    code, stdout, stderr = crane("plot", out)
    assert code == 0, stderr
    drawn = sorted(p.name for p in out.glob("partial-fig*.png"))
    assert drawn and all(f"wrote {out / name}" in stdout for name in drawn)
    assert not list(out.glob("fig*.png"))            # never in the place of a complete run's figures
    from orchestration.store.folder import read_csv
    from orchestration.viz import plots

    figure = plots.draw("fig11_swing.png", read_csv(out / "results.partial.csv"), title="(o, partial: 108 steps)")
    assert "partial" in figure.axes[0].get_title() or "partial" in (figure._suptitle.get_text()
                                                                    if figure._suptitle else "")
