"""SSP 1.0: export the crane system as a ``.ssp`` archive, and run one.

The archive holds ``SystemStructure.ssd`` (components with typed, unit-carrying connectors,
the connections, the scenario's parameter bindings, the default experiment) and the FMUs
under ``resources/``.  Swapping a component is an edit of the SSD: point a Component's
``source`` to another FMU with the same connector names.

The step size is not part of SSP 1.0's ``DefaultExperiment``; it is written as an annotation
that libcosim understands (``com.opensimulationplatform``, ``osp:FixedStepAlgorithm``) and
that this module reads back.
"""
from __future__ import annotations

import shutil
import zipfile
from pathlib import Path
from typing import Any, Optional
from xml.etree import ElementTree as ET

from fmpy.ssp.ssd import read_ssd

from cranefmi import contract
from orchestration.cosim.archive import safe_extract
from orchestration.cosim.config import SystemConfig
from orchestration.cosim.errors import ConfigError
from orchestration.cosim.master import Master
from orchestration.cosim.system import safe_name
from orchestration.crane.rules import CRANE_RULES
from orchestration.store import files

__all__ = ["SSD", "SSC", "SSV", "OSP", "NS", "OSP_ANNOTATION", "FMU_TYPE", "value_text", "sources_first",
           "resolved_parameters", "system_description", "export_ssp", "SspSystem"]

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
OSP = "http://opensimulationplatform.com/SSP/OSPAnnotations"
NS = {"ssd": SSD, "ssc": SSC, "ssv": SSV, "osp": OSP}
OSP_ANNOTATION = "com.opensimulationplatform"
FMU_TYPE = "application/x-fmu-sharedlibrary"

for _prefix, _uri in NS.items():
    ET.register_namespace(_prefix, _uri)


def _q(prefix: str, tag: str) -> str:
    return f"{{{NS[prefix]}}}{tag}"


def value_text(kind: str, value: Any) -> str:
    """A parameter value as SSP and OSP write it: ``true``/``false``, an integer, or a float's repr."""
    if kind == "Boolean":
        return "true" if value else "false"
    if kind == "Integer":
        return str(int(value))
    return repr(float(value))


def sources_first(infos: list) -> list:
    """Components in the order a host that initializes one after the other needs.

    Roles follow :data:`cranefmi.contract.SOURCES_FIRST` (the plant's measurements come from
    its state, the planner's references from its parameters, the controller needs both);
    other components keep their place after them.
    """
    rank = {role: i for i, role in enumerate(contract.SOURCES_FIRST)}
    return sorted(infos, key=lambda c: rank.get(c.role, len(rank)))


def resolved_parameters(cfg: SystemConfig, master: Optional[Master] = None) -> tuple[dict[str, dict], float]:
    """Every parameter value the run sets, initial-state links resolved, and the stop time.

    This initializes every component once; ``master`` is ``Master(cfg)`` if the caller has one.
    """
    master = master if master is not None else Master(cfg)
    linked, estimate = master.initial_values()
    params = {name: dict(values) for name, values in master.parameters.items()}
    for comp, values in linked.items():
        for name, value in values.items():
            params.setdefault(comp, {}).setdefault(name, value)
    stop = master.stop_time if master.stop_time is not None else estimate
    if stop is None:
        raise ConfigError("the system has no stop time to export (no stop_time, no stop estimate)")
    return params, float(stop)


def system_description(cfg: SystemConfig, name: str, sources: dict[str, str],
                       resolved: Optional[tuple[dict, float]] = None) -> ET.Element:
    """The ``SystemStructureDescription`` element of ``cfg``; ``sources`` maps component -> FMU path in the archive.

    ``resolved`` is what :func:`resolved_parameters` returns for ``cfg``, if the caller has it.
    """
    master = Master(cfg)
    params, stop = resolved if resolved is not None else resolved_parameters(cfg, master)
    root = ET.Element(_q("ssd", "SystemStructureDescription"), {"version": "1.0", "name": name})
    system = ET.SubElement(root, _q("ssd", "System"), {"name": name})
    elements = ET.SubElement(system, _q("ssd", "Elements"))
    units: dict[str, dict] = {}
    for info in sources_first(master.infos):
        md = info.model_description
        for u in md.unitDefinitions:
            base = u.baseUnit
            units[u.name] = {} if base is None else {
                k: str(getattr(base, k)) for k in ("kg", "m", "s", "A", "K", "mol", "cd", "rad")
                if getattr(base, k, 0)} | ({"factor": str(base.factor)} if base and base.factor != 1.0 else {})
        comp = ET.SubElement(elements, _q("ssd", "Component"),
                             {"name": info.name, "source": sources[info.name], "type": FMU_TYPE})
        connectors = ET.SubElement(comp, _q("ssd", "Connectors"))
        for v in md.modelVariables:
            if v.causality not in ("input", "output", "parameter"):
                continue
            c = ET.SubElement(connectors, _q("ssd", "Connector"), {"name": v.name, "kind": v.causality})
            attrs = {"unit": v.unit} if v.type == "Real" and v.unit else {}
            ET.SubElement(c, _q("ssc", v.type), attrs)
        mine = params.get(info.name, {})
        if mine:
            bindings = ET.SubElement(comp, _q("ssd", "ParameterBindings"))
            binding = ET.SubElement(bindings, _q("ssd", "ParameterBinding"))
            values = ET.SubElement(binding, _q("ssd", "ParameterValues"))
            pset = ET.SubElement(values, _q("ssv", "ParameterSet"), {"version": "1.0", "name": f"{info.name}-{name}"})
            plist = ET.SubElement(pset, _q("ssv", "Parameters"))
            for pname, value in mine.items():
                var = info.variable(pname)      # bound under the FMU's own name
                p = ET.SubElement(plist, _q("ssv", "Parameter"), {"name": var.name})
                attrs = {"value": value_text(var.type, value)}
                if var.type == "Real" and var.unit:
                    attrs["unit"] = var.unit
                ET.SubElement(p, _q("ssv", var.type), attrs)
    conns = ET.SubElement(system, _q("ssd", "Connections"))
    for c in master.connections:
        ET.SubElement(conns, _q("ssd", "Connection"), {
            "startElement": c.source.component, "startConnector": c.source.name,
            "endElement": c.target.component, "endConnector": c.target.name})
    if units:
        unit_root = ET.SubElement(root, _q("ssd", "Units"))
        for uname, exps in sorted(units.items()):
            unit = ET.SubElement(unit_root, _q("ssc", "Unit"), {"name": uname})
            ET.SubElement(unit, _q("ssc", "BaseUnit"), exps)
    experiment = ET.SubElement(root, _q("ssd", "DefaultExperiment"),
                               {"startTime": repr(cfg.start_time), "stopTime": repr(stop)})
    annotations = ET.SubElement(experiment, _q("ssd", "Annotations"))
    annotation = ET.SubElement(annotations, _q("ssc", "Annotation"), {"type": OSP_ANNOTATION})
    algorithm = ET.SubElement(annotation, _q("osp", "Algorithm"))
    ET.SubElement(algorithm, _q("osp", "FixedStepAlgorithm"), {"baseStepSize": repr(cfg.step_size)})
    return root


def export_ssp(cfg: SystemConfig, path: str | Path, name: str = "crane",
               resolved: Optional[tuple[dict, float]] = None) -> Path:
    """Write ``cfg`` as an SSP archive at ``path`` (temporary name, renamed when complete).

    ``resolved``: what :func:`resolved_parameters` returns for ``cfg``, if the caller has it.
    """
    path = Path(path)
    sources = {comp: f"resources/{Path(fmu).name}" for comp, fmu in cfg.components.items()}
    if len(set(sources.values())) != len(sources):
        raise ConfigError("two components use FMU files of the same name; rename one to export an SSP")
    root = system_description(cfg, name, sources, resolved)
    ET.indent(root)
    xml = ET.tostring(root, encoding="UTF-8", xml_declaration=True)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = files.staged_path(path)
    with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", xml)
        for comp, fmu in cfg.components.items():
            z.write(fmu, sources[comp])
    return files.commit(tmp, path)


def _attribute(node: ET.Element, name: str, where: str) -> str:
    """The attribute ``name`` of ``node``; ConfigError naming ``where`` if the node lacks it."""
    value = node.get(name)
    if value is None:
        raise ConfigError(f"{where}: {node.tag.rpartition('}')[2]} without the attribute {name!r}")
    return value


def _typed_value(node: ET.Element) -> tuple[str, object]:
    for kind in ("Real", "Integer", "Boolean"):
        typed = node.find(f"ssv:{kind}", NS)
        if typed is not None:
            text = _attribute(typed, "value", f"parameter {node.get('name')!r}")
            if kind == "Real":
                return kind, float(text)
            if kind == "Integer":
                return kind, int(text)
            return kind, text.strip().lower() in ("true", "1")
    raise ConfigError(f"parameter {node.get('name')!r}: only Real, Integer and Boolean values are supported")


class SspSystem:
    """An SSP archive unpacked for a run; ``config`` is its SystemConfig, ``close()`` removes the files."""

    def __init__(self, path: str | Path, coupling: Optional[str] = None, validate: bool = True):
        self.path = Path(path)
        if not self.path.exists():
            raise ConfigError(f"SSP file {self.path} does not exist")
        if validate:
            try:
                read_ssd(str(self.path), validate=True)
            except Exception as err:
                raise ConfigError(f"{self.path.name}: not a valid SSP 1.0 system ({str(err).splitlines()[0]})") from None
        self.folder = safe_extract(self.path, prefix="crane_ssp_")
        try:
            self.name, self.config = self._read(coupling)
        except Exception:
            self.close()
            raise

    def _read(self, coupling: Optional[str]) -> tuple[str, SystemConfig]:
        ssd = self.folder / "SystemStructure.ssd"
        if not ssd.exists():
            raise ConfigError(f"{self.path.name} has no SystemStructure.ssd")
        root = ET.parse(ssd).getroot()
        system = root.find("ssd:System", NS)
        if system is None:
            raise ConfigError(f"{self.path.name}: SystemStructure.ssd has no System")
        components: dict[str, Path] = {}
        params: dict[str, dict[str, object]] = {}
        for comp in system.findall("ssd:Elements/ssd:Component", NS):
            name, source = _attribute(comp, "name", self.path.name), comp.get("source", "")
            if comp.get("type", FMU_TYPE) != FMU_TYPE:
                raise ConfigError(f"{self.path.name}: component {name} is not an FMU ({comp.get('type')})")
            fmu = (self.folder / source).resolve()
            if self.folder.resolve() not in fmu.parents:
                raise ConfigError(f"{self.path.name}: component {name} refers outside the archive: {source!r}")
            components[name] = fmu
            for binding in comp.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS):
                if binding.get("source"):
                    raise ConfigError(f"{self.path.name}: component {name}: parameter files (.ssv) are not "
                                      "supported, use inline ParameterValues")
                for p in binding.findall("ssd:ParameterValues/ssv:ParameterSet/ssv:Parameters/ssv:Parameter", NS):
                    where = f"{self.path.name}: component {name}"
                    params.setdefault(name, {})[_attribute(p, "name", where)] = _typed_value(p)[1]
        connections = tuple(self._connection(c) for c in system.findall("ssd:Connections/ssd:Connection", NS))
        # the SSD lists sources first (for hosts that initialize in document order); our
        # master steps the roles in dataflow order, the others after them in document order
        rank = {role: i for i, role in enumerate(contract.ROLES)}
        components = dict(sorted(components.items(), key=lambda item: rank.get(item[0], len(rank))))
        experiment = root.find("ssd:DefaultExperiment", NS)
        start, stop, step = 0.0, None, 0.01
        if experiment is not None:
            start = float(experiment.get("startTime", 0.0))
            stop_text = experiment.get("stopTime")
            stop = float(stop_text) if stop_text else None
            fixed = experiment.find("ssd:Annotations/ssc:Annotation/osp:Algorithm/osp:FixedStepAlgorithm", NS)
            if fixed is not None:
                step = float(_attribute(fixed, "baseStepSize", self.path.name))
        if stop is None:
            raise ConfigError(f"{self.path.name}: the DefaultExperiment needs a stopTime")
        cfg = SystemConfig(components=components, parameters=params, connections=connections,
                           start_time=start, stop_time=stop, step_size=step,
                           coupling=coupling or "gauss-seidel", rules=CRANE_RULES)
        return safe_name(root.get("name") or self.path.stem, "SSP system name"), cfg

    def _connection(self, node: ET.Element) -> tuple[str, str, str, str]:
        """(source, output, target, input) of a Connection; one to a connector of the system itself
        (no startElement or endElement) is not supported."""
        start, output, end, input_ = (_attribute(node, a, self.path.name)
                                      for a in ("startElement", "startConnector", "endElement", "endConnector"))
        return start, output, end, input_

    def close(self) -> None:
        shutil.rmtree(self.folder, ignore_errors=True)

    def __enter__(self) -> SspSystem:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
