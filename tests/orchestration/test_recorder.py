"""``orchestration.store.recorder``: the output interval and record patterns (the exact rows and columns
written), their refusals, files left by finish and abandon, the streamed metrics against
``metrics.compute`` (exactly), the decimated copy for the figures, and the memory of a long run.
"""
import filecmp
import json
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from cranefmi import contract
from orchestration.analysis import ExactSum, MetricStream, compute
from orchestration.analysis.facts import wall_time_split
from orchestration.cosim.config import Schedule
from orchestration.cosim.errors import ConfigError, RunInterrupted, SimulationError
from orchestration.cosim.master import Master
from orchestration.cosim.observers import Observer
from orchestration.cosim.timing import Timed, spent
from orchestration.crane.scenarios import paper_case
from orchestration.store import folder as output
from orchestration.store.identity import RunIdentity
from orchestration.store.recorder import MAX_FIGURE_ROWS, Recorder, output_every, parse_record, recorded_columns
from tests.helpers.results import ESTIMATES, TRUE_STATE, ZONES, G, N, c, record, reference, results

ROOT = Path(__file__).resolve().parents[2]
H = 0.01
#: what differs between two runs of the same system: the cost
COST = ("wall_time_s", "startup_s", "us_per_step", "real_time_factor")


def without_cost(m: dict) -> dict:
    return {k: v for k, v in m.items() if k not in COST}


def feed(sink, r, windows):
    """Hand the rows of ``r`` to ``sink`` (an observer's ``rows``, or a Recorder) in windows of the
    sizes ``windows`` (cycled)."""
    take = sink.rows if isinstance(sink, Recorder) else sink
    first, i = 0, 0
    rows = r.data.shape[0]
    while first < rows:
        w = windows[i % len(windows)]
        take(first, r.columns, r.data[first:first + w])
        first += w
        i += 1


def temporaries(folder: Path):
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


# -- the output interval ----------------------------------------------------------------------------
def test_output_interval_in_steps():
    assert output_every(None, H) == 1
    assert output_every(0.01, H) == 1
    assert output_every(0.25, H) == 25
    assert output_every(0.3, H) == 30                      # 0.3 / 0.01 = 29.999999999999996
    assert output_every(2, 0.5) == 4
    assert output_every(np.float64(0.05), H) == 5
    assert output_every(0.01 * (1 + 1e-10), H) == 1        # within 1e-9 relative


@pytest.mark.parametrize("value, text", [
    (0.015, "0.015 s is not"), (0.001, "0.001 s is not"), (0.01 * (1 + 1e-8), "0.01 s is not"),
    (0.0, "0.0 is outside its valid range:"), (-1, "-1 is outside its valid range:"),
    (float("nan"), "nan is outside its valid range:"), (float("inf"), "inf is outside its valid range:"),
    ("1", "'1' is outside its valid range:"), (True, "True is outside its valid range:"),
])
def test_output_interval_refusals_name_the_key_and_its_range(value, text):
    with pytest.raises(ConfigError) as err:
        Recorder("results.csv", H, output_interval=value)
    assert str(err.value) == (f"output_interval = {text} a whole multiple n x 0.01 s of the step size, "
                              "n >= 1 (0.01, 0.02, 0.03, ... s)")


# -- record patterns --------------------------------------------------------------------------------
def test_parse_record():
    assert parse_record("plant.theta_*, planner.zone") == ["plant.theta_*", "planner.zone"]
    assert parse_record("plant.x") == ["plant.x"]
    with pytest.raises(ConfigError) as err:
        parse_record("plant.x,,plant.y")
    assert str(err.value) == ("record = 'plant.x,,plant.y': an empty pattern; give globs over "
                              "<component>.<variable>, separated by commas, e.g. plant.*,controller.u_*")


@pytest.mark.parametrize("record_", [[], [""], [3], 3, ("plant.x", None)])
def test_record_must_be_a_list_of_patterns(record_):
    with pytest.raises(ConfigError) as err:
        Recorder("results.csv", H, record=record_)
    assert str(err.value) == (f"record = {record_!r} must be a non-empty list of patterns over "
                              "<component>.<variable> (globs such as plant.*)")


def test_check_selects_in_the_column_order_and_refuses_what_matches_nothing():
    columns = ["planner.x_ref", "plant.x", "plant.theta_x", "controller.u_x", "plant.theta_y"]
    rec = Recorder("results.csv", H, record=["plant.theta_*", "planner.x_ref", "time"])
    assert rec.check(columns) == ["planner.x_ref", "plant.theta_x", "plant.theta_y"]
    assert Recorder("results.csv", H).check(columns) == columns
    assert Recorder("results.csv", H, record="plant.x").check(columns) == ["plant.x"]
    assert Recorder("results.csv", H, record="controller.*, plant.x").check(columns) == ["plant.x", "controller.u_x"]
    with pytest.raises(ConfigError) as err:
        Recorder("results.csv", H, record=["plant.x", "plant.foo*"]).check(columns)
    assert str(err.value) == ("record pattern 'plant.foo*' matches no recorded column (the columns are "
                              "<component>.<variable> of planner, plant, controller, e.g. planner.x_ref)")
    with pytest.raises(ConfigError) as err:
        Recorder("results.csv", H, record=["Plant.x", "x"]).check(columns)      # case sensitive, whole name
    assert err.value.problems == [
        "record pattern 'Plant.x' matches no recorded column (the columns are <component>.<variable> of "
        "planner, plant, controller, e.g. planner.x_ref)",
        "record pattern 'x' matches no recorded column (the columns are <component>.<variable> of "
        "planner, plant, controller, e.g. planner.x_ref)"]
    assert str(err.value).startswith("2 problems: (1) record pattern 'Plant.x'")


def test_a_pattern_matching_nothing_is_refused_at_the_first_window_too(tmp_path):
    rec = Recorder(tmp_path / "results.csv", H, record=["plant.nothing"])
    r = results(record())
    with pytest.raises(ConfigError):
        rec.rows(0, r.columns, r.data[:5])
    rec.rows(5, r.columns, r.data[5:])                      # ignored once failed
    assert rec.abandon(tmp_path / "results.partial.csv") is None
    assert list(tmp_path.iterdir()) == []


# -- the rows and columns written -------------------------------------------------------------------
@pytest.mark.parametrize("windows", [[31], [1], [4, 3], [7, 2, 11]])
def test_every_nth_row_row_0_and_the_last_row(tmp_path, windows):
    r = results(record())                                # rows 0..30
    rec = Recorder(tmp_path / "results.csv", H, output_interval=0.04, record=["plant.theta_*", "planner.zone"])
    feed(rec, r, windows)
    assert rec.finish() == tmp_path / "results.csv"
    lines = (tmp_path / "results.csv").read_text().splitlines()
    assert lines[0] == "time,plant.theta_x,plant.theta_x_meas,plant.theta_y,plant.theta_y_meas,planner.zone"
    back = np.loadtxt(tmp_path / "results.csv", delimiter=",", skiprows=1)
    rows = [0, 4, 8, 12, 16, 20, 24, 28, 30]             # every 4th step, and the last
    assert back.shape == (len(rows), 6)
    assert np.array_equal(back[:, 0], H * np.array(rows))
    keep = [r.columns.index(name) for name in lines[0].split(",")[1:]]
    assert np.array_equal(back[:, 1:], r.data[rows][:, keep])          # full precision: exact
    assert rec.rows_written == len(rows) and temporaries(tmp_path) == []


def test_the_last_row_is_not_written_twice(tmp_path):
    r = results(record())
    rec = Recorder(tmp_path / "results.csv", H, output_interval=0.05, record=["plant.x"])
    feed(rec, r, [8])
    rec.finish()
    back = np.loadtxt(tmp_path / "results.csv", delimiter=",", skiprows=1)
    assert np.array_equal(back[:, 0], H * np.arange(0, 31, 5))


def test_a_repeated_window_is_taken_from_its_first_new_row(tmp_path):
    r = results(record())
    rec = Recorder(tmp_path / "results.csv", H, record=["plant.x"])
    rec.rows(0, r.columns, r.data[:10])
    rec.rows(5, r.columns, r.data[5:20])                     # rows 5..9 again
    rec.rows(20, r.columns, r.data[20:])
    rec.finish()
    back = np.loadtxt(tmp_path / "results.csv", delimiter=",", skiprows=1)
    assert np.array_equal(back[:, 1], r["plant.x"])
    assert repr(without_cost(rec.metrics(r))) == repr(without_cost(compute(r)))


# -- finish and abandon -----------------------------------------------------------------------------
def test_abandon_renames_what_was_written_with_the_last_row(tmp_path):
    r = results(record())
    rec = Recorder(tmp_path / "results.csv", H, output_interval=0.1, record=["plant.x"])
    rec.rows(0, r.columns, r.data[:14])
    assert temporaries(tmp_path) == [".results.csv.tmp"]
    assert rec.abandon(tmp_path / "results.partial.csv") == tmp_path / "results.partial.csv"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results.partial.csv"]
    back = np.loadtxt(tmp_path / "results.partial.csv", delimiter=",", skiprows=1)
    assert np.array_equal(back[:, 0], H * np.array([0, 10, 13]))


def test_abandon_without_rows_or_without_a_partial_name_leaves_nothing(tmp_path):
    rec = Recorder(tmp_path / "results.csv", H)
    assert rec.abandon(tmp_path / "results.partial.csv") is None
    r = results(record())
    rec = Recorder(tmp_path / "results.csv", H)
    rec.rows(0, r.columns, r.data)
    assert rec.abandon(None) is None
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(ValueError, match="no row was recorded"):
        Recorder(tmp_path / "results.csv", H).finish()
    assert list(tmp_path.iterdir()) == []


def test_a_failing_sink_leaves_no_temporary_file(tmp_path):
    r = results(record())
    rec = Recorder(tmp_path / "results.csv", H)
    rec.rows(0, r.columns, r.data[:10])
    with pytest.raises(ValueError, match="columns changed"):
        rec.rows(10, r.columns[:-1], r.data[10:, :-1])
    with pytest.raises(ValueError, match="failed"):
        rec.finish()
    assert list(tmp_path.iterdir()) == []


def test_finish_to_another_name(tmp_path):
    r = results(record())
    rec = Recorder(tmp_path / "results.csv", H)
    feed(rec, r, [13])
    assert rec.finish(tmp_path / "other.csv") == tmp_path / "other.csv"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["other.csv"]


# -- streamed metrics = batch metrics ---------------------------------------------------------------
DROPS = {"full": [], "no zones": ZONES, "no true state": TRUE_STATE, "no estimates": ESTIMATES,
         "no zones, no v_x_ref": ZONES + [c("v_x_ref")],
         "required only": [k for k in record() if k not in {contract.column(s.name)
                                                            for s in contract.SIGNALS if s.required}]}


@pytest.mark.parametrize("drop", list(DROPS))
@pytest.mark.parametrize("windows", [[1], [2], [3, 5], [31]])
def test_streamed_metrics_equal_compute_on_records_with_missing_columns(tmp_path, drop, windows):
    r = results(record(), drop=DROPS[drop])
    rec = Recorder(tmp_path / "results.csv", H, g=G, output_interval=0.07)
    feed(rec, r, windows)
    rec.finish()
    want, got = compute(r, g=G), rec.metrics(r)
    assert list(got) == list(want)
    assert repr(got) == repr(want)                     # bit for bit: repr of a float round-trips


def test_the_motion_fallback_streams_too():
    v_l = np.zeros(N)
    v_l[[11, 12, 23, 24]] = -0.1
    v_x = reference()["vx"].copy()
    v_x[9:16] = 1e-12
    v_x[28:] = 0.25
    for r in (results(record(v_l=v_l), drop=ZONES), results(record(v_x=v_x), drop=ZONES)):
        for w in (1, 2, 4):
            stream = MetricStream(r.columns, H, G)
            feed(lambda first, _cols, data, stream=stream, r=r:
                 stream.feed(first, data, r.time[first:first + data.shape[0]]), r, [w])
            assert repr(stream.metrics(r)) == repr(compute(r, g=G))


def test_a_transition_number_that_comes_back():
    # transition 1 in samples 0-9 and again 20-29 around transition 2: its peak swing spans 2's rows
    cols = record()
    numbers = np.array([1] * 10 + [2] * 10 + [1] * 10)
    cols[c("transition")] = np.r_[1, numbers]
    cols[c("theta_y")][14] = 0.3                               # a row of transition 2
    r = results(cols)
    want = compute(r, g=G)
    assert [t["transition"] for t in want["transitions"]] == [1, 2]
    assert want["transitions"][0]["peak_swing_deg"] == pytest.approx(np.degrees(0.5))
    assert want["transitions"][1]["peak_swing_deg"] == pytest.approx(np.degrees(0.3))
    cols[c("theta_x")][0] = 0.0                                # now the largest swing is transition 2's
    r = results(cols)
    m = compute(r, g=G)
    assert m["transitions"][0]["peak_swing_deg"] == pytest.approx(np.degrees(0.3))   # rows 0..30
    for w in (1, 3, 7):
        stream = MetricStream(r.columns, H, G)
        feed(lambda first, _cols, data, stream=stream, r=r:
             stream.feed(first, data, r.time[first:first + data.shape[0]]), r, [w])
        assert repr(stream.metrics(r)) == repr(m)


def test_the_exact_sum_does_not_depend_on_the_grouping():
    rng = np.random.default_rng(3)
    values = rng.normal(0, 1, 10_000) * 10.0 ** rng.integers(-300, 300, 10_000)
    whole = ExactSum()
    whole.add(values)
    parts = ExactSum()
    for chunk in np.array_split(values[::-1], 37):
        parts.add(chunk)
    assert whole.total == parts.total
    from fractions import Fraction
    assert whole.mean(values.size) == float(sum(Fraction(v) for v in values.tolist()) / values.size)
    special = ExactSum()
    special.add([1.0, np.inf])
    assert special.mean(2) == np.inf
    special.add([-np.inf])
    assert np.isnan(special.mean(3))


@pytest.fixture(scope="module")
def paper_runs(fmus):
    """fast III and slow I, in memory."""
    return {case: Master(paper_case(*case, fmus=fmus)).run() for case in (("fast", "III"), ("slow", "I"))}


@pytest.mark.parametrize("case", [("fast", "III"), ("slow", "I")])
def test_streamed_metrics_equal_compute_on_paper_cases(fmus, paper_runs, tmp_path, case):
    full = paper_runs[case]
    cfg = paper_case(*case, fmus=fmus)
    master = Master(cfg)
    rec = Recorder(tmp_path / "results.csv", cfg.step_size, output_interval=0.5, record=["plant.*"], window=1000)
    assert set(rec.check(recorded_columns(master))) == {k for k in full.columns if k.startswith("plant.")}
    streamed = master.run([rec])
    rec.finish()
    want, got = without_cost(compute(full)), without_cost(rec.metrics(streamed))
    assert want["omitted"] == [] and len(want["transitions"]) == 6
    assert list(got) == list(want) and repr(got) == repr(want)
    back = output.read_csv(tmp_path / "results.csv")
    assert back.columns == [k for k in full.columns if k.startswith("plant.")]
    assert np.array_equal(back.time, full.time[::50])
    assert np.array_equal(back.data, full.data[::50][:, [full.columns.index(k) for k in back.columns]])


def test_streamed_metrics_from_the_motion_on_a_paper_case(paper_runs, tmp_path):
    full = paper_runs[("fast", "III")]
    keep = [i for i, k in enumerate(full.columns) if k not in ZONES]
    no_zones = replace(full, columns=[full.columns[i] for i in keep], data=full.data[:, keep])
    rec = Recorder(tmp_path / "results.csv", H, output_interval=1.0)
    feed(rec, no_zones, [4096, 1, 333])
    rec.finish()
    assert repr(rec.metrics(no_zones)) == repr(compute(no_zones))
    assert rec.metrics(no_zones)["omitted"][0] == {"metric": "transitions", "missing": list(ZONES),
                                                   "replaced_by": "transitions_from_motion"}


def test_every_row_every_column_is_the_csv_of_the_whole_run(fmus, paper_runs, tmp_path):
    full = paper_runs[("fast", "III")]
    master = Master(paper_case("fast", "III", fmus=fmus))
    assert sorted(recorded_columns(master)) == sorted(full.columns)
    rec = Recorder(tmp_path / "results.csv", H)
    master.run([rec])
    rec.finish()
    os_tmp = output.write_csv(full, tmp_path / "whole.csv")
    assert filecmp.cmp(tmp_path / "results.csv", os_tmp, shallow=False)


# -- a failed or interrupted run --------------------------------------------------------------------
def test_a_failed_run_leaves_the_partial_csv_up_to_the_failure(fmus, tmp_path):
    cfg = paper_case("fast", "III", fmus=fmus)
    cfg.schedules = [Schedule("plant.f_wind_x", [0.0, 0.5], [0.0, 60.0])]
    rec = Recorder(tmp_path / "results.csv", cfg.step_size, output_interval=0.25, record=["plant.theta_x"],
                   window=64)
    with pytest.raises(SimulationError) as err:
        Master(cfg).run([rec])
    steps = err.value.results.steps
    assert rec.abandon(tmp_path / "results.partial.csv") == tmp_path / "results.partial.csv"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results.partial.csv"]
    back = output.read_csv(tmp_path / "results.partial.csv")
    assert back.time[-1] == steps * cfg.step_size and np.all(np.abs(back.data[:, 0]) < np.pi / 2)
    assert np.array_equal(back.time[:-1], cfg.step_size * (25 * np.arange(back.time.size - 1)))


def test_an_interrupted_run_leaves_the_partial_csv(fmus, tmp_path):
    class Progress(Observer):
        def stepped(self, k, t):
            if t >= 3.0:
                raise KeyboardInterrupt

    rec = Recorder(tmp_path / "results.csv", H, window=128)
    with pytest.raises(RunInterrupted):
        Master(paper_case("fast", "III", fmus=fmus)).run([Progress(), rec])
    rec.abandon(tmp_path / "results.partial.csv")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results.partial.csv"]
    assert output.read_csv(tmp_path / "results.partial.csv").time[-1] == pytest.approx(3.0)


# -- the copy for the figures -----------------------------------------------------------------------
def test_figure_results(paper_runs, tmp_path):
    full = paper_runs[("fast", "III")]
    rec = Recorder(tmp_path / "results.csv", H, output_interval=54.0, max_figure_rows=1000)
    feed(rec, full, [4096])
    rec.finish()
    fig = rec.figure_results(full)
    k = fig.meta["decimated"]["every"]
    m = fig.meta["decimated"]["changing_every"]                 # 1000 rows: the moves are thinned too
    assert fig.meta["decimated"] == {"every": k, "steps": 5400, "extremes": True, "changing_every": m}
    assert 1 < m <= k
    assert fig.meta["step_size"] == pytest.approx(k * H) and fig.data.shape[0] <= 1000
    rows = np.rint(fig.time / H).astype(int)                   # whole rows: the grid's and the extremes'
    assert fig.columns == full.columns and np.array_equal(fig.data, full.data[rows])
    assert set(range(0, 5401, k)) <= set(rows) and rows[-1] == 5400 and fig.steps == 5400 and fig.complete
    whole = Recorder(tmp_path / "b.csv", H)
    feed(whole, full, [4096])
    fig = whole.figure_results(full)
    assert "decimated" not in fig.meta and fig.meta["step_size"] == H
    assert np.array_equal(fig.data, full.data) and np.array_equal(fig.time, full.time)
    whole.abandon(None)
    no_copy = Recorder(tmp_path / "c.csv", H, figures=False)
    feed(no_copy, full, [4096])
    with pytest.raises(ValueError):
        no_copy.figure_results(full)
    no_copy.abandon(None)


# -- memory ---------------------------------------------------------------------------------------------
def test_a_long_run_keeps_its_memory(fmus, tmp_path):
    """2 x 10^5 steps (with a CSV row every 10 steps) within 100 MB of a 5400-step run."""
    bench = ROOT / "bench" / "bench_long_run.py"
    paths = json.dumps({k: str(v) for k, v in fmus.items()})

    def start(steps):
        return subprocess.Popen([sys.executable, str(bench), "child", "--steps", str(steps), "--out",
                                 str(tmp_path / str(steps)), "--fmus", paths, "--output-interval", "0.1"],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)

    runs = {steps: start(steps) for steps in (5400, 200_000)}
    done = {}
    for steps, proc in runs.items():
        out, err = proc.communicate(timeout=600)
        assert proc.returncode == 0, err
        done[steps] = json.loads(out.strip().splitlines()[-1])
    base, long = done[5400], done[200_000]
    assert long["steps"] == 200_000 and long["csv_rows"] == 20_001 and base["csv_rows"] == 541
    every = long["decimated"]["every"]
    assert long["figure_rows"] <= MAX_FIGURE_ROWS and every & (every - 1) == 0 and every > 1
    # the planner repeats its moves: the run changes throughout, its copy is that of blocks alone
    assert long["decimated"] == {"every": every, "steps": 200_000, "extremes": True, "changing_every": every}
    assert long["peak_rss_mb"] - base["peak_rss_mb"] <= 100, (base, long)


# -- the time column --------------------------------------------------------------------------------
@pytest.mark.parametrize("h,t0,expected", [
    (0.1, 0.0, ["0.0", "0.1", "0.2", "0.3", "0.4"]),                 # 3 * 0.1 = 0.30000000000000004
    (0.25, 0.5, ["0.5", "0.75", "1.0", "1.25", "1.5"]),
    (0.01, 0.005, ["0.005", "0.015", "0.025", "0.035", "0.045"]),   # t_0 has more decimal places than h
])
def test_the_time_is_written_as_its_grid_point(tmp_path, h, t0, expected):
    data = np.column_stack([np.arange(5) * 0.1, np.full(5, 1 / 3)])
    rec = Recorder(tmp_path / "results.csv", h, start_time=t0)
    rec.rows(0, ["a.x", "a.third"], data)
    rec.finish()
    lines = (tmp_path / "results.csv").read_text().splitlines()[1:]
    assert [line.split(",")[0] for line in lines] == expected
    assert lines[3].split(",")[1:] == ["0.30000000000000004", "0.33333333333333331"]   # values: every digit


def test_a_step_without_a_short_decimal_form_keeps_every_digit(tmp_path):
    h = 1 / 3
    rec = Recorder(tmp_path / "results.csv", h)
    rec.rows(0, ["a.x"], np.zeros((4, 1)))
    rec.finish()
    times = [float(line.split(",")[0]) for line in (tmp_path / "results.csv").read_text().splitlines()[1:]]
    assert times == [round(k * h, 16) for k in range(4)] and times[3] == pytest.approx(1.0, abs=1e-15)


def test_write_csv_and_the_recorder_write_the_same_time(tmp_path):
    r = results(record())
    rec = Recorder(tmp_path / "results.csv", H, record=["plant.x"])
    feed(rec, r, [7])
    rec.finish()
    whole = output.write_csv(r, tmp_path / "whole.csv")
    first = [line.split(",")[0] for line in (tmp_path / "results.csv").read_text().splitlines()]
    assert first == [line.split(",")[0] for line in whole.read_text().splitlines()]
    assert first[1:4] == ["0.0", "0.01", "0.02"]


# -- each observer timed apart ----------------------------------------------------------------------
class Sleeper(Observer):
    """A per-step observer that takes a known time at every step."""

    per_step = True

    def __init__(self, seconds):
        self.seconds, self.calls = seconds, 0

    def before_step(self, k):
        self.calls += 1
        time.sleep(self.seconds)


def test_each_observer_is_timed_apart_and_runs_as_without_the_wrapper(fmus, tmp_path):
    cfg = replace(paper_case("fast", "III", fmus=fmus), stop_time=0.5, stop_when=None)
    plain = Recorder(tmp_path / "plain.csv", H)
    Master(cfg).run([plain])
    plain.finish()
    rec, sleeper = Recorder(tmp_path / "timed.csv", H), Sleeper(0.002)
    observers = [Timed(rec, "recording"), Timed(sleeper, "pacing"), Timed(Sleeper(0.0), "pacing")]
    assert [o.records for o in observers] == [True, False, False] and observers[1].per_step
    results = Master(cfg).run(observers)
    rec.finish()
    assert filecmp.cmp(tmp_path / "plain.csv", tmp_path / "timed.csv", shallow=False)
    took = spent(observers)
    assert set(took) == {"recording", "pacing"} and sleeper.calls == 50
    assert 50 * 0.002 <= took["pacing"] < results.wall_time and 0 < took["recording"] < results.wall_time
    results.meta["observers_s"] = took
    split = wall_time_split(results)
    assert split["stepping"] == pytest.approx(results.wall_time - results.meta["startup_s"] - sum(took.values()))
    assert rec.metrics(results)["us_per_step"] == pytest.approx(1e6 * split["stepping"] / 50)


# -- the configuration a folder holds -----------------------------------------------------------------
def test_the_identity_tells_configurations_apart_and_names_what_differs(fmus, tmp_path):
    cfg = paper_case("fast", "III", fmus=fmus)
    one, again = RunIdentity.of(cfg), RunIdentity.of(paper_case("fast", "III", fmus=fmus), command="crane run")
    assert one.config_hash == again.config_hash and one == again
    heavier = RunIdentity.of(replace(cfg, parameters={"plant": {"m": 1.0}}, stop_time=3.0))
    assert heavier.config_hash != one.config_hash
    assert heavier.differences(one) == ["parameters", "stop_time"]
    assert RunIdentity.of(cfg, engine="libcosim").differences(one) == ["engine"]
    assert RunIdentity.of(cfg, realtime={"factor": 1.0, "strict": False}).differences(one) == ["realtime"]
    assert RunIdentity.from_record(json.loads(json.dumps(again.record()))) == again
    assert RunIdentity.from_record({"config_hash": "x"}) is None


def test_a_temporary_folder_counts_by_its_name_in_roots(fmus, tmp_path):
    def extracted(folder):
        return replace(paper_case("fast", "III", fmus=fmus),
                       components={"plant": folder / "resources" / "plant.fmu"})

    a, b = tmp_path / "crane_ssp_a", tmp_path / "crane_ssp_b"
    same = [RunIdentity.of(extracted(f), roots={f: "ssp-1234"}) for f in (a, b)]
    assert same[0].config_hash == same[1].config_hash
    assert same[0].config["system"]["components"] == {"plant": "ssp-1234/resources/plant.fmu"}
    assert RunIdentity.of(extracted(a)).config_hash != RunIdentity.of(extracted(b)).config_hash
