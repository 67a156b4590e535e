"""Sweeps on Dask: per-run results independent of the worker count, crashed workers, outputs."""
import csv
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from orchestration.build import ROOT
from orchestration.sweep import (SUMMARISED, TEST_CRASH_ENV, TIMING_COLUMNS, execute, load_sweep_file,
                                 make_tasks, run_plain)
from tests.sweep.helpers import write_sweep

#: faults of every kind; l_low = 0.30 m breaks eq. 43 at initialization (a failed run), and a
#: sensor dropout under a heavy load can make the swing diverge (another)
BODY = """
name = "mc"
runs = {runs}
seed = 11
[distributions]
"plant.m" = {{ uniform = [0.2, 2.0] }}
"plant.alpha*" = {{ scale = [0.5, 1.5] }}
"plant.K_ex" = {{ scale = [0.9, 1.1] }}
"planner.l_low" = {{ choice = [0.20, 0.20, 0.20, 0.30] }}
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
    return [{k: v for k, v in r.items() if k not in TIMING_COLUMNS} for r in rows]


def test_same_file_and_seed_same_runs_on_1_and_2_workers_and_in_a_plain_loop(sweep_file):
    spec = load_sweep_file(sweep_file(BODY.format(runs=6)))
    tasks = make_tasks(spec)
    one = execute(tasks, workers=1)
    two = execute(make_tasks(load_sweep_file(spec.path)), workers=2)
    plain = run_plain(tasks)
    assert (one.workers, two.workers) == (1, 2)
    assert [r["index"] for r in one.rows] == list(range(6))
    assert without_timing(one.rows) == without_timing(two.rows) == without_timing(plain)
    statuses = [r["status"] for r in one.rows]
    assert "complete" in statuses and "crashed" not in statuses
    for row in one.rows:
        if row["parameters"]["planner.l_low"] == 0.30:
            assert row["status"] == "failed" and "eq. 43" in row["cause"]
        if row["status"] == "failed":
            assert " failed at t = " in row["cause"]                   # component, time and message


@pytest.fixture(scope="module")
def cli_sweep(fmus, tmp_path_factory):
    """One ``crane sweep`` process on 2 workers; the workers running run 3 die (the test hook)."""
    folder = tmp_path_factory.mktemp("sweep")
    path = write_sweep(folder, fmus, BODY.format(runs=10))
    out = folder / "out"
    env = dict(os.environ, **{TEST_CRASH_ENV: "3"})
    proc = subprocess.run([sys.executable, "-m", "orchestration.cli", "sweep", "--config", str(path),
                           "--workers", "2", "--out", str(out)], cwd=ROOT, env=env, capture_output=True,
                          text=True, timeout=600)
    return proc, out


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_a_crashed_worker_is_reported_and_the_rest_finish(cli_sweep):
    proc, out = cli_sweep
    assert proc.returncode == 0, proc.stderr
    assert "run 3: worker crashed: 2 worker processes died running this run" in proc.stderr
    rows = read_csv(out / "runs.csv")
    assert [int(r["index"]) for r in rows] == list(range(10))
    assert rows[3]["status"] == "crashed" and rows[3]["peak_swing_deg"] == ""
    assert all(r["status"] in ("complete", "failed") for i, r in enumerate(rows) if i != 3)
    assert sum(r["status"] == "complete" for r in rows) >= 5
    summary = json.loads((out / "summary.json").read_text())
    assert summary["counts"]["crashed"] == 1 and summary["counts"]["runs"] == 10
    failures = {int(r["index"]): r for r in read_csv(out / "failures.csv")}
    assert failures[3]["status"] == "crashed" and "worker crashed" in failures[3]["cause"]


def test_outputs_are_written(cli_sweep):
    proc, out = cli_sweep
    names = {p.name for p in out.iterdir()}
    assert {"runs.csv", "failures.csv", "summary.json", "sweep.toml", "hist_metrics.png"} <= names
    assert {f"scatter_{m}.png" for m in SUMMARISED} <= names
    assert not [n for n in names if n.endswith(".tmp")]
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
        if r["planner.l_low"] == "0.3" and r["status"] != "crashed":
            assert r["status"] == "failed" and "eq. 43" in r["cause"]
    assert "runs/s" in proc.stdout and str(out / "runs.csv") in proc.stdout
    assert "sweep mc [" in proc.stderr                                 # the progress line


def test_percentiles_equal_numpy_on_runs_csv(cli_sweep):
    _, out = cli_sweep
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
    from dask.distributed import LocalCluster

    spec = load_sweep_file(sweep_file(BODY.format(runs=3)))
    tasks = make_tasks(spec)
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster:
        run = execute(tasks, scheduler=cluster.scheduler_address)
    assert run.scheduler == cluster.scheduler_address and run.workers == 1
    assert without_timing(run.rows) == without_timing(run_plain(tasks))
