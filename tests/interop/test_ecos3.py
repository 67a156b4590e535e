"""ecos runs the SSP of the FMI 3.0 builds: in-process (``ecospy``) and as the command-line tool in
a process without Python, whose FMUs start the recorded Python themselves (the FMI 3.0 status
shim, as the FMI 2.0 one).  Both agree with our Jacobi master, as for the FMI 2.0 builds
(``test_ecos.py``, whose helpers this uses)."""
import zipfile
from xml.etree import ElementTree as ET

import numpy as np
import pytest
from fmpy import read_model_description

from orchestration.cosim.fmi3 import TYPES
from orchestration.cosim.master import Master
from orchestration.crane.scenarios import ROLES, paper_case
from orchestration.interop.ssp import SSD, export_ssp
from tests.interop.test_ecos import ecos_cli, printed, read_ecos_csv, run_ecos, run_ecos_cli

pytestmark = pytest.mark.interop
#: test_ecos.py's fixture of the ecos executable, used here by its name
__all__ = ["ecos_cli"]


@pytest.fixture(scope="module")
def exported3(build3, fmus, tmp_path_factory):
    """(our Jacobi run of the FMI 3.0 builds, the SSP, its stop time, {column: core type}, our
    Jacobi run of the FMI 2.0 builds)."""
    fmus3 = {role: build3(role) for role in ROLES}
    cfg = paper_case("fast", "III", fmus=fmus3, coupling="jacobi")
    ours = Master(cfg).run()
    ssp = export_ssp(cfg, tmp_path_factory.mktemp("ecos3") / "crane3.ssp")
    with zipfile.ZipFile(ssp) as z:
        stop = float(ET.fromstring(z.read("SystemStructure.ssd")).find(f"{{{SSD}}}DefaultExperiment").get("stopTime"))
        assert {n for n in z.namelist() if n.endswith(".fmu")} == {f"resources/{p.name}" for p in fmus3.values()}
    types = {f"{comp}.{v.name}": TYPES[v.type] for comp, path in cfg.components.items()
             for v in read_model_description(str(path)).modelVariables if v.causality == "output"}
    fmi2 = Master(paper_case("fast", "III", fmus=fmus, coupling="jacobi")).run()
    return ours, ssp, stop, types, fmi2


def test_ecospy_runs_the_fmi3_ssp_as_our_jacobi_master(exported3, tmp_path):
    ours, ssp, stop, types, fmi2 = exported3
    assert np.array_equal(ours.data, fmi2.data)
    with pytest.MonkeyPatch.context() as env:
        env.setenv("TMPDIR", str(tmp_path))
        times, rows = run_ecos(ssp, ours.columns, types, int(round(stop / 0.01)))
    assert rows.shape == ours.data.shape
    assert np.max(np.abs(times - ours.time)) < 1e-9
    assert rows[-1, ours.columns.index("planner.finished")] == 1.0
    assert np.array_equal(rows, ours.data)          # every output, every step, row 0 included


def test_ecos_cli_starts_python_for_the_fmi3_fmus_and_prints_our_run(exported3, ecos_cli, tmp_path):
    ours, ssp, stop, types, _ = exported3
    done, table = run_ecos_cli(ecos_cli, ssp, stop, tmp_path)
    assert done.returncode == 0, f"ecos exited with {done.returncode}: {done.stderr[-2000:]}"
    assert "Fatal" not in done.stdout + done.stderr
    header, rows = read_ecos_csv(table)
    assert len(rows) == ours.data.shape[0]
    for j, column in enumerate(ours.columns):
        i = header.index(column)
        expected = [printed(value, types[column]) for value in ours.data[:, j]]
        assert [r[i] for r in rows] == expected, column
