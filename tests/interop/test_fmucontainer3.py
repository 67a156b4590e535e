"""fmu-manipulation-toolbox's FMU container nests the FMI 3.0 builds, built from the SSP of
``crane export-ssp --fmu-dir fmus/fmi3`` as an FMI 3.0 container (``make_fmu(fmi_version=3)``:
an FMI 2.0 container cannot expose the planner's Boolean ``finished`` of an FMI 3.0 FMU).  FMPy runs it, and every output at every step is our
Jacobi run's, as for the FMI 2.0 builds (``test_fmucontainer.py``, whose helpers this uses)."""
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

from orchestration.cosim.master import Master
from orchestration.crane.scenarios import ROLES, paper_case
from orchestration.interop.ssp import export_ssp
from tests.interop.test_fmucontainer import STEP, read_ssd

pytestmark = pytest.mark.interop


def build_container3(ssp: Path, outputs: dict) -> Path:
    """``<ssp stem>.fmu`` next to ``ssp``, an FMI 3.0 container exposing ``outputs`` ({component: [names]})
    and carrying the SSD's parameter bindings as start values."""
    from fmu_manipulation_toolbox.assembly import Assembly

    sources, bindings, _ = read_ssd(ssp)
    assembly = Assembly(ssp.name, default_step_size=STEP, fmu_directory=ssp.parent)
    node = assembly.root
    embedded = {Path(name).name: name for name in node.fmu_names_list}
    for component, variables in outputs.items():
        for variable in variables:
            node.add_output(embedded[sources[component]], variable, f"{component}.{variable}")
    for component, values in bindings.items():
        for parameter, value in values.items():
            node.add_start_value(embedded[sources[component]], parameter, value)
    assembly.make_fmu(fmi_version=3)
    return ssp.with_suffix(".fmu")


def test_the_container_of_fmi3_builds_runs_as_our_jacobi_master(build3, fmus, tmp_path):
    fmus3 = {role: build3(role) for role in ROLES}
    cfg = paper_case("fast", "III", fmus=fmus3, coupling="jacobi")
    ours = Master(cfg).run()
    ssp = export_ssp(cfg, tmp_path / "crane3.ssp")
    outputs = {comp: [v.name for v in read_model_description(str(path)).modelVariables if v.causality == "output"]
               for comp, path in cfg.components.items()}
    container = build_container3(ssp, outputs)
    with zipfile.ZipFile(container) as z:
        inside = [n for n in z.namelist() if n.endswith("modelDescription.xml") and n != "modelDescription.xml"]
        assert len(inside) == 3
        assert all(b'fmiVersion="3.0"' in z.read(n) for n in inside), inside
    assert read_model_description(str(container)).fmiVersion == "3.0"
    _, _, stop = read_ssd(ssp)
    messages = []
    result = simulate_fmu(str(container), stop_time=stop, step_size=STEP, output_interval=STEP,
                          output=list(ours.columns), logger=lambda *args: messages.append(args))
    assert len(result) == ours.data.shape[0]
    assert result["planner.finished"][-1]
    names = tuple(f"{Path(path).name}:".encode() for path in fmus3.values())
    # (FMI 3.0's logger: the message is its last argument)
    assert not [m[-1] for m in messages if m[-1].startswith(names)]    # no embedded FMU refused anything
    for j, column in enumerate(ours.columns):
        assert np.array_equal(np.asarray(result[column], dtype=float), ours.data[:, j]), column
    fmi2 = Master(paper_case("fast", "III", fmus=fmus, coupling="jacobi")).run()
    assert np.array_equal(fmi2.data, ours.data)
