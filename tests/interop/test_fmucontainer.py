"""fmu-manipulation-toolbox 2.x: the three FMUs nested in one FMU Container, run by FMPy.

``fmucontainer`` builds an FMI 2.0 co-simulation FMU (C code of its own) that imports the
embedded FMUs and steps them at a fixed step.  Here it reads the SSP that ``export_ssp``
writes (``Assembly`` on the ``.ssp``: the FMUs and the 21 connections), and FMPy simulates
the container at 0.01 s, fast Scenario III.

What the SSP reader leaves out, and the test adds through the toolbox's own API
    It exposes no output of the container (an SSP gives it only the internal links), so every
    output of every FMU is exposed as ``<role>.<variable>``, the names of our results.  It
    ignores the SSD's ParameterBindings, so they are given as the embedded FMUs' start values
    (for Scenario III they equal the FMUs' defaults anyway).

Coupling and row alignment
    In its default (parallel, one thread) mode the container sets every FMU's inputs from the
    outputs of the previous step, then steps every FMU, then reads the outputs: Jacobi, so it
    is compared with our master's ``coupling="jacobi"`` run.  It initializes the FMUs in the
    SSD's order (sources first: plant, planner, controller), passing outputs on as it goes,
    so at step 0 every FMU reads the others' outputs after initialization, as in our master.
    No row shift: FMPy's row k (time k * 0.01) is our row k.  As with libcosim and ecos, row 0
    of the controller's position estimates is ours too: the controller primes them from the
    plant's outputs in initialization mode (the rig's ``x0``), where our master has given it
    no input yet, and its ``x_meas`` starts at that ``x0``.

Tolerance
    Every other value agrees bit for bit: the container hands each FMU exactly h = 0.01.  The
    comparison allows the general interop bound of ``tests.helpers.interop`` (1e-9) per value, and
    then asserts the measured worst difference, 0.
"""
import subprocess
import sys
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np
import pytest

from orchestration.cosim.master import Master
from orchestration.crane.scenarios import paper_case
from orchestration.interop.ssp import NS, export_ssp
from tests.helpers.catalogue import KEYS
from tests.helpers.interop import TOLERANCE, initialization_outputs

try:
    from fmu_manipulation_toolbox.assembly import Assembly
except ImportError as err:  # pragma: no cover - in the project's `test` extra
    pytest.skip(f"fmu-manipulation-toolbox is not installed ({err}); pip install 'fmu-manipulation-toolbox>=2,<3'",
                allow_module_level=True)

pytestmark = pytest.mark.interop

STEP = 0.01


def read_ssd(ssp):
    """({component: FMU file name}, {component: {parameter: value text}}, stop time) of an SSP."""
    with zipfile.ZipFile(ssp) as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
    sources, bindings = {}, {}
    for comp in root.findall("ssd:System/ssd:Elements/ssd:Component", NS):
        name = comp.get("name")
        sources[name] = Path(comp.get("source")).name
        for p in comp.findall("ssd:ParameterBindings/ssd:ParameterBinding/ssd:ParameterValues/"
                              "ssv:ParameterSet/ssv:Parameters/ssv:Parameter", NS):
            bindings.setdefault(name, {})[p.get("name")] = list(p)[0].get("value")
    stop = float(root.find("ssd:DefaultExperiment", NS).get("stopTime"))
    return sources, bindings, stop


def build_container(ssp, outputs):
    """Build ``<ssp stem>.fmu`` next to ``ssp`` from it; expose ``outputs`` ({component: [names]})."""
    from fmu_manipulation_toolbox.assembly import AssemblyError
    from fmu_manipulation_toolbox.container import FMUContainerError

    ssp = Path(ssp)
    sources, bindings, _ = read_ssd(ssp)
    try:
        assembly = Assembly(ssp.name, default_step_size=STEP, fmu_directory=ssp.parent)
        node = assembly.root
        # the reader names each embedded FMU "<stem>.dir/<file name>"
        embedded = {Path(name).name: name for name in node.fmu_names_list}
        for component, variables in outputs.items():
            for variable in variables:
                node.add_output(embedded[sources[component]], variable, f"{component}.{variable}")
        for component, values in bindings.items():
            for parameter, value in values.items():
                node.add_start_value(embedded[sources[component]], parameter, value)
        assembly.make_fmu()
    except (AssemblyError, FMUContainerError) as err:
        pytest.fail(f"fmucontainer cannot build a container from {ssp.name}: {err}")
    return ssp.with_suffix(".fmu")


@pytest.fixture(scope="module")
def runs(fmus, tmp_path_factory):
    from fmpy import read_model_description, simulate_fmu

    cfg = paper_case("fast", "III", fmus=fmus, coupling="jacobi")
    ours = Master(cfg).run()
    ssp = export_ssp(cfg, tmp_path_factory.mktemp("fmucontainer") / "crane.ssp")
    outputs = {comp: [v.name for v in read_model_description(str(path)).modelVariables if v.causality == "output"]
               for comp, path in cfg.components.items()}
    container = build_container(ssp, outputs)
    with zipfile.ZipFile(container) as z:
        if not any(n.startswith("binaries/linux64/") for n in z.namelist()) and sys.platform.startswith("linux"):
            pytest.skip("this fmu-manipulation-toolbox ships no Linux container binary")
    _, _, stop = read_ssd(ssp)
    messages = []
    result = simulate_fmu(str(container), stop_time=stop, step_size=STEP, output_interval=STEP,
                          output=list(ours.columns), logger=lambda *args: messages.append(args))
    return ours, result, container, messages


def test_the_container_embeds_the_three_fmus_sources_first(runs):
    _, _, container, _ = runs
    with zipfile.ZipFile(container) as z:
        description = ET.fromstring(z.read("modelDescription.xml")).get("description")
    # the order the SSD lists the components in, which the container initializes them in
    assert description == "FMUContainer with CranePlant.fmu, CranePlanner.fmu, CraneController.fmu"


def test_the_container_runs_the_whole_plan(runs):
    ours, result, _, _ = runs
    assert len(result) == ours.data.shape[0]
    assert np.max(np.abs(result["time"] - ours.time)) < 1e-9
    assert result["planner.finished"][-1]


def test_no_embedded_fmu_refused_anything(runs, fmus):
    """The container forwards its FMUs' log lines as "<file name>: <message>"; ours log only refusals."""
    _, _, _, messages = runs
    names = tuple(f"{Path(path).name}:".encode() for path in fmus.values())
    refused = [m[4].decode(errors="replace") for m in messages if m[4].startswith(names)]
    assert not refused, refused


def test_every_output_every_step_as_our_jacobi_master(runs, fmus):
    ours, result, _, _ = runs
    special = initialization_outputs(fmus)
    worst = 0.0
    for j, column in enumerate(ours.columns):
        first = 1 if column in special else 0
        theirs = np.asarray(result[column], dtype=float)
        diff = float(np.max(np.abs(theirs[first:] - ours.data[first:, j])))
        assert diff <= TOLERANCE, f"{column}: the container differs from our Jacobi master by {diff:.3g}"
        worst = max(worst, diff)
    assert worst == 0.0      # exact h, the same Jacobi data flow
    for column, (mine, init_mode) in special.items():
        j = ours.columns.index(column)
        assert ours.data[0, j] == mine and result[column][0] == init_mode


@pytest.mark.parametrize("role", KEYS)
def test_fmutool_check_finds_nothing(build, role):
    fmutool = Path(sys.executable).parent / "fmutool"
    if not fmutool.exists():
        pytest.skip(f"no fmutool next to {sys.executable}")
    done = subprocess.run([str(fmutool), "-input", str(build(role)), "-check"],
                          capture_output=True, text=True, timeout=300)
    log = done.stdout + done.stderr
    assert done.returncode == 0, log
    assert "This FMU seems to be compliant with FMI-2.0." in log, log
    assert "No semantic error against the FMI-2 standard." in log, log
    assert "ERROR" not in log and "WARNING" not in log, log
