"""The stranger's FMI 3.0 controller of ``examples/pd_controller3``: built with plain pythonfmu3,
swapped in with ``crane run --controller``, and held to its README's tolerances.

It is the PD law of ``examples/pd_controller`` written again for pythonfmu3, so beside the
tolerances its run must be the FMI 2.0 example's run, row for row: a master that read an FMI
3.0 FMU's variables, start values or steps differently would show.
"""
from __future__ import annotations

import subprocess
import sys
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from orchestration.build.examples import EXAMPLES, build_example
from tests.helpers.repo import ROOT
from tests.system.test_examples import PD_TOLERANCE, Run, check_run

NAME = "PDController3"


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """{model name: FMU path} of this example and of the FMI 2.0 PD controller, built as
    ``crane build --examples`` builds them."""
    out = tmp_path_factory.mktemp("examples3")
    return {e.model_name: build_example(e, out) for e in EXAMPLES if e.model_name in (NAME, "PDController")}


def _run(fmus, controller, out) -> Run:
    proc = subprocess.run([sys.executable, "-m", "orchestration.cli", "run", "--out", str(out), "--no-figures",
                           "--controller", str(controller), "--planner", str(fmus["planner"]),
                           "--plant", str(fmus["plant"])],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    return Run(proc, out)


def test_it_is_a_plain_pythonfmu3_fmu_without_units(built):
    path = built[NAME]
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    assert md.fmiVersion == "3.0"
    assert md.coSimulation.modelIdentifier == NAME
    assert not md.unitDefinitions
    assert all(getattr(v, "unit", None) is None for v in md.modelVariables)
    names = {v.name for v in md.modelVariables}
    assert {"x_meas", "l_ref", "v_y_ref", "u_x", "u_l"} <= names
    assert not any(n.startswith("theta_") or n.startswith("a_") for n in names)
    with zipfile.ZipFile(path) as z:
        resources = {n.split("/")[1] for n in z.namelist() if n.startswith("resources/")}
        # pythonfmu3's own binary: no status shim of ours in front of it
        assert not any("pythonfmu3.so" in n for n in z.namelist())
    assert resources == {f"{NAME}.py", "pythonfmu3", "slavemodule.txt"}, resources


def test_it_reaches_every_goal_and_runs_like_the_fmi2_example(fmus, built, tmp_path):
    run = _run(fmus, built[NAME], tmp_path / "pd3")
    check_run(run, PD_TOLERANCE)
    assert "presets skipped: controller.feedforward" in run.proc.stderr
    assert not any(c.startswith("controller.theta_") for c in run.results.columns)
    fmi2 = _run(fmus, built["PDController"], tmp_path / "pd2")
    assert fmi2.proc.returncode == 0, fmi2.describe()
    a, b = run.results, fmi2.results
    assert a.columns == b.columns
    assert np.array_equal(a.data, b.data)


def test_a_refused_step_stops_the_run_naming_the_fmi3_call(fmus, built, tmp_path):
    """A bad gain: the example logs it and fails its first step (pythonfmu3: fmi3Discard)."""
    proc = subprocess.run([sys.executable, "-m", "orchestration.cli", "run", "--out", str(tmp_path / "bad"),
                           "--no-figures", "--controller", str(built[NAME]), "--planner", str(fmus["planner"]),
                           "--plant", str(fmus["plant"]), "--set", "controller.kp_x=-1"],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode != 0
    assert ("crane: error: controller failed at t = 0.00 s (fmi3DoStep -> discard): refusing to step: "
            "kp_x = -1.0 must be a finite number >= 0") in proc.stderr, proc.stderr
