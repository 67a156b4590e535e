"""Running the ``crane`` command line from tests."""
from __future__ import annotations

import subprocess
import sys

from tests.helpers.repo import ROOT


def crane(*args, cwd=ROOT, timeout: float = 300) -> tuple[int, str, str]:
    """Run ``crane ARGS`` in a fresh process; returns (exit code, stdout, stderr)."""
    proc = subprocess.run([sys.executable, "-m", "orchestration.cli", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=timeout)
    return proc.returncode, proc.stdout, proc.stderr


def fmu_args(fmus: dict) -> list:
    """``--plant P --controller C --planner Q`` for a {role: path} mapping."""
    return [x for role, path in fmus.items() for x in (f"--{role}", path)]


def error_line(stderr: str) -> str:
    """The one ``crane: error: ...`` line of a failed command (AssertionError if not exactly one)."""
    lines = [line for line in stderr.splitlines() if line.startswith("crane: error: ")]
    assert len(lines) == 1, stderr
    return lines[0][len("crane: error: "):]
