"""SSP 1.0 export and run: schema-valid, same results as the direct run, swap by editing the SSD."""
import zipfile
from xml.etree import ElementTree as ET

import numpy as np
import pytest
from fmpy.ssp.ssd import read_ssd

from orchestration.cosim.errors import ConfigError
from orchestration.cosim.master import Master
from orchestration.crane.scenarios import paper_case
from orchestration.interop.ssp import NS, SspSystem, export_ssp
from tests.helpers.fakes import build_fake_plant


@pytest.fixture(scope="module")
def ssp(fmus, tmp_path_factory):
    return export_ssp(paper_case("fast", "III", fmus=fmus), tmp_path_factory.mktemp("ssp") / "crane.ssp",
                      name="fast-III")


def _ssd(path):
    with zipfile.ZipFile(path) as z:
        return ET.fromstring(z.read("SystemStructure.ssd"))


def test_ssp_validates_and_describes_the_system(ssp):
    read_ssd(str(ssp), validate=True)
    root = _ssd(ssp)
    comps = root.findall("ssd:System/ssd:Elements/ssd:Component", NS)
    # sources first, for hosts that initialize in document order: the plant's measurements come
    # from its state, the planner's references from its parameters, the controller needs both
    assert [c.get("name") for c in comps] == ["plant", "planner", "controller"]
    assert {c.get("source") for c in comps} == {"resources/CranePlanner.fmu", "resources/CraneController.fmu",
                                                "resources/CranePlant.fmu"}
    with zipfile.ZipFile(ssp) as z:
        assert {"resources/CranePlanner.fmu", "resources/CraneController.fmu", "resources/CranePlant.fmu"} <= set(z.namelist())
    assert len(root.findall("ssd:System/ssd:Connections/ssd:Connection", NS)) == 21
    plant = comps[0]
    u_x = plant.find("ssd:Connectors/ssd:Connector[@name='u_x']", NS)
    assert u_x.get("kind") == "input" and u_x.find("ssc:Real", NS).get("unit") == "V"
    # the scenario's bindings, with the plant's start resolved from the planner
    values = {p.get("name"): p[0].get("value") for p in
              plant.findall("ssd:ParameterBindings/ssd:ParameterBinding/ssd:ParameterValues/ssv:ParameterSet/"
                            "ssv:Parameters/ssv:Parameter", NS)}
    assert float(values["x0"]) == 0.05 and float(values["l0"]) == 0.2
    experiment = root.find("ssd:DefaultExperiment", NS)
    assert float(experiment.get("stopTime")) == 54.0
    assert root.find("ssd:Units/ssc:Unit[@name='V']", NS) is not None


def test_running_the_ssp_equals_the_direct_run(ssp, fmus):
    direct = Master(paper_case("fast", "III", fmus=fmus)).run()
    with SspSystem(ssp) as system:
        assert system.config.stop_time == 54.0 and system.config.step_size == 0.01
        from_ssp = Master(system.config).run()
    assert from_ssp.columns == direct.columns
    assert np.array_equal(from_ssp.data, direct.data)


def _edited(ssp, tmp_path, edit, extra_files=()):
    """A copy of ``ssp`` whose SSD went through ``edit(root)``."""
    root = _ssd(ssp)
    edit(root)
    out = tmp_path / "edited.ssp"
    with zipfile.ZipFile(ssp) as src, zipfile.ZipFile(out, "w") as dst:
        for name in src.namelist():
            if name != "SystemStructure.ssd":
                dst.writestr(name, src.read(name))
        dst.writestr("SystemStructure.ssd", ET.tostring(root, xml_declaration=True, encoding="UTF-8"))
        for arcname, path in extra_files:
            dst.write(path, arcname)
    return out


def test_swapping_a_component_is_an_edit_of_the_ssd(ssp, tmp_path):
    fake = build_fake_plant(tmp_path, "sspmv", units={"u_x": "mV"})

    def point_plant_to_fake(root):
        comp = root.find("ssd:System/ssd:Elements/ssd:Component[@name='plant']", NS)
        comp.set("source", "resources/FakePlantSspmv.fmu")

    edited = _edited(ssp, tmp_path, point_plant_to_fake, [("resources/FakePlantSspmv.fmu", fake)])
    with SspSystem(edited) as system:
        assert system.config.components["plant"].name == "FakePlantSspmv.fmu"
        with pytest.raises(ConfigError, match=r"unit mismatch: controller.u_x \[V\] feeds plant.u_x \[mV\]"):
            Master(system.config)


def test_a_connection_to_a_missing_connector_is_named(ssp, tmp_path):
    def rename(root):
        for c in root.findall("ssd:System/ssd:Connections/ssd:Connection", NS):
            if c.get("startConnector") == "theta_x_meas":
                c.set("startConnector", "theta_x_measured")

    with SspSystem(_edited(ssp, tmp_path, rename)) as system:
        with pytest.raises(ConfigError, match="has no output 'theta_x_measured'"):
            Master(system.config)


def test_a_connection_to_a_system_connector_is_refused_by_name(ssp, tmp_path):
    # SSP allows a connection to the system's own connectors (no startElement); ours have none
    def to_the_system(root):
        next(iter(root.findall("ssd:System/ssd:Connections/ssd:Connection", NS))).attrib.pop("startElement")

    with pytest.raises(ConfigError, match="edited.ssp: Connection without the attribute 'startElement'"):
        SspSystem(_edited(ssp, tmp_path, to_the_system))


@pytest.mark.parametrize("entry", ["../outside.txt", "/tmp/absolute.txt", "resources/../../up.txt"])
def test_archive_entries_outside_the_target_are_refused(tmp_path, entry):
    bad = tmp_path / "bad.ssp"
    with zipfile.ZipFile(bad, "w") as z:
        z.writestr("SystemStructure.ssd", "<x/>")
        z.writestr(entry, "escape")
    with pytest.raises(ConfigError, match="refusing archive entry"):
        SspSystem(bad, validate=False)
    assert not (tmp_path.parent / "outside.txt").exists()


def test_an_invalid_ssd_is_refused(tmp_path):
    bad = tmp_path / "bad.ssp"
    with zipfile.ZipFile(bad, "w") as z:
        z.writestr("SystemStructure.ssd", "<ssd:SystemStructureDescription xmlns:ssd="
                   "'http://ssp-standard.org/SSP1/SystemStructureDescription' version='1.0' name='x'/>")
    with pytest.raises(ConfigError, match="not a valid SSP 1.0 system"):
        SspSystem(bad)
