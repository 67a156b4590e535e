"""The package installed non-editable, in a fresh virtual environment, builds and runs anywhere.

The project is copied (what its ``pyproject.toml`` packages), installed with ``pip install``
(not ``-e``) into a new virtual environment, and ``crane build`` and ``crane run`` run in an
empty folder: nothing may come from the checkout.  To stay offline and fast, the install takes
no dependencies and no build isolation; the new environment sees this one's packages (fmpy,
pythonfmu, numpy, setuptools, ...) through a ``.pth`` file, after its own.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import tomllib
import zipfile
from pathlib import Path

import pytest

from orchestration.crane.fmus import CATALOGUE
from tests.helpers.repo import ROOT

pytestmark = pytest.mark.slow

#: the build-system requirement, needed here since the build is not isolated
SETUPTOOLS = (77,)


def _copy_project(dest: Path) -> Path:
    """The files ``pip install`` needs: pyproject.toml, the readme and the packages it names."""
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    patterns = config["tool"]["setuptools"]["packages"]["find"]["include"]
    tops = sorted({p.removesuffix("*") for p in patterns if "." not in p})
    dest.mkdir()
    for name in ("pyproject.toml", config["project"]["readme"]):
        shutil.copy2(ROOT / name, dest / name)
    for top in tops:
        shutil.copytree(ROOT / top, dest / top, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    return dest


def _run(args, cwd: Path, env: dict, timeout: float = 600) -> subprocess.CompletedProcess:
    done = subprocess.run([str(a) for a in args], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=timeout)
    assert done.returncode == 0, f"{args}: exit {done.returncode}\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}"
    return done


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(the new environment's bin folder, its site-packages, the environment variables to run it with)."""
    import setuptools

    if tuple(int(p) for p in setuptools.__version__.split(".")[:1]) < SETUPTOOLS:
        pytest.skip(f"setuptools {setuptools.__version__} cannot build the project without isolation: "
                    "pip install 'setuptools>=77'")
    tmp = tmp_path_factory.mktemp("install")
    source = _copy_project(tmp / "source")
    venv = tmp / "venv"
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "CRANE_FMU_DIR")}
    _run([sys.executable, "-m", "venv", "--without-pip", venv], tmp, env)
    python = venv / "bin" / "python"
    site = Path(_run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], tmp,
                     env).stdout.strip())
    (site / "_this_environment.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    _run([sys.executable, "-m", "pip", "--python", python, "install", "--no-deps", "--no-build-isolation",
          "--no-index", "--ignore-installed", "--quiet", source], tmp, env)
    return venv / "bin", site, env


def test_the_install_is_a_copy_not_the_checkout(installed, tmp_path):
    bin_dir, site, env = installed
    where = _run([bin_dir / "python", "-c", "import cranefmi, orchestration, crane_plant_fmu as p; "
                  "print(orchestration.__file__); print(p.__file__)"], tmp_path, env).stdout.split()
    assert all(Path(w).is_relative_to(site) for w in where), where
    assert (bin_dir / "crane").is_file()


def test_crane_build_and_run_in_an_empty_folder(installed, tmp_path):
    bin_dir, site, env = installed
    work = tmp_path / "empty"
    work.mkdir()
    built = _run([bin_dir / "crane", "build"], work, env).stdout.split()
    assert built == ([f"fmus/{entry.file_name}" for entry in CATALOGUE.values()]
                     + [f"fmus/fmi3/{entry.file_name}" for entry in CATALOGUE.values()])
    # the FMUs ship the installed packages, and the pins of the installed distribution
    with zipfile.ZipFile(work / "fmus" / CATALOGUE["plant"].file_name) as z:
        assert z.read("resources/crane_plant_fmu/model.py") == (site / "crane_plant_fmu" / "model.py").read_bytes()
    with zipfile.ZipFile(work / "fmus" / CATALOGUE["controller"].file_name) as z:
        pins = [line for line in z.read("resources/requirements.txt").decode().splitlines()
                if line and not line.startswith("#")]
    assert len(pins) == 1 and pins[0].startswith("numpy") and "<3" in pins[0], pins
    _run([bin_dir / "crane", "run", "--stop-time", "1"], work, env)
    metrics = json.loads((work / "results" / "fast-III-t1" / "metrics.json").read_text())
    assert metrics["steps"] == 100
    assert sorted(p.name for p in work.iterdir()) == ["fmus", "results"]


def test_crane_run_finds_the_fmus_in_the_folder_named(installed, tmp_path):
    bin_dir, _, env = installed
    _run([bin_dir / "crane", "build", "--fmu-dir", tmp_path / "elsewhere"], tmp_path, env)
    work = tmp_path / "run"
    work.mkdir()
    _run([bin_dir / "crane", "run", "--stop-time", "0.5", "--no-figures", "--fmu-dir", tmp_path / "elsewhere"],
         work, env)
    metrics = json.loads((work / "results" / "fast-III-t0.5-nofig" / "metrics.json").read_text())
    assert metrics["steps"] == 50
    assert all(str(tmp_path / "elsewhere") in path for path in metrics["components"].values()), metrics["components"]
