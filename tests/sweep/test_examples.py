"""The shipped sweep files: each runs from the checkout's root with no failed run, the docs show
them as they are, and every path in a sweep or scenario file is relative to that file."""
import csv
import re
import shutil
from pathlib import Path

import pytest

from orchestration.studies.sweep import load_sweep_file, make_tasks
from tests.helpers.cli import crane, error_line
from tests.helpers.repo import ROOT

EXAMPLES = ROOT / "examples" / "sweeps"
SHIPPED = sorted(EXAMPLES.glob("*.toml"))
DOCS = ROOT / "docs" / "sweeps.md"


def test_the_three_kinds_of_study_ship():
    assert {p.stem for p in SHIPPED} >= {"robustness", "parameter_study", "fault_study"}


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_a_shipped_sweep_runs_from_the_root_without_a_failed_run(path, tmp_path):
    # a new draw of 6 runs from the file's seed: the file's own runs are run by the docs' test
    out = tmp_path / "out"
    code, stdout, stderr = crane("sweep", "--config", path.relative_to(ROOT), "--runs", 6, "--workers", 2,
                                 "--out", out, cwd=ROOT, timeout=600)
    assert code == 0, stderr[-2000:]
    with open(out / "runs.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 6
    assert [r["status"] for r in rows] == ["complete"] * 6, [r["cause"] for r in rows]
    assert " 0 failed, 0 crashed" in stdout


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_a_shipped_sweep_is_shown_in_the_docs_as_it_is(path):
    blocks = re.findall(r"^```toml\n(.*?)^```", DOCS.read_text(), re.S | re.M)
    shown = [b for b in blocks if b.startswith(f"# examples/sweeps/{path.name}\n")]
    assert shown == [path.read_text()]


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_a_shipped_sweep_draws_within_its_constraints(path):
    spec = load_sweep_file(path)
    assert len(make_tasks(spec)) == spec.runs         # eq. (43) and the first system are checked here


def test_paths_in_a_sweep_and_its_scenario_file_are_relative_to_each_file(tmp_path, monkeypatch):
    # studies/sweep.toml names ../base/gust.toml, which names ../fmus/<plant>; run from elsewhere
    (tmp_path / "fmus").mkdir()
    plant = shutil.copy(ROOT / "fmus" / "CranePlant.fmu", tmp_path / "fmus" / "MyPlant.fmu")
    for name in ("studies", "base", "elsewhere"):
        (tmp_path / name).mkdir()
    (tmp_path / "base" / "gust.toml").write_text(
        'trajectory = "fast"\nscenario = "III"\n[fmus]\nplant = "../fmus/MyPlant.fmu"\n')
    (tmp_path / "studies" / "sweep.toml").write_text(
        'scenario_file = "../base/gust.toml"\nruns = 2\n[fmus]\ncontroller = "../fmus/MyController.fmu"\n'
        '[distributions]\n"plant.m" = { uniform = [0.5, 1.0] }\n')
    shutil.copy(ROOT / "fmus" / "CraneController.fmu", tmp_path / "fmus" / "MyController.fmu")
    monkeypatch.setenv("CRANE_FMU_DIR", str(ROOT / "fmus"))       # the planner: the project's own
    monkeypatch.chdir(tmp_path / "elsewhere")
    spec = load_sweep_file(Path("../studies/sweep.toml"))
    assert spec.base.components["plant"] == Path(plant).resolve()
    assert spec.base.components["controller"] == (tmp_path / "fmus" / "MyController.fmu").resolve()


def test_runs_must_be_a_positive_number(tmp_path):
    code, _, err = crane("sweep", "--config", SHIPPED[0], "--runs", 0, "--out", tmp_path / "out", cwd=ROOT)
    assert code == 2 and error_line(err) == "--runs must be at least 1; got 0"
    assert not (tmp_path / "out").exists()


def test_a_range_that_breaks_eq43_is_refused_by_the_command_before_any_run(tmp_path):
    path = tmp_path / "wide.toml"
    path.write_text((EXAMPLES / "parameter_study.toml").read_text().replace("[0.12, 0.21]", "[0.15, 0.30]"))
    code, out, err = crane("sweep", "--config", path, "--out", tmp_path / "out", cwd=ROOT)
    assert code == 2 and "breaks eq. (43)" in error_line(err) and "drawn runs would be refused" in err
    assert out == "" and not (tmp_path / "out").exists()
