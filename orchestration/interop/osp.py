"""The crane system as an ``OspSystemStructure.xml``: the Open Simulation Platform's configuration.

libcosim (``CosimExecution.from_osp_config_file``) and the other OSP tools read it.  It names
each component's FMU by its absolute path (nothing is copied), holds the scenario's parameters
with the initial-state links resolved as ``InitialValues``, the connections our master makes,
and the fixed base step.  The format is libcosim's ``OspSystemStructure.xsd`` (version 0.1),
which libcosim validates the file against when it loads it.
"""
from __future__ import annotations

from pathlib import Path
from typing import Optional
from xml.etree import ElementTree as ET

from orchestration.cosim.config import SystemConfig
from orchestration.cosim.master import Master
from orchestration.interop.ssp import resolved_parameters, value_text
from orchestration.store import files

__all__ = ["OSP_NS", "system_structure", "export_osp"]

OSP_NS = "http://opensimulationplatform.com/MSMI/OSPSystemStructure"


def system_structure(cfg: SystemConfig, resolved: Optional[tuple[dict, float]] = None) -> ET.Element:
    """The ``OspSystemStructure`` element of ``cfg``.

    Parameters
    ----------
    cfg : SystemConfig
        The system; its FMUs are referenced by absolute path.
    resolved : (parameters, stop time), optional
        What :func:`orchestration.interop.ssp.resolved_parameters` returns for ``cfg``, if the caller
        already has it (it initializes every component once).

    Returns
    -------
    xml.etree.ElementTree.Element
    """
    master = Master(cfg)
    params, stop = resolved if resolved is not None else resolved_parameters(cfg, master)
    q = str   # unqualified tags in the default namespace, as in libcosim's own examples
    root = ET.Element("OspSystemStructure", {"xmlns": OSP_NS, "version": "0.1"})
    ET.SubElement(root, q("StartTime")).text = repr(float(cfg.start_time))
    ET.SubElement(root, q("EndTime")).text = repr(float(stop))
    ET.SubElement(root, q("BaseStepSize")).text = repr(float(cfg.step_size))
    ET.SubElement(root, q("Algorithm")).text = "fixedStep"
    simulators = ET.SubElement(root, q("Simulators"))
    for info in master.infos:
        sim = ET.SubElement(simulators, q("Simulator"), {
            "name": info.name, "source": str(Path(info.path).resolve()), "stepSize": repr(float(cfg.step_size))})
        initial = ET.SubElement(sim, q("InitialValues"))
        for name, value in params.get(info.name, {}).items():
            var = info.variable(name)
            node = ET.SubElement(initial, q("InitialValue"), {"variable": var.name})   # the FMU's own name
            ET.SubElement(node, q(var.type), {"value": value_text(var.type, value)})
    connections = ET.SubElement(root, q("Connections"))
    for c in master.connections:
        conn = ET.SubElement(connections, q("VariableConnection"))
        ET.SubElement(conn, q("Variable"), {"simulator": c.source.component, "name": c.source.name})
        ET.SubElement(conn, q("Variable"), {"simulator": c.target.component, "name": c.target.name})
    return root


def export_osp(cfg: SystemConfig, path: str | Path, resolved: Optional[tuple[dict, float]] = None) -> Path:
    """Write ``cfg`` as an OspSystemStructure.xml at ``path`` (temporary name, renamed when complete).

    Parameters
    ----------
    cfg : SystemConfig
        The system.
    path : str or Path
        The file to write.
    resolved : (parameters, stop time), optional
        See :func:`system_structure`.

    Returns
    -------
    Path
        ``path``.
    """
    path = Path(path)
    root = system_structure(cfg, resolved)
    ET.indent(root)
    xml = ET.tostring(root, encoding="UTF-8", xml_declaration=True)
    path.parent.mkdir(parents=True, exist_ok=True)
    return files.write_bytes(path, xml)
