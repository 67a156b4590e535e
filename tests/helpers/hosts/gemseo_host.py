"""gemseo-fmu: the loop as three ``DoStepFMUDiscipline`` in a ``TimeSteppingSystem``, MDAJacobi.

gemseo-fmu 3.1 needs numpy 2.3, scipy 1.15, matplotlib 3.10 and FMPy 0.3.19, not the
project's pins, so it lives in a virtual environment of its own (:func:`environment`) and
runs the loop there (``gemseo_child.py``).  Its Jacobi MDA with no iteration steps every
FMU on the previous step's outputs: Jacobi.  It records one row per step, none after
initialization.  Its time manager adds 0.01 s 5400 times and ends with a step of the
remainder, 2.2e-12 s (the discrete FMUs hold their outputs through it); that row is left
out.  The plant integrates with steps that differ from 0.01 s in the last bits, so its
states agree to about 5e-12, its quantized measurements exactly.

gemseo-fmu's limitations, worked around here
    * It reads every FMI 2.0 start value with ``float()`` (``"true"`` fails) and treats
      every variable as a Real (our Integer and Boolean outputs are refused): it is given
      the connected inputs and the Real outputs only, no parameter (their defaults are
      Scenario III).
    * Its first step runs on the inputs' declared start values: the inputs are given the
      producers' outputs after initialization.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from tests.helpers.hosts.loop import ROWS, STEP, STOP, HostRun, Loop, initial_outputs

COUPLING = "jacobi"
#: what the environment installs
REQUIREMENT = "gemseo-fmu==3.1.1"
CHILD = Path(__file__).with_name("gemseo_child.py")


class Unavailable(RuntimeError):
    """gemseo-fmu cannot be installed here; the message says why, in one line."""


def environment(folder: Path) -> Path:
    """The Python of a virtual environment in ``folder`` with gemseo-fmu installed (made once)."""
    python = folder / "bin" / "python"
    marker = folder / "installed.txt"
    if marker.exists() and marker.read_text() == REQUIREMENT:
        return python
    steps = ([sys.executable, "-m", "venv", str(folder)],
             [str(python), "-m", "pip", "install", "--quiet", "--disable-pip-version-check", REQUIREMENT])
    for args in steps:
        done = subprocess.run(args, capture_output=True, text=True, timeout=1200)
        if done.returncode != 0:
            lines = [line for line in (done.stderr or done.stdout).splitlines()
                     if line.strip() and "is ignored" not in line]
            raise Unavailable(f"{' '.join(args[-2:])} failed: {lines[-1] if lines else done.returncode}")
    marker.write_text(REQUIREMENT)
    return python


def run(loop: Loop, ours, python: Path | None = None) -> HostRun:
    """Run the loop in gemseo-fmu with ``python`` (of :func:`environment`)."""
    if python is None:
        raise Unavailable("gemseo-fmu runs in an environment of its own: pass python=environment(folder)")
    starts = {name: value for inputs in initial_outputs(loop, ours).values() for name, value in inputs.items()}
    spec = {"fmus": {role: str(path) for role, path in loop.fmus.items()},
            "inputs": {role: [link.input for link in loop.inputs_of(role)] for role in loop.fmus},
            "outputs": {role: loop.outputs(role, ("Real",)) for role in loop.fmus},
            "starts": starts, "step": STEP, "stop": STOP}
    work = Path(python).parent.parent / "runs"
    work.mkdir(exist_ok=True)
    (work / "spec.json").write_text(json.dumps(spec))
    out = work / "out.npz"
    out.unlink(missing_ok=True)
    # nothing of this environment's Python path: the FMUs bring their own packages
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    done = subprocess.run([str(python), str(CHILD), str(work / "spec.json"), str(out)], capture_output=True,
                          text=True, timeout=1200, env=env)
    assert done.returncode == 0, f"gemseo-fmu's run failed:\n{done.stderr[-3000:]}"
    with np.load(out) as saved:
        values = {f"{role}.{name}": saved[name][:ROWS - 1] for role, names in spec["outputs"].items()
                  for name in names}
        wall, version = float(saved["wall"]), str(saved["version"])
        steps = [(float(t), float(h)) for t, h in saved["steps"]]
    return HostRun("gemseo-fmu", version, COUPLING, values, wall, steps=steps, first=1)
