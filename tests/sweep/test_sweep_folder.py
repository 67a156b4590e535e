"""The sweep's folder follows the rules of ``crane run``: locked, refused before anything changes,
interrupted (SIGINT, SIGTERM) without losing or mixing files, committed whole."""
import contextlib
import csv
import io
import os
import shutil
import signal
import subprocess
import sys
import time

import psutil
import pytest

from orchestration.cli import main as cli
from orchestration.store.folder import RunFolder
from orchestration.studies.experiments import PostProcessingError
from orchestration.studies.sweep import SweepInterrupted, cluster, reports, run_sweep
from tests.helpers.cli import error_line
from tests.helpers.repo import ROOT
from tests.sweep.helpers import write_sweep

#: short runs (1 s simulated): the folder is what these tests are about
BODY = """
name = "sig"
runs = {runs}
seed = 3
stop_time = {stop_time}
[distributions]
"plant.m" = {{ uniform = [0.5, 1.5] }}
"""
EARLIER = ("runs.csv", "failures.csv", "summary.json", "sweep.toml", "hist_metrics.png", "scatter_peak_swing_deg.png")


def snapshot(folder):
    """{name: bytes} of every file of the folder but its lock."""
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file() and p.name != ".crane.lock"}


def rows_of(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def quiet_sweep(*args, **kw):
    """run_sweep with its stdout and stderr kept out of the test's output."""
    with contextlib.redirect_stdout(io.StringIO()):
        return run_sweep(*args, stream=io.StringIO(), **kw)


@pytest.fixture(scope="module")
def earlier(fmus, tmp_path_factory):
    """A folder holding a complete sweep of 3 runs, and the sweep file of 4 others."""
    folder = tmp_path_factory.mktemp("earlier")
    first = write_sweep(folder, fmus, BODY.format(runs=3, stop_time=1.0), name="first")
    out = folder / "out"
    assert quiet_sweep(first, workers=1, out=out) == 0
    assert set(EARLIER) <= set(snapshot(out))
    return out, write_sweep(folder, fmus, BODY.format(runs=4, stop_time=1.0), name="second")


@pytest.fixture
def folder(earlier, tmp_path):
    """A copy of the complete sweep's folder, its snapshot, and the second sweep file."""
    out, path = earlier
    copy = tmp_path / "out"
    shutil.copytree(out, copy)
    return copy, snapshot(copy), path


def dask_workers(driver):
    """The worker processes a driver spawned (not multiprocessing's resource tracker)."""
    out = []
    for p in driver.children(recursive=True):
        try:
            cmdline = " ".join(p.cmdline())
        except psutil.Error:
            continue
        if "spawn_main" in cmdline and "resource_tracker" not in cmdline:
            out.append(p)
    return out


def children():
    """The pids of the Dask worker processes of this process that are alive."""
    return {p.pid for p in dask_workers(psutil.Process()) if p.status() != psutil.STATUS_ZOMBIE}


@pytest.mark.parametrize("signum,code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)], ids=["SIGINT", "SIGTERM"])
def test_a_signal_during_the_runs_leaves_partial_results_beside_the_earlier_sweep(folder, signum, code):
    out, before, path = folder
    started = children()

    def interrupt(row):                      # the first result: the signal reaches the driver
        os.kill(os.getpid(), signum)

    with pytest.raises(SweepInterrupted) as err:
        quiet_sweep(path, workers=1, out=out, on_row=interrupt)
    assert err.value.exit_code == code and err.value.signum == signum
    assert str(err.value) == "interrupted after 1 of 4 runs"
    after = snapshot(out)
    assert {k: v for k, v in after.items() if k in before} == before          # the earlier sweep, byte for byte
    assert set(after) - set(before) == {"runs.partial.csv", "error.txt"}
    partial = rows_of(out / "runs.partial.csv")
    assert len(partial) == 1 and partial[0]["status"] == "complete"
    assert (out / "error.txt").read_text() == ("interrupted after 1 of 4 runs\nruns.csv and the other files beside "
                                               "it are those of the previous complete sweep\n")
    assert not children() - started                                           # the cluster is shut down
    if signum == signal.SIGINT:
        # a complete sweep then replaces everything, the partial results and the error included
        assert quiet_sweep(path, workers=1, out=out) == 0
        now = snapshot(out)
        assert "runs.partial.csv" not in now and "error.txt" not in now
        assert len(rows_of(out / "runs.csv")) == 4 and now["runs.csv"] != before["runs.csv"]


def test_sigint_while_the_outputs_are_written_and_again_while_the_partial_results_are(folder, monkeypatch):
    out, before, path = folder
    staged = []

    def interrupt(final):                    # the first staged output
        staged.append(final.name)
        if len(staged) == 1:
            os.kill(os.getpid(), signal.SIGINT)

    write_csv = reports._write_csv

    def second_ctrl_c(target, header, rows):  # the partial results: Ctrl-C once more
        if target.name == "runs.partial.csv":
            os.kill(os.getpid(), signal.SIGINT)
        return write_csv(target, header, rows)

    monkeypatch.setattr(reports, "_write_csv", second_ctrl_c)
    with pytest.raises(SweepInterrupted) as err:
        quiet_sweep(path, workers=1, out=out, on_output=interrupt)
    assert err.value.exit_code == 130
    assert str(err.value) == "interrupted while writing the outputs of all 4 runs"
    assert staged == ["failures.csv"]
    after = snapshot(out)
    assert {k: v for k, v in after.items() if k in before} == before
    assert set(after) - set(before) == {"runs.partial.csv", "error.txt"}        # no temporary file
    assert [r["index"] for r in rows_of(out / "runs.partial.csv")] == ["0", "1", "2", "3"]
    assert (out / "error.txt").read_text().startswith("interrupted while writing the outputs of all 4 runs\n")


def test_a_busy_folder_is_refused_and_left_as_it_is(folder, capsys):
    out, before, path = folder
    with RunFolder(out):
        assert cli.main(["sweep", "--config", str(path), "--workers", "1", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err == f"crane: error: {out} is in use by another crane run (pid {os.getpid()})\n"
    assert snapshot(out) == before


REFUSED = [
    (["--workers", "0"], None, "--workers must be at least 1"),
    (["--workers", "1", "--scheduler", "tcp://127.0.0.1:1"], None, "with --scheduler"),
    (["--scheduler", "tcp://127.0.0.1:1"], None, "cannot reach the Dask scheduler at tcp://127.0.0.1:1"),
    ([], "runs = 2\n[distributions]\n\"plant.mass\" = { uniform = [0.2, 2] }\n", "has no parameter 'mass'"),
    ([], "runs = 2\n[parameters.plant]\nm = \"heavy\"\n", "plant.m is Real"),
    ([], "runs = = 2\n", "is not valid TOML"),
]


@pytest.mark.parametrize("args,body,expected", REFUSED, ids=[r[2] for r in REFUSED])
def test_a_refused_sweep_leaves_the_earlier_one_byte_identical(folder, fmus, tmp_path, capsys, monkeypatch,
                                                              args, body, expected):
    out, before, path = folder
    monkeypatch.setattr(cluster, "SCHEDULER_TIMEOUT_S", 0.3)
    if body is not None:
        path = write_sweep(tmp_path, fmus, body, name="refused")
    assert cli.main(["sweep", "--config", str(path), "--out", str(out), *args]) == 2
    assert expected in error_line(capsys.readouterr().err)
    assert snapshot(out) == before


def test_the_rows_go_to_the_partial_results_when_an_output_fails(folder, monkeypatch):
    out, before, path = folder

    def broken(*_args):
        raise RuntimeError("no figures today")

    monkeypatch.setattr(reports, "figures", broken)
    with pytest.raises(PostProcessingError, match="writing the outputs failed .RuntimeError: no figures today"):
        quiet_sweep(path, workers=1, out=out)
    after = snapshot(out)
    assert {k: v for k, v in after.items() if k in before} == before
    assert set(after) - set(before) == {"runs.partial.csv", "error.txt"}
    assert len(rows_of(out / "runs.partial.csv")) == 4


@pytest.mark.parametrize("signum,code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)], ids=["Ctrl-C", "SIGTERM"])
def test_crane_sweep_stops_on_a_signal_and_shuts_its_cluster_down(fmus, tmp_path, signum, code):
    """The command as a process: Ctrl-C reaches its whole process group (the workers too),
    SIGTERM the driver alone."""
    path = write_sweep(tmp_path, fmus, BODY.format(runs=40, stop_time=18.0))
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "orchestration.cli", "sweep", "--config", str(path),
                             "--workers", "1", "--out", str(out)], cwd=ROOT, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        first = proc.stderr.readline()
        assert first.startswith("sweep sig: 40 runs on a local cluster of 1 worker processes"), first
        driver = psutil.Process(proc.pid)
        deadline = time.monotonic() + 120
        while not dask_workers(driver) and time.monotonic() < deadline:
            time.sleep(0.05)                  # until the worker process exists
        workers = dask_workers(driver)
        assert workers
        if signum == signal.SIGINT:
            os.killpg(proc.pid, signum)
        else:
            proc.send_signal(signum)
        _, stderr = proc.communicate(timeout=120)
        assert proc.returncode == code, stderr
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert "crane: interrupted after " in stderr and " of 40 runs" in stderr, stderr
    names = {p.name for p in out.iterdir()}
    assert names == {".crane.lock", "runs.partial.csv", "error.txt"}
    assert (out / "error.txt").read_text().startswith("interrupted after ")
    _, alive = psutil.wait_procs(workers, timeout=5)                      # they are gone with their driver
    assert not [w for w in alive if w.status() != psutil.STATUS_ZOMBIE]
