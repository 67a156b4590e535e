"""The Python API (``import orchestration``): the documented example runs as written and tells the truth."""
from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

import numpy as np
import pytest

import orchestration as crane
from orchestration.analysis import compute
from orchestration.cosim.errors import ConfigError
from orchestration.cosim.master import Master
from orchestration.crane.scenarios import paper_case
from tests.helpers import cli

DOC = Path(__file__).resolve().parents[2] / "docs" / "api.md"


def _block(heading: str, language: str) -> str:
    text = DOC.read_text()
    section = text[text.index(heading):]
    match = re.search(rf"```{language}\n(.*?)```", section, re.S)
    assert match, f"no {language} block after {heading!r}"
    return match.group(1)


@pytest.fixture
def own_fmus(fmus, monkeypatch):
    """The session's fresh builds are the FMUs the API finds by default."""
    monkeypatch.setenv("CRANE_FMU_DIR", str(Path(fmus["plant"]).parent))
    return fmus


@pytest.fixture
def example(own_fmus):
    """What the worked example of docs/api.md prints, run exactly as written, and its namespace."""
    out = io.StringIO()
    namespace: dict = {}
    with contextlib.redirect_stdout(out):
        exec(compile(_block("## A worked example", "python"), str(DOC), "exec"), namespace)
    return out.getvalue().splitlines(), namespace


def test_the_worked_example_prints_the_runs_own_numbers(example, own_fmus):
    printed, ns = example
    direct = Master(paper_case("fast", "III")).run()
    assert float(printed[0]) == compute(direct)["peak_swing_deg"]
    assert printed[1] == "(5401,) 54.0"
    np.testing.assert_array_equal(ns["theta_x"], direct["plant.theta_x"])
    rows = [line for line in printed if line.startswith("| ")]
    assert [r.split(" | ")[0] for r in rows] == ["| run", "| fast-III", "| m = 1.5 kg"]


def test_the_table_shown_in_the_docs_is_the_one_printed(example):
    printed, _ = example
    shown = [line for line in _block("`compare` prints one row per run", "text").splitlines() if line.startswith("| ")]
    for doc_row, real_row in zip(shown[1:], [line for line in printed if line.startswith("| ")][1:]):
        cells = [c.strip() for c in doc_row.split("|")[1:] if c.strip() and c.strip() != "..."]
        assert [c.strip() for c in real_row.split("|")[1:len(cells) + 1]] == cells


def test_a_parameter_changes_the_run(example):
    _, ns = example
    assert ns["heavy"].config.parameters["plant"]["m"] == 1.5
    assert ns["heavy"].metrics["peak_swing_deg"] != ns["paper"].metrics["peak_swing_deg"]


def test_a_contract_signal_is_its_producers_column(example):
    _, ns = example
    paper = ns["paper"]
    np.testing.assert_array_equal(paper["theta_x"], paper["plant.theta_x"])
    np.testing.assert_array_equal(paper["u_x"], paper["controller.u_x"])
    arrays = paper.arrays()
    assert list(arrays)[0] == "time" and len(arrays) == len(paper.columns) + 1
    with pytest.raises(KeyError, match="'no_such' is not recorded"):
        paper["no_such"]


def test_a_frame_needs_pandas_only_when_asked(example):
    _, ns = example
    pd = pytest.importorskip("pandas")
    frame = ns["paper"].frame()
    assert isinstance(frame, pd.DataFrame) and frame.index.name == "time"


@pytest.mark.parametrize("kwargs, message", [
    ({"fmus": {"crane": "x.fmu"}}, "fmus: no component 'crane'"),
    ({"parameters": {"m": 1.0}}, "parameter 'm': write COMPONENT.NAME"),
    ({"parameters": {"plant.no_such": 1.0}}, "has no variable 'no_such'"),
    ({"trajectory": "medium"}, "unknown trajectory 'medium'"),
])
def test_bad_input_is_refused_with_the_reason(own_fmus, kwargs, message):
    with pytest.raises(ConfigError, match=re.escape(message)):
        crane.run(**kwargs)


def test_a_run_folder_holds_what_the_command_line_writes(own_fmus, tmp_path):
    via_api = crane.run(out=tmp_path / "api", stop_time=2.0)
    code, _, err = cli.crane("run", *cli.fmu_args(own_fmus), "--stop-time", "2", "--no-figures",
                             "--out", tmp_path / "cli")
    assert code == 0, err
    assert (tmp_path / "api" / "results.csv").read_bytes() == (tmp_path / "cli" / "results.csv").read_bytes()
    assert via_api.metrics["simulated_time_s"] == 2.0
