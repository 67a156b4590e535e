"""libcosim (OSP) runs the same system as our master: fast Scenario III, all three FMUs.

libcosim's fixed-step algorithm is Jacobi: every FMU steps on the outputs of the previous
step.  Its results are compared with our master's ``coupling="jacobi"`` run, every output at
every step, within 1e-9.

Aligning the initial output transfer
    No row shift is needed.  libcosim passes outputs to inputs during initialization mode
    and once more after every FMU has left it, so at step 0 every FMU reads the others'
    outputs after initialization, as with our master: row k of libcosim is row k of ours.
    Row 0 of the outputs an FMU computes *at* initialization from its inputs could differ:
    our master sets no input before exitInitializationMode (the controller sees its inputs'
    start values), libcosim sets the plant's initialization-mode outputs (the default rig's
    state).  The controller's inputs start at the plant's initial outputs, so its row-0
    position estimates ``x_est``/``y_est`` agree too (``initialization_outputs`` lists the
    columns that would differ: none).

The residual (about 3e-14)
    libcosim keeps time in integer nanoseconds and hands each FMU the step size as the
    difference of two converted time points, ``t_k+1 - t_k`` in double precision, which
    differs from 0.01 by up to 5e-15 in most steps.  The plant integrates with that step;
    the rounding accumulates to a few 1e-14 in the plant's states.  (ecos passes exactly
    0.01 and agrees bit for bit, see ``test_ecos.py``.)
"""
import json
import zipfile
from dataclasses import replace
from xml.etree import ElementTree as ET

import numpy as np
import pytest

from orchestration.cosim.config import Schedule
from orchestration.cosim.errors import ConfigError, SimulationError
from orchestration.cosim.master import Master
from orchestration.crane.scenarios import paper_case
from orchestration.interop.libcosim import LibcosimMaster
from orchestration.interop.osp import OSP_NS, export_osp
from orchestration.interop.ssp import export_ssp, resolved_parameters
from orchestration.store.folder import read_csv
from tests.helpers.cli import crane, fmu_args
from tests.helpers.interop import TOLERANCE, initialization_outputs

pytestmark = pytest.mark.interop


@pytest.fixture(scope="module")
def config(fmus):
    return paper_case("fast", "III", fmus=fmus, coupling="jacobi")


@pytest.fixture(scope="module")
def jacobi(config):
    return Master(config).run()


@pytest.fixture(scope="module")
def from_ssp(config):
    return LibcosimMaster(config, source="ssp").run()


@pytest.fixture(scope="module")
def from_osp(config):
    return LibcosimMaster(config, source="osp").run()


def test_same_columns_rows_and_times(jacobi, from_ssp):
    assert from_ssp.complete and from_ssp.steps == jacobi.steps == 5400
    assert sorted(from_ssp.columns) == sorted(jacobi.columns)
    assert from_ssp.data.shape == jacobi.data.shape
    np.testing.assert_array_equal(from_ssp.time, jacobi.time)
    assert from_ssp.meta["coupling"] == "jacobi" and from_ssp.meta["step_size"] == 0.01
    assert set(from_ssp.meta["components"]) == {"planner", "controller", "plant"}


def test_every_output_every_step_within_1e_9(jacobi, from_ssp, fmus):
    special = initialization_outputs(fmus)
    worst = 0.0
    for column in jacobi.columns:
        ours, theirs = jacobi[column], from_ssp[column]
        first = 1 if column in special else 0
        diff = float(np.max(np.abs(ours[first:] - theirs[first:])))
        assert diff <= TOLERANCE, f"{column}: libcosim differs from our Jacobi master by {diff:.3g}"
        worst = max(worst, diff)
    # the residual is the step-size rounding described above, not an exact match and not more
    assert 0.0 < worst < 1e-12


def test_row_zero_differs_only_where_initialization_inputs_differ(jacobi, from_ssp, fmus):
    special = initialization_outputs(fmus)
    differing = {c for c in jacobi.columns if jacobi[c][0] != from_ssp[c][0]}
    assert differing == set(special)
    for column, (ours, libcosim) in special.items():
        assert jacobi[column][0] == ours and from_ssp[column][0] == libcosim
        assert jacobi[column][1] == from_ssp[column][1]     # the observers restart from the first sample


def test_osp_file_gives_the_ssp_results(from_ssp, from_osp):
    assert from_osp.columns == from_ssp.columns
    np.testing.assert_array_equal(from_osp.data, from_ssp.data)


def test_libcosim_reads_the_step_size_annotation(config, tmp_path):
    """libcosim takes the step from the SSD's osp:FixedStepAlgorithm: a changed value changes its step."""
    from libcosimpy.CosimExecution import CosimExecution

    path = export_ssp(config, tmp_path / "crane.ssp")
    with zipfile.ZipFile(path) as z:
        files = {n: z.read(n) for n in z.namelist()}
    ssd = files["SystemStructure.ssd"].decode()
    assert 'baseStepSize="0.01"' in ssd
    files["SystemStructure.ssd"] = ssd.replace('baseStepSize="0.01"', 'baseStepSize="0.02"').encode()
    edited = tmp_path / "edited.ssp"
    with zipfile.ZipFile(edited, "w") as z:
        for name, data in files.items():
            z.writestr(name, data)
    for archive, step_ns in ((path, 10_000_000), (edited, 20_000_000)):
        execution = CosimExecution.from_ssp_file(str(archive))
        assert execution.step(1)
        assert execution.status().current_time == step_ns
        del execution


def test_osp_file_holds_the_resolved_system(config, tmp_path):
    path = export_osp(config, tmp_path / "OspSystemStructure.xml")
    root = ET.parse(path).getroot()
    ns = {"o": OSP_NS}
    assert root.tag == f"{{{OSP_NS}}}OspSystemStructure"
    assert float(root.find("o:BaseStepSize", ns).text) == config.step_size
    params, stop = resolved_parameters(config)
    assert float(root.find("o:EndTime", ns).text) == stop
    written = {}
    for sim in root.findall("o:Simulators/o:Simulator", ns):
        assert sim.get("source") == str(config.components[sim.get("name")].resolve())
        for iv in sim.findall("o:InitialValues/o:InitialValue", ns):
            written.setdefault(sim.get("name"), {})[iv.get("variable")] = iv[0].get("value")
    expected = {comp: {name: ("true" if v is True else "false" if v is False else repr(v) if isinstance(v, float)
                              else str(v)) for name, v in values.items()} for comp, values in params.items()}
    assert written == expected
    assert written["plant"]["x0"] == repr(params["plant"]["x0"])    # the planner's start, resolved
    connections = {(a.get("simulator"), a.get("name"), b.get("simulator"), b.get("name"))
                   for a, b in (c.findall("o:Variable", ns) for c in root.findall("o:Connections/o:VariableConnection", ns))}
    assert connections == {(c.source.component, c.source.name, c.target.component, c.target.name)
                           for c in Master(config).connections}


def test_schedules_reach_libcosim_as_in_our_master(config):
    cfg = replace(config, stop_time=12.0, schedules=[
        Schedule("plant.f_wind_x", [0.0, 5.0, 5.5], [0.0, 0.7, 0.0]), Schedule("plant.f_wind_y", [0.0], [0.2])])
    ours, theirs = Master(cfg).run(), LibcosimMaster(cfg).run()
    assert theirs.steps == ours.steps == 1200
    for column in ours.columns:
        assert np.max(np.abs(ours[column][1:] - theirs[column][1:])) <= TOLERANCE, column
    # the wind moved the load: a schedule that did nothing would also agree
    calm = Master(replace(cfg, schedules=[])).run()
    assert np.max(np.abs(calm["plant.theta_y"] - theirs["plant.theta_y"])) > 1e-4


def test_component_failure_is_a_simulation_error_with_partial_results(config):
    gust = replace(config, stop_time=5.0, schedules=[Schedule("plant.f_wind_x", [1.0], [60.0])])
    with pytest.raises(SimulationError) as ours:
        Master(gust).run()
    with pytest.raises(SimulationError) as theirs:
        LibcosimMaster(gust).run()
    err = theirs.value
    assert (err.component, err.function, err.status) == ("plant", "fmi2DoStep", 3)
    assert err.time == pytest.approx(ours.value.time) and "theta_x" in err.log
    assert err.log == ours.value.log
    partial = err.results
    assert not partial.complete and partial.steps == ours.value.results.steps
    assert sorted(partial.columns) == sorted(ours.value.results.columns)
    for column in partial.columns:
        assert np.max(np.abs(partial[column][1:] - ours.value.results[column][1:])) <= TOLERANCE, column


def test_bad_configuration_is_a_config_error(config):
    with pytest.raises(ConfigError, match="nanoseconds"):
        LibcosimMaster(replace(config, step_size=0.01 + 1e-12))
    with pytest.raises(ConfigError, match="source"):
        LibcosimMaster(config, source="fmu")
    with pytest.raises(ConfigError, match=r"stop_time = 0 s is outside its valid range \[0.01, 1e\+06\] s"):
        LibcosimMaster(replace(config, stop_time=0.0))


def test_crane_run_engine_libcosim_writes_results_and_metrics(fmus, jacobi, tmp_path):
    out = tmp_path / "fast-III"
    code, stdout, stderr = crane("run", "--engine", "libcosim", "--no-figures", "--out", out, *fmu_args(fmus))
    assert code == 0, stderr
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["engine"] == "libcosim" and metrics["coupling"] == "jacobi" and metrics["steps"] == 5400
    assert len(metrics["transitions"]) == 6
    results = read_csv(out / "results.csv")
    assert sorted(results.columns) == sorted(jacobi.columns)
    special = initialization_outputs(fmus)
    for column in jacobi.columns:
        assert np.max(np.abs(results[column][1:] - jacobi[column][1:])) <= TOLERANCE, column
        if column not in special:
            assert results[column][0] == jacobi[column][0], column


def test_crane_export_osp_runs_in_libcosim(fmus, tmp_path):
    from libcosimpy.CosimExecution import CosimExecution

    path = tmp_path / "OspSystemStructure.xml"
    code, stdout, stderr = crane("export-osp", "--out", path, *fmu_args(fmus))
    assert code == 0, stderr
    assert stdout.strip() == str(path)
    execution = CosimExecution.from_osp_config_file(str(path))
    assert sorted(s.name.decode() for s in execution.slave_infos()) == ["controller", "planner", "plant"]
    assert execution.step(100)
    assert execution.status().current_time == 1_000_000_000


def test_an_input_the_controller_cannot_use_is_refused_in_its_first_step_not_an_abort(fmus, tmp_path):
    """A plant whose outputs stay 0 (l_meas = 0, which the controller cannot compute with).

    libcosim passes that 0 on in initialization mode; the controller accepts any input there (as
    FMI hosts that set inputs before their sources initialize need) and refuses it in the step
    that must use it.  Run in a subprocess all the same, so that a regression that lets libcosim
    abort cannot take the test session down.
    """
    from tests.helpers.fakes import build_fake_plant

    fake = build_fake_plant(tmp_path, "zeros", doc="a plant whose outputs stay at their start values")
    code, stdout, stderr = crane("run", "--engine", "libcosim", "--no-figures", "--out", tmp_path / "o",
                                 *fmu_args({**fmus, "plant": fake}))
    assert code == 1, (code, stderr)
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    assert lines[0] == ("crane: error: controller failed at t = 0.00 s (fmi2DoStep -> error): t = 0 s: doStep "
                        "refused, nothing changed: l_meas = 0 is outside its valid range (0, inf) m (set a valid "
                        "value and repeat the step)")
