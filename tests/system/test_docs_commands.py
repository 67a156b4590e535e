"""Every command of the README and the docs runs as written.

Each page's commands run in the order written, in a fresh working folder that holds what a
checkout holds after ``make run`` (``fmus/`` and ``examples/``, linked), so that one command may
use what an earlier one wrote (``crane plot results/slow-I`` after the run that made it).  The
few commands that cannot run inside the test session are listed in :data:`RUN_ELSEWHERE` with
the test that runs them; a command that is neither run here nor listed there fails
:func:`test_every_command_is_run_by_a_test`.
"""
from __future__ import annotations

import json
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from tests.helpers.docs import Command, commands, pages
from tests.helpers.repo import ROOT

#: commands run by another test or by CI itself: command text -> where
RUN_ELSEWHERE = {
    "make run": ".ci/run (make test builds what make run builds, and the quick start runs its run)",
    "make test": ".ci/run",
    "ecos simulate --path crane.ssp --stepSize 0.01 --stopTime 54": "tests/interop/test_ecos.py",
}
#: what a checkout holds that the commands read
CHECKOUT = ("fmus", "examples")
#: a documented command's time limit [s] (the one-hour run and the benchmark are the longest)
TIMEOUT = 1800


def _pages_with_commands() -> list[Path]:
    return [p for p in pages() if any(c.text not in RUN_ELSEWHERE for c in commands(p))]


def test_every_command_is_run_by_a_test():
    here = {c.text for p in _pages_with_commands() for c in commands(p) if c.text not in RUN_ELSEWHERE}
    every = {c.text for p in pages() for c in commands(p)}
    assert every - here <= set(RUN_ELSEWHERE)
    # the commands listed as run elsewhere are there as written
    assert "--path\", str(ssp), \"--stepSize\", \"0.01\"" in (ROOT / "tests/interop/test_ecos.py").read_text()
    assert {c.program for p in pages() for c in commands(p)} <= {".venv/bin/crane", "make", "ecos"}


def _workspace(tmp_path: Path) -> Path:
    for name in CHECKOUT:
        (tmp_path / name).symlink_to(ROOT / name, target_is_directory=True)
    return tmp_path


def _check_output(command: Command, argv: list[str], out: str, cwd: Path) -> None:
    """What the command says it wrote is there."""
    wrote = [cwd / line.split("wrote ", 1)[1].strip() for line in out.splitlines() if "wrote " in line]
    assert all(p.exists() for p in wrote), (str(command), out)
    if argv[0] == "run":
        metrics = next(p for p in wrote if p.name == "metrics.json")
        assert "peak_swing_deg" in json.loads(metrics.read_text()), str(command)
        assert any(p.name == "results.csv" for p in wrote), (str(command), out)
    elif argv[0] == "plot":
        assert any(p.name == "fig08_trajectories.png" for p in wrote), (str(command), out)


def run_as_written(command: Command, cwd: Path) -> str:
    """Run one documented ``crane`` command in ``cwd`` as typed; its stdout."""
    argv = shlex.split(command.text)
    assert argv[0] == ".venv/bin/crane", str(command)
    proc = subprocess.run([sys.executable, "-m", "orchestration.cli", *argv[1:]], cwd=cwd,
                          capture_output=True, text=True, timeout=TIMEOUT)
    assert proc.returncode == 0, (str(command), proc.stderr[-2000:])
    _check_output(command, argv[1:], proc.stdout, cwd)
    return proc.stdout


@pytest.mark.slow
@pytest.mark.parametrize("page", _pages_with_commands(), ids=lambda p: p.name)
def test_the_commands_of_a_page_run_as_written(page, tmp_path):
    cwd = _workspace(tmp_path)
    for command in commands(page):
        if command.text not in RUN_ELSEWHERE:
            run_as_written(command, cwd)


def test_a_file_shown_in_the_docs_is_the_shipped_file():
    """A ``toml`` block whose first line names a file of the checkout (``# examples/...``) is that
    file as it is, so that what a reader copies is what the tests run."""
    shown = 0
    for page in pages():
        for block in re.findall(r"^```toml\n(.*?)^```", page.read_text(), re.S | re.M):
            first = block.split("\n", 1)[0]
            if first.startswith("# examples/"):
                assert (ROOT / first[2:]).read_text() == block, (page.name, first)
                shown += 1
    assert shown >= 4          # the scenario file and the three sweeps
