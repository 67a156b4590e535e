"""bench/bench_fmi3.py runs to its end on both catalogues, with its shortest settings (no time is asserted)."""
import subprocess
import sys
from pathlib import Path

from orchestration.crane.fmus import CATALOGUE

ROOT = Path(__file__).resolve().parents[2]


def test_the_fmi3_bench_runs_and_prints_its_figures(build, build3):
    (folder,) = {build(key).parent for key in CATALOGUE}
    assert {build3(key).parent for key in CATALOGUE} == {folder / "fmi3"}      # where the bench looks
    done = subprocess.run([sys.executable, str(ROOT / "bench" / "bench_fmi3.py"), "--fmus", str(folder),
                           "--steps", "50", "--repeat", "1"], capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert done.returncode == 0, done.stderr[-2000:]
    for entry in CATALOGUE.values():
        assert f"  {entry.model_name}" in done.stdout, done.stdout
    assert "FMI 3.0 / FMI 2.0" in done.stdout
    assert "last rows identical in every run" in done.stdout, done.stdout
