"""The crane CLI end to end: files written, one-line errors, no complete-looking partial runs."""
import json
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
from fmpy import read_model_description

from orchestration.crane.naming import options_suffix, short_hash
from orchestration.store.folder import read_csv
from orchestration.viz import plots
from tests.helpers.cli import crane, fmu_args
from tests.helpers.fakes import build_fake_plant
from tests.helpers.repo import ROOT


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


# -- the run folder's commands in docs/cli.md, as written ------------------------------------------
def run_folder_section() -> str:
    text = (ROOT / "docs" / "cli.md").read_text()
    return text.split("\n## The run folder\n", 1)[1].split("\n## ", 1)[0]


def run_folder_commands() -> list[tuple[list[str], str]]:
    """(arguments after ``.venv/bin/crane``, comment) of every command in the first code block of
    docs/cli.md's run folder section."""
    block = run_folder_section().split("```\n", 2)[1]
    commands = []
    for line in block.splitlines():
        command, _, comment = line.partition("  # ")
        words = shlex.split(command)
        assert words[0] == ".venv/bin/crane", line
        commands.append((words[1:], comment.strip()))
    return commands


def snapshot(folder: Path) -> dict:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file() and p.name != ".crane.lock"}


def crane_in(folder: Path, fmus: dict, args: list[str]) -> subprocess.CompletedProcess:
    """``crane ARGS`` in ``folder``, the project's FMUs from $CRANE_FMU_DIR."""
    env = {**os.environ, "CRANE_FMU_DIR": str(fmus["plant"].parent)}
    return subprocess.run([sys.executable, "-m", "orchestration.cli", *args], cwd=folder, env=env,
                          capture_output=True, text=True, timeout=600)


@pytest.mark.slow
def test_the_run_folder_commands_of_the_docs_do_what_they_say(fmus, tmp_path):
    """Each command runs as written (in a fresh folder) and writes the folder its comment names
    (``-> results/x``); the one with ``--overwrite``, run without it first, is refused with the
    error line the section shows, and changes nothing."""
    commands = run_folder_commands()
    refusal = run_folder_section().split("```text\n", 1)[1].split("\n```", 1)[0]
    assert len(commands) >= 4 and any("--overwrite" in args for args, _ in commands)
    for args, comment in commands:
        assert comment.startswith("-> "), comment
        folder = tmp_path / comment[3:].split(",")[0]
        if "--overwrite" in args:
            before = snapshot(folder)
            refused = crane_in(tmp_path, fmus, [a for a in args if a != "--overwrite"])
            assert refused.returncode == 2 and refused.stderr.strip() == refusal, refused.stderr
            assert snapshot(folder) == before
        proc = crane_in(tmp_path, fmus, args)
        assert proc.returncode == 0, (args, proc.stderr)
        metrics = json.loads((folder / "metrics.json").read_text())
        assert metrics["command"] == shlex.join(["crane", *args])
        assert read_csv(folder / "results.csv").time[-1] == float(args[args.index("--stop-time") + 1])
    assert sorted(p.name for p in (tmp_path / "results").iterdir()) == sorted(
        {c[3:].split(",")[0].split("/")[1] for _, c in commands})


def test_the_default_folder_names_every_option_that_changes_the_run(fmus, tmp_path):
    args = ["run", "--stop-time", "1.5", "--set", "plant.m=1.0", "--realtime", "2", "--no-figures"]
    proc = crane_in(tmp_path, fmus, args)
    assert proc.returncode == 0, proc.stderr
    name = f"fast-III-t1.5-set{short_hash(['plant.m=1.0'])}-rt2-nofig"
    assert [p.name for p in (tmp_path / "results").iterdir()] == [name]
    metrics = json.loads((tmp_path / "results" / name / "metrics.json").read_text())
    assert metrics["name"] == name
    times = metrics["time_s"]
    assert set(times) == {"startup", "stepping", "recording", "pacing", "display"}
    # paced at 2x, 1.5 s take 0.75 s of wall time, most of it waiting: the pacing, not the stepping
    assert times["pacing"] > 0.3 and times["stepping"] < 0.75 and metrics["us_per_step"] == pytest.approx(1e6 * times["stepping"] / 150)
    assert sum(times.values()) == pytest.approx(metrics["wall_time_s"], rel=1e-9)


def test_the_csv_time_is_the_grid_point(fast_run):
    *_, out = fast_run
    lines = (out / "results.csv").read_text().splitlines()
    times = [line.split(",", 1)[0] for line in lines[1:]]
    assert times[:4] == ["0.0", "0.01", "0.02", "0.03"] and times[10] == "0.1"
    assert all(t == repr(round(k * 0.01, 2)) for k, t in enumerate(times))
    assert "0.050000000000000003" in lines[1]            # the values keep every digit


@pytest.mark.parametrize("options,suffix", [
    ({}, ""),
    ({"stop_time": 3600.0, "output_interval": 0.1, "record": ["plant.*", "controller.u_*"]},
     f"-t3600-dt0.1-rec{short_hash(['plant.*', 'controller.u_*'])}"),
    ({"stop_time": 2.5, "figures": False}, "-t2.5-nofig"),
    ({"stop_time": 1e22}, "-t1e22"),                                  # no "+" in a folder name
    ({"realtime": 1.0}, "-rt1"),
    ({"realtime": 0.5, "strict": True}, "-rt0.5strict"),
    ({"ssp": b"an archive"}, f"-ssp{short_hash(b'an archive')}"),
])
def test_the_options_suffix(options, suffix):
    assert options_suffix(**options) == suffix


def test_the_order_of_the_sets_does_not_count_their_values_do():
    one = options_suffix(parameters=["plant.m=1.2", "plant.l0=0.5"])
    assert one == options_suffix(parameters=["plant.l0=0.5", "plant.m=1.2"]) != options_suffix(parameters=["plant.m=1.3"])
    assert re.fullmatch(r"-set[0-9a-f]{4}", one)


def test_the_readme_names_the_folder_a_run_with_an_option_writes(fmus, tmp_path):
    found = re.search(r"\(`crane (run [^`]+)` writes\s+`(results/[^`]+)/`\)", (ROOT / "README.md").read_text())
    assert found, "the README's example of a run folder's name"
    proc = crane_in(tmp_path, fmus, shlex.split(found[1]))
    assert proc.returncode == 0, proc.stderr
    assert [p.relative_to(tmp_path).as_posix() for p in (tmp_path / "results").iterdir()] == [found[2]]
    assert (tmp_path / found[2] / "results.csv").exists() and list((tmp_path / found[2]).glob("fig*.png"))
