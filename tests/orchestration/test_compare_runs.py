"""``crane compare RUN_DIR RUN_DIR ...``: one's own runs overlaid, with a table of their metrics."""
import csv
import json
import math

import pytest

from orchestration.cosim.errors import ConfigError
from orchestration.store import folder as output
from orchestration.studies.compare_runs import OVERLAY, TABLE_CSV, TABLE_MD, compare_runs, default_out
from orchestration.viz.overlay import OVERLAY_PANELS, overlay_signal
from tests.helpers.cli import crane, error_line
from tests.helpers.results import c, full, record, results

METRICS = {"simulated_time_s": 0.3, "peak_swing_deg": 28.6, "max_swing_amplitude_end_constant_deg": 1.5,
           "max_end_of_transition_error_mm": 1.007, "max_tracking_error_moving_mm": {"x": 250.0, "y": 250.0},
           "max_abs_u_V": {"x": 3.0, "y": 7.5, "l": 12.25}}


def run_folder(path, r, metrics=None, partial=False):
    path.mkdir(parents=True)
    name = output.PARTIAL if partial else output.RESULTS
    output.commit_file(output.write_csv(r, path / name), path / name)
    if metrics is not None:
        (path / output.METRICS).write_text(json.dumps(metrics))
    return path


def test_the_overlay_s_signals_on_a_hand_made_record():
    r = full()
    t, err = overlay_signal(r, "error_x")
    # sample 9 (the end of transition 1): the reference of row 10 against the plant of row 9,
    # which is 2^-10 m past it
    assert t[9] == pytest.approx(0.09) and err[9] == -1e3 * 2 ** -10
    t, u = overlay_signal(r, "u_x")
    assert u[3] == 3.0 and t[3] == pytest.approx(0.03)         # row 4 holds sample 3's voltage
    t, swing = overlay_signal(r, "swing_x")
    assert swing[6] == pytest.approx(math.degrees(0.03))
    assert overlay_signal(results(record(), drop=[c("theta_y")]), "swing_y") is None
    assert {key for row in OVERLAY_PANELS for key, _ in row} == {
        "swing_x", "swing_y", "error_x", "error_y", "u_x", "u_y", "error_l", "u_l"}


def test_two_runs_and_a_partial_one_are_compared(tmp_path):
    a = run_folder(tmp_path / "a", full(), METRICS)
    b = run_folder(tmp_path / "b", results(record(), drop=[c("theta_y")]))          # no metrics.json
    p = run_folder(tmp_path / "p", full(), partial=True)
    table, written = compare_runs([a, b, p], out=tmp_path / "out")
    assert [w.name for w in written] == [TABLE_CSV, TABLE_MD, OVERLAY]
    with open(tmp_path / "out" / TABLE_CSV, newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["run"] for r in rows] == ["a", "b", "p"]
    assert rows[0]["results"] == "results.csv" and rows[0]["end_error_mm"] == "1.007"
    assert rows[0]["max_abs_u_l_V"] == "12.25" and rows[0]["max_tracking_y_mm"] == "250"
    assert rows[1]["results"] == "results.csv (no metrics.json)" and rows[1]["peak_swing_deg"] == ""
    assert rows[2]["results"] == "results.partial.csv"
    assert table == (tmp_path / "out" / TABLE_MD).read_text()
    assert "| b | results.csv (no metrics.json) | n/a |" in table
    assert (tmp_path / "out" / OVERLAY).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_progress_is_told_of_each_folder_and_the_figure(tmp_path):
    a, b = run_folder(tmp_path / "a", full()), run_folder(tmp_path / "b", full())
    seen = []
    compare_runs([a, b], out=tmp_path / "out", progress=lambda done, total: seen.append((done, total)))
    assert seen == [(0, 4), (1, 4), (2, 4), (3, 4), (4, 4)]
    seen.clear()
    compare_runs([a, b], out=tmp_path / "out2", figures=False, progress=lambda d, t: seen.append((d, t)))
    assert seen == [(0, 3), (1, 3), (2, 3), (3, 3)]
    assert not (tmp_path / "out2" / OVERLAY).exists()


def test_what_is_refused(tmp_path):
    a, b = run_folder(tmp_path / "a", full()), run_folder(tmp_path / "b", full())
    with pytest.raises(ConfigError, match="two or more run folders"):
        compare_runs([a])
    with pytest.raises(ConfigError, match="named twice"):
        compare_runs([a, tmp_path / "a"], out=tmp_path / "out")
    with pytest.raises(ConfigError, match="is one of the compared runs"):
        compare_runs([a, b], out=b)
    (tmp_path / "empty").mkdir()
    with pytest.raises(ConfigError, match="holds no results.csv"):
        compare_runs([a, tmp_path / "empty"], out=tmp_path / "out")
    with output.RunFolder(b):                       # a run still writing into b
        with pytest.raises(ConfigError, match="in use"):
            compare_runs([a, b], out=tmp_path / "out")
    assert not (tmp_path / "out").exists()
    assert default_out([a, b]).as_posix() == "results/compare-a-vs-b"


def test_the_command_line(tmp_path):
    a = run_folder(tmp_path / "a", full(), METRICS)
    b = run_folder(tmp_path / "b", full(), METRICS)
    code, out, err = crane("compare", a, b, "--out", tmp_path / "out", "--no-figures", cwd=tmp_path)
    assert code == 0, err
    assert out.splitlines()[2].startswith("| a | results.csv | 0.3 | 28.6 |")
    assert f"wrote {tmp_path / 'out' / TABLE_MD}" in out
    code, _, err = crane("compare", a, cwd=tmp_path)
    assert code == 2 and "two or more run folders" in error_line(err)
    code, _, err = crane("compare", a, b, "--coupling", "jacobi", cwd=tmp_path)
    assert code == 2 and "--coupling" in error_line(err)


def test_a_thinned_run_says_so_in_the_overlay_s_legend(tmp_path, monkeypatch):
    from orchestration.viz import overlay

    drawn = []
    monkeypatch.setattr(overlay, "stage_png", lambda fig, path, **kw: drawn.append(fig) or path)
    thinned = full()
    thinned.meta["decimated"] = {"every": 10, "steps": 5400}
    overlay.overlay_figure({"a": full(), "b": thinned}, tmp_path / "overlay.png")
    legend = drawn[0].legends[0]
    assert [t.get_text() for t in legend.get_texts()] == ["a", "b (thinned record: every 10th step)"]
