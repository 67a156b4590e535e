"""Runs that never lose or mix up results: interrupts, refusals, one run per folder.

Signals are sent by the test process to itself at chosen moments (through the functions the
CLI calls at those moments), so each moment is hit exactly; one test sends a real SIGINT to a
``crane`` child process.  No test here sleeps more than a fraction of a second.
"""
import fcntl
import json
import os
import signal
import subprocess
import sys
import time

import pytest

from orchestration.cli import main as cli
from orchestration.store import folder as output
from orchestration.store.folder import read_csv
from tests.helpers.cli import crane, error_line, fmu_args
from tests.helpers.repo import ROOT


def snapshot(folder):
    """{name: bytes} of a folder's files, the lock file aside."""
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file() and p.name != output.LOCK}


@pytest.fixture
def earlier(fmus, tmp_path):
    """A folder holding a complete earlier run (1 s, no figures) and its snapshot."""
    out = tmp_path / "run"
    assert cli.main(["run", "--stop-time", "1", "--no-figures", "--out", str(out),
                     *map(str, fmu_args(fmus))]) == 0
    return out, snapshot(out)


#: the line of a signal that came after the last step of a 3 s run
COMPLETED_LINE = "crane: interrupted after the run completed at t = 3.00 s; its results are complete"


def kill_self(signum=signal.SIGINT, times=1):
    for _ in range(times):
        os.kill(os.getpid(), signum)


def run_in_process(fmus, out, *extra):
    """A 3 s run into ``out``: another configuration than ``earlier``'s, so it may overwrite it."""
    return cli.main(["run", "--stop-time", "3", "--no-figures", "--overwrite", "--out", str(out), *extra,
                     *map(str, fmu_args(fmus))])


def interrupt_at(monkeypatch, target, signum=signal.SIGINT, times=1, when=lambda *a, **k: True):
    """Patch ``target`` ("package.module.attr" or "package.module.Class.attr") so that it sends
    ``signum`` to this process, then does its job."""
    import importlib

    parts = target.split(".")
    for split in range(len(parts) - 1, 0, -1):
        try:
            owner = importlib.import_module(".".join(parts[:split]))
            break
        except ModuleNotFoundError:
            continue
    for name in parts[split:-1]:
        owner = getattr(owner, name)
    original = getattr(owner, parts[-1])

    def wrapped(*args, **kwargs):
        if when(*args, **kwargs):
            kill_self(signum, times)
        return original(*args, **kwargs)

    monkeypatch.setattr(owner, parts[-1], wrapped)


def assert_interrupted(out, before, capsys, code, expected_code=130, partial=True):
    assert code == expected_code
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("crane: interrupted at t = "), err
    assert err[0].endswith(" s") or err[0].endswith(" s, before the first step (the FMUs were starting)"), err
    files = snapshot(out)
    assert not [n for n in files if n.endswith(".tmp")]
    for name, data in before.items():     # the earlier complete run is untouched
        assert files[name] == data, name
    assert (out / output.PARTIAL).exists() == partial
    text = (out / output.ERROR).read_text()
    assert text.startswith("interrupted at t = ")
    assert text.endswith("results.csv and the other files beside it are those of the previous complete run\n")
    return text


def test_sigint_during_initialization(fmus, earlier, capsys, monkeypatch):
    out, before = earlier
    interrupt_at(monkeypatch, "orchestration.cosim.master.Master._initialize")
    code = run_in_process(fmus, out)
    text = assert_interrupted(out, before, capsys, code, partial=False)
    assert text.startswith("interrupted at t = 0.00 s, before the first step (the FMUs were starting)\n")


@pytest.mark.parametrize("signum,code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_during_stepping_stops_between_steps(fmus, earlier, capsys, monkeypatch, signum, code):
    out, before = earlier
    # the progress bar hears of the run once per simulated second, between two steps
    interrupt_at(monkeypatch, "orchestration.cosim.progress.Progress.stepped", signum, when=lambda self, k, t: t >= 2.0)
    text = assert_interrupted(out, before, capsys, run_in_process(fmus, out), code)
    assert text.startswith("interrupted at t = 2.00 s")
    partial = read_csv(out / output.PARTIAL)
    assert partial.steps == 200 and not partial.complete


def test_sigint_while_a_window_of_results_is_streamed(fmus, earlier, capsys, monkeypatch):
    out, before = earlier
    # 10 000 steps stream in windows of 4096: the signal comes while the first one is written
    interrupt_at(monkeypatch, "orchestration.store.recorder.Recorder.rows", when=lambda self, first, c, d: first == 0)
    code = cli.main(["run", "--stop-time", "100", "--no-figures", "--overwrite", "--out", str(out),
                     *map(str, fmu_args(fmus))])
    text = assert_interrupted(out, before, capsys, code)
    assert text.startswith("interrupted at t = 40.97 s")          # the step after the window
    assert read_csv(out / output.PARTIAL).steps == 4097            # every row of the run is kept


@pytest.mark.parametrize("times", [1, 2])
def test_sigint_while_the_results_are_committed_keeps_them(fmus, earlier, capsys, monkeypatch, times):
    """Once the last step is done the results are complete: a signal (or two) while they are
    renamed into place stops the metrics and figures, never the results."""
    out, _ = earlier
    interrupt_at(monkeypatch, "orchestration.store.recorder.Recorder.finish", times=times)
    assert run_in_process(fmus, out) == 130
    assert capsys.readouterr().err.strip().splitlines() == [COMPLETED_LINE]
    assert read_csv(out / output.RESULTS).steps == 300
    assert not (out / output.METRICS).exists() and not (out / output.PARTIAL).exists()
    assert not list(out.glob(".*.tmp"))
    assert (out / output.ERROR).read_text().startswith("interrupted after the run completed")


@pytest.mark.parametrize("target", ["orchestration.store.recorder.Recorder.metrics", "orchestration.viz.plots.figures"])
def test_sigint_after_the_run_completed_keeps_its_results(fmus, earlier, capsys, monkeypatch, target):
    out, _ = earlier
    interrupt_at(monkeypatch, target)
    code = cli.main(["run", "--stop-time", "3", "--overwrite", "--out", str(out), *map(str, fmu_args(fmus))])
    assert code == 130
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [COMPLETED_LINE]
    assert read_csv(out / output.RESULTS).steps == 300            # this run's, complete
    assert not (out / output.METRICS).exists() and not list(out.glob("fig*.png"))
    assert not list(out.glob(".*.tmp")) and not (out / output.PARTIAL).exists()
    assert (out / output.ERROR).read_text() == (
        "interrupted after the run completed, before its metrics and figures were written; "
        f"{out / output.RESULTS} is complete\n")


def test_a_real_sigint_to_a_crane_process(fmus, tmp_path):
    out = tmp_path / "long"
    proc = subprocess.Popen([sys.executable, "-m", "orchestration.cli", "run", "--stop-time", "600",
                             "--no-figures", "--out", str(out), *map(str, fmu_args(fmus))],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    lock = out / output.LOCK
    deadline = time.monotonic() + 60
    while not (lock.exists() and lock.read_text().strip() == str(proc.pid)):
        assert time.monotonic() < deadline and proc.poll() is None
        time.sleep(0.02)
    # into the stepping, however loaded the machine: the recorder's file appears with its first
    # window of rows (60 000 steps take several seconds more)
    while not (out / ".results.csv.tmp").exists():
        assert time.monotonic() < deadline and proc.poll() is None
        time.sleep(0.02)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("crane: interrupted at t = "), stderr
    t = float(lines[0].split("t = ")[1].split()[0])
    partial = read_csv(out / output.PARTIAL)
    assert 0 < t < 600 and partial.time[-1] == pytest.approx(t, abs=0.006)
    assert sorted(p.name for p in out.iterdir()) == sorted([output.LOCK, output.PARTIAL, output.ERROR])


@pytest.mark.parametrize("extra,message", [
    (["--set", "plant.mass=1"], "plant (CranePlant.fmu) has no variable 'mass'"),
    (["--set", "plant.m=-1.0"], None),                        # found by the FMU, at initialization
    (["--stop-time", "1e12"], None),
])
def test_a_refused_run_leaves_the_earlier_run_byte_identical(fmus, earlier, capsys, extra, message):
    out, before = earlier
    code = cli.main(["run", "--out", str(out), *map(str, fmu_args(fmus)), *extra])
    assert code == 2
    line = error_line(capsys.readouterr().err)
    if message:
        assert line == message
    assert snapshot(out) == before


def test_a_missing_fmu_file_leaves_the_earlier_run_byte_identical(fmus, earlier, capsys, tmp_path):
    out, before = earlier
    code = cli.main(["run", "--out", str(out), *map(str, fmu_args({**fmus, "plant": tmp_path / "none.fmu"}))])
    assert code == 2 and error_line(capsys.readouterr().err) == f"plant: FMU file {tmp_path / 'none.fmu'} does not exist"
    assert snapshot(out) == before


def test_a_parameter_out_of_range_is_exit_2_whoever_finds_it(fmus, tmp_path, capsys):
    code = cli.main(["run", "--out", str(tmp_path / "o"), "--set", "plant.m=-1.0", *map(str, fmu_args(fmus))])
    assert code == 2
    assert "m = -1 is outside its valid range" in error_line(capsys.readouterr().err)
    assert not (tmp_path / "o" / output.PARTIAL).exists() and not (tmp_path / "o" / output.ERROR).exists()


def test_a_busy_folder_is_refused_at_once(fmus, tmp_path):
    out = tmp_path / "busy"
    with output.RunFolder(out):
        code, _, stderr = crane("run", "--stop-time", "1", "--out", out, *fmu_args(fmus))
    assert code == 2 and error_line(stderr) == f"{out} is in use by another crane run (pid {os.getpid()})"
    assert sorted(p.name for p in out.iterdir()) == [output.LOCK]


def test_a_stale_lock_never_blocks(fmus, tmp_path):
    out = tmp_path / "stale"
    out.mkdir()
    (out / output.LOCK).write_text("999999\n")        # left by a killed run: no process holds it
    (out / ".results.csv.tmp").write_text("half a file")
    code, _, stderr = crane("run", "--stop-time", "1", "--no-figures", "--out", out, *fmu_args(fmus))
    assert code == 0, stderr
    assert read_csv(out / output.RESULTS).steps == 100 and not list(out.glob(".*.tmp"))


def test_the_lock_is_an_fcntl_lock_held_for_the_run(tmp_path):
    with output.RunFolder(tmp_path / "f") as folder:
        fd = os.open(folder.path / output.LOCK, os.O_RDWR)
        with pytest.raises(BlockingIOError):
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        os.close(fd)
    fd = os.open(tmp_path / "f" / output.LOCK, os.O_RDWR)
    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)      # free again
    os.close(fd)


@pytest.mark.parametrize("offset", [0.0, 0.05, 0.15])
def test_two_concurrent_runs_into_one_folder(fmus, tmp_path, offset):
    out = tmp_path / "shared"
    runs = []
    for i, stop in enumerate(("30", "31")):
        if i:
            time.sleep(offset)
        runs.append((stop, subprocess.Popen(
            [sys.executable, "-m", "orchestration.cli", "run", "--stop-time", stop, "--no-figures", "--overwrite",
             "--out", str(out), *map(str, fmu_args(fmus))], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)))
    outcomes = []
    for stop, proc in runs:
        stdout, stderr = proc.communicate(timeout=120)
        outcomes.append((stop, proc.returncode, stdout, stderr))
    finished = [o for o in outcomes if o[1] == 0]
    refused = [o for o in outcomes if o[1] != 0]
    assert finished, outcomes
    for _, code, _, stderr in refused:
        assert code == 2 and error_line(stderr).startswith(f"{out} is in use by another crane run (pid ")
    # the folder holds the complete results of the run that finished last, never a mixture
    steps = read_csv(out / output.RESULTS).steps
    assert steps in {int(stop) * 100 for stop, *_ in finished}
    if len(finished) == 1:
        assert steps == int(finished[0][0]) * 100 and f"wrote {out / output.RESULTS}" in finished[0][2]
    assert sorted(p.name for p in out.iterdir()) == sorted([output.LOCK, output.IDENTITY, output.METRICS,
                                                            output.RESULTS])


# -- one configuration per folder ------------------------------------------------------------------
def run_one_second(fmus, out, *extra):
    return cli.main(["run", "--stop-time", "1", "--no-figures", "--out", str(out), *extra, *map(str, fmu_args(fmus))])


def test_the_same_configuration_replaces_its_own_run(fmus, earlier, capsys):
    out, before = earlier
    (out / output.ERROR).write_text("left by an older run\n")
    assert run_one_second(fmus, out) == 0
    after = snapshot(out)
    assert sorted(after) == sorted(before) and not (out / output.ERROR).exists()
    assert read_csv(out / output.RESULTS).steps == 100
    assert json.loads(after[output.METRICS])["config_hash"] == json.loads(before[output.METRICS])["config_hash"]


def test_another_configuration_is_refused_and_changes_nothing(fmus, earlier, capsys):
    out, before = earlier
    code = cli.main(["run", "--stop-time", "2", "--set", "plant.m=1.0", "--out", str(out), *map(str, fmu_args(fmus))])
    assert code == 2
    line = error_line(capsys.readouterr().err)
    assert line.startswith(f"{out} holds the run of another configuration (")
    for setting in ("stop_time", "parameters", "figures"):
        assert setting in line.split(")")[0]
    assert "made by `crane run --stop-time 1 --no-figures --out " in line
    assert line.endswith("choose another --out, or add --overwrite to replace it")
    assert snapshot(out) == before


def test_overwrite_replaces_another_configurations_run(fmus, earlier, capsys):
    out, before = earlier
    assert run_one_second(fmus, out, "--set", "plant.m=1.0", "--overwrite") == 0
    metrics = json.loads((out / output.METRICS).read_text())
    assert metrics["config_hash"] != json.loads(before[output.METRICS])["config_hash"]
    assert metrics["command"].startswith("crane run --stop-time 1 --no-figures --out ")
    assert " --set plant.m=1.0 --overwrite " in metrics["command"]
    recorded = json.loads((out / output.IDENTITY).read_text())
    assert recorded["config_hash"] == metrics["config_hash"] and recorded["command"] == metrics["command"]
    assert recorded["config"]["system"]["parameters"]["plant"] == {"m": 1.0}
    # the folder now belongs to the new configuration: the first is the other one
    assert run_one_second(fmus, out) == 2
    assert "(parameters differs)" in error_line(capsys.readouterr().err)


def test_an_interrupted_overwrite_leaves_the_earlier_run_and_its_configuration(fmus, earlier, capsys, monkeypatch):
    out, before = earlier
    interrupt_at(monkeypatch, "orchestration.cosim.progress.Progress.stepped", when=lambda self, k, t: t >= 2.0)
    assert_interrupted(out, before, capsys, run_in_process(fmus, out))
    assert snapshot(out)[output.IDENTITY] == before[output.IDENTITY]
    monkeypatch.undo()
    assert run_one_second(fmus, out) == 0                  # still the earlier configuration's folder
    assert not (out / output.PARTIAL).exists() and not (out / output.ERROR).exists()


def test_a_folder_without_a_recorded_configuration_is_replaced(fmus, tmp_path):
    out = tmp_path / "older"
    out.mkdir()
    (out / output.RESULTS).write_text("time\n0\n")
    (out / output.METRICS).write_text("{}\n")
    assert run_one_second(fmus, out) == 0
    assert read_csv(out / output.RESULTS).steps == 100


def test_the_same_ssp_archive_is_the_same_configuration(fmus, tmp_path, capsys):
    archive = tmp_path / "crane.ssp"
    assert cli.main(["export-ssp", "--out", str(archive), "--fmu-dir", str(fmus["plant"].parent)]) == 0
    out = tmp_path / "ssp"
    for _ in range(2):             # extracted to a new temporary folder each time
        assert cli.main(["run", "--ssp", str(archive), "--stop-time", "1", "--no-figures", "--out", str(out)]) == 0
    assert cli.main(["run", "--ssp", str(archive), "--stop-time", "2", "--no-figures", "--out", str(out)]) == 2
    assert "(stop_time differs)" in error_line(capsys.readouterr().err)


def test_a_signal_during_the_animation_says_the_run_completed(fmus, tmp_path, capsys, monkeypatch):
    out = tmp_path / "anim"
    interrupt_at(monkeypatch, "orchestration.studies.experiments.draw_animation")
    code = cli.main(["run", "--stop-time", "3", "--no-figures", "--animate", "--out", str(out),
                     *map(str, fmu_args(fmus))])
    assert code == 130
    assert capsys.readouterr().err.strip().splitlines() == [COMPLETED_LINE]
    assert read_csv(out / output.RESULTS).steps == 300 and (out / output.METRICS).exists()
