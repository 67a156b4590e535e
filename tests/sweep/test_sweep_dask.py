"""Sweeps on Dask: per-run results independent of the worker count, crashed workers, outputs."""
import contextlib
import csv
import io
import json
import math

import numpy as np
import pytest

from orchestration.studies.sweep import (
    SUMMARISED,
    execute,
    load_sweep_file,
    make_tasks,
    run_fresh,
    run_one,
    run_plain,
    run_sweep,
    worker_session,
)
from tests.sweep.crashing import CrashOn, sigint_disposition
from tests.sweep.helpers import write_sweep

#: faults of every kind; a dwell of 4.005 s is refused by the planner at initialization (not a
#: whole multiple of its sample time: a failed run), and a sensor dropout under a heavy load can
#: make the swing diverge (another)
BODY = """
name = "mc"
runs = {runs}
seed = 11
[distributions]
"plant.m" = {{ uniform = [0.2, 2.0] }}
"plant.alpha*" = {{ scale = [0.5, 1.5] }}
"plant.K_ex" = {{ scale = [0.9, 1.1] }}
"planner.dwell" = {{ choice = [4.0, 4.0, 4.0, 4.005] }}
"plant.encoder_noise" = {{ uniform = [0, 2] }}
"plant.sensor_fault" = {{ choice = [0, 1, 2] }}
"plant.sensor_fault_start" = {{ uniform = [1.0, 3.0] }}
"plant.sensor_fault_end" = {{ uniform = [3.0, 3.5] }}
[gust]
amplitude = {{ uniform = [0.0, 0.2] }}
direction = {{ uniform = [0, 360] }}
start = {{ uniform = [0.5, 2.0] }}
duration = {{ uniform = [0.1, 0.3] }}
"""


def without_timing(rows):
    return [r.without_timing() for r in rows]


def test_same_file_and_seed_same_runs_on_1_and_2_workers_and_in_a_plain_loop(sweep_file):
    spec = load_sweep_file(sweep_file(BODY.format(runs=6)))
    tasks = make_tasks(spec)
    one = execute(tasks, workers=1)
    two = execute(make_tasks(load_sweep_file(spec.path)), workers=2)
    plain = run_plain(tasks, worker=run_fresh)               # new instances for every run
    assert (one.workers, two.workers) == (1, 2)
    assert [r.index for r in one.rows] == list(range(6))
    assert without_timing(one.rows) == without_timing(two.rows) == without_timing(plain)
    statuses = [r.status for r in one.rows]
    assert "complete" in statuses and "crashed" not in statuses
    for row in one.rows:
        if row.parameters["planner.dwell"] == 4.005:
            assert row.status == "failed" and "whole multiple of T_s" in row.cause
        if row.status == "failed":
            assert " failed at t = " in row.cause                      # component, time and message


def test_kept_instances_give_the_rows_of_new_ones(sweep_file):
    """A worker resets its instances between runs: the rows are those of new instances, bit for
    bit, whatever ran before (complete runs, a refusal at initialization, a divergence)."""
    tasks = make_tasks(load_sweep_file(sweep_file(BODY.format(runs=8))))
    session = worker_session()
    opened, reused = session.opened, session.reused
    kept = run_plain(tasks, worker=run_one)
    fresh = run_plain(tasks, worker=run_fresh)
    assert {r.status for r in kept} == {"complete", "failed"}
    assert without_timing(kept) == without_timing(fresh)
    for a, b in zip(kept, fresh):                                    # the floats themselves, not ==
        for m in ("peak_swing_deg", "max_end_of_transition_error_mm", "max_abs_u_V", "residual_swing_deg"):
            x, y = getattr(a, m), getattr(b, m)
            assert (x is None and y is None) or np.float64(x).tobytes() == np.float64(y).tobytes()
    assert session.opened - opened <= 3 and session.reused - reused >= 3 * (len(tasks) - 1)
    # and in reverse order: a run's row does not depend on the run before it
    assert without_timing(run_plain(tasks[::-1]))[::-1] == without_timing(fresh)


@pytest.fixture(scope="module")
def crash_sweep(fmus, tmp_path_factory):
    """One sweep on 2 workers, the command as the CLI runs it; the workers running run 3 die."""
    folder = tmp_path_factory.mktemp("sweep")
    path = write_sweep(folder, fmus, BODY.format(runs=10))
    out = folder / "out"
    stderr, stdout = TtyStream(), io.StringIO()
    with contextlib.redirect_stdout(stdout):
        code = run_sweep(path, workers=2, out=out, worker=CrashOn(frozenset({3})), stream=stderr)
    return code, out, stdout.getvalue(), stderr.getvalue()


class TtyStream(io.StringIO):
    """A stderr that says it is a terminal: the progress bar draws on it."""

    def isatty(self):
        return True


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_a_crashed_worker_is_reported_and_the_rest_finish(crash_sweep):
    code, out, _, stderr = crash_sweep
    assert code == 0, stderr
    assert "run 3: worker crashed: 2 worker processes died running this run" in stderr
    rows = read_csv(out / "runs.csv")
    assert [int(r["index"]) for r in rows] == list(range(10))
    assert rows[3]["status"] == "crashed" and rows[3]["peak_swing_deg"] == ""
    assert all(r["status"] in ("complete", "failed") for i, r in enumerate(rows) if i != 3)
    assert sum(r["status"] == "complete" for r in rows) >= 5
    summary = json.loads((out / "summary.json").read_text())
    assert summary["counts"]["crashed"] == 1 and summary["counts"]["runs"] == 10
    failures = {int(r["index"]): r for r in read_csv(out / "failures.csv")}
    assert failures[3]["status"] == "crashed" and "worker crashed" in failures[3]["cause"]


def test_outputs_are_written(crash_sweep):
    _, out, stdout, stderr = crash_sweep
    names = {p.name for p in out.iterdir()}
    assert {"runs.csv", "failures.csv", "summary.json", "sweep.toml", "hist_metrics.png"} <= names
    assert {f"scatter_{m}.png" for m in SUMMARISED} <= names
    assert not [n for n in names if n.endswith(".tmp")]
    assert not {"runs.partial.csv", "error.txt"} & names
    for png in out.glob("*.png"):
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rows = read_csv(out / "runs.csv")
    header = list(rows[0])
    assert header[:3] == ["index", "status", "plant.m"]
    for column in ("plant.encoder_noise", "gust.amplitude", "plant.noise_seed", "peak_swing_deg",
                   "max_end_of_transition_error_mm", "max_abs_u_V", "settling_time_s", "within_bounds", "cause"):
        assert column in header
    failures = read_csv(out / "failures.csv")
    expected = [r["index"] for r in rows if r["status"] != "complete" or r["within_bounds"] != "True"]
    assert [r["index"] for r in failures] == expected
    for r in failures:
        assert r["cause"] or r["missed"]
        if r["status"] == "failed":
            assert " failed at t = " in r["cause"]
        if r["planner.dwell"] == "4.005" and r["status"] != "crashed":
            assert r["status"] == "failed" and "whole multiple of T_s" in r["cause"]
    assert "runs/s" in stdout and str(out / "runs.csv") in stdout
    assert "sweep mc: 10 runs on a local cluster of 2 worker processes" in stderr
    assert "sweep mc [" in stderr and " of 10 runs" in stderr               # the progress bar


def test_percentiles_equal_numpy_on_runs_csv(crash_sweep):
    _, out, _, _ = crash_sweep
    rows = [r for r in read_csv(out / "runs.csv") if r["status"] == "complete"]
    summary = json.loads((out / "summary.json").read_text())
    for metric in SUMMARISED:
        values = np.array([float(r[metric]) for r in rows if r[metric] != ""])
        got = summary["metrics"][metric]
        assert got["n"] == values.size
        if values.size:
            assert got["p50"] == np.percentile(values, 50)
            assert got["p95"] == np.percentile(values, 95)
            assert got["max"] == values.max()
    complete = len(rows)
    assert summary["counts"]["complete"] == complete
    assert summary["counts"]["within_bounds"] + summary["counts"]["missed_bounds"] == complete
    assert summary["counts"]["not_settled"] == sum(r["settling_time_s"] == "" for r in rows)
    assert all(math.isfinite(float(r["max_abs_u_V"])) for r in rows)


def test_an_existing_cluster_by_its_address_gives_the_same_runs(sweep_file):
    from dask.distributed import LocalCluster  # the sweep extra's: only this test starts a cluster itself

    spec = load_sweep_file(sweep_file(BODY.format(runs=3)))
    tasks = make_tasks(spec)
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster:
        run = execute(tasks, scheduler=cluster.scheduler_address)
        # a cluster that is not ours keeps its own signal handling
        theirs = execute(tasks[:1], scheduler=cluster.scheduler_address, worker=sigint_disposition)
    assert run.scheduler == cluster.scheduler_address and run.workers == 1
    assert without_timing(run.rows) == without_timing(run_plain(tasks, worker=run_fresh))
    assert theirs.rows[0].cause != "ignored"


def test_local_workers_ignore_ctrl_c(sweep_file):
    """Ctrl-C on a terminal reaches the workers too; the driver alone stops the sweep."""
    tasks = make_tasks(load_sweep_file(sweep_file(BODY.format(runs=2))))
    run = execute(tasks, workers=1, worker=sigint_disposition)
    assert [r.cause for r in run.rows] == ["ignored", "ignored"]
