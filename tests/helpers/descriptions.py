"""FMUs that are only a model description: enough for every start-up check of the master.

``Master(config)`` reads model descriptions and validates the system before it loads any
binary, so connection rules, presets, renames and stop rules are tested on archives that
hold a ``modelDescription.xml`` and nothing else.  Each is derived from the variable table
of one of our FMUs, with rows dropped, renamed or stripped of their unit, the way a
third-party FMU differs from ours.
"""
from __future__ import annotations

import zipfile
from pathlib import Path
from typing import Iterable, Mapping, Optional
from xml.etree.ElementTree import Element, SubElement, tostring

from controller_fmu.variables import VARIABLES as CONTROLLER
from crane_plant_fmu.variables import VARIABLES as PLANT
from planner_fmu.variables import VARIABLES as PLANNER

TABLES = {"planner": PLANNER, "controller": CONTROLLER, "plant": PLANT}


def _start_text(var) -> str:
    if var.type == "Boolean":
        return "true" if var.start else "false"
    if var.type == "Integer":
        return str(int(var.start))
    return repr(float(var.start))


def description_fmu(folder: Path, model: str, role: str, *, drop: Iterable[str] = (),
                    rename: Optional[Mapping[str, str]] = None, units: Optional[Mapping[str, Optional[str]]] = None,
                    no_units: bool = False, keep: Optional[Iterable[str]] = None,
                    stop_time: Optional[float] = None) -> Path:
    """Write ``<folder>/<model>.fmu`` holding only a model description.

    Parameters
    ----------
    role : {"planner", "controller", "plant"}
        Whose variable table the FMU starts from.
    drop : names of rows to leave out
    keep : if given, only these rows (parameters included only if named)
    rename : {table name: name in this FMU}
    units : {table name: unit or None}; ``no_units`` strips every unit
    stop_time : DefaultExperiment stopTime [s], or None for no DefaultExperiment
    """
    rename = dict(rename or {})
    units = dict(units or {})
    rows = [v for v in TABLES[role] if v.name not in set(drop) and (keep is None or v.name in set(keep))]
    root = Element("fmiModelDescription", fmiVersion="2.0", modelName=model,
                   guid="{00000000-0000-0000-0000-000000000000}", variableNamingConvention="flat")
    SubElement(root, "CoSimulation", modelIdentifier=model)
    declared = {units.get(v.name, v.unit) for v in rows if not no_units} - {None}
    if declared:
        defs = SubElement(root, "UnitDefinitions")
        for unit in sorted(declared):
            SubElement(SubElement(defs, "Unit", name=unit), "BaseUnit")
    if stop_time is not None:
        SubElement(root, "DefaultExperiment", startTime="0", stopTime=repr(float(stop_time)))
    variables = SubElement(root, "ModelVariables")
    outputs = []
    for vr, v in enumerate(rows, start=1):
        attrs = {"name": rename.get(v.name, v.name), "valueReference": str(vr), "causality": v.causality,
                 "variability": "fixed" if v.causality == "parameter" else
                 ("discrete" if v.type != "Real" else "continuous")}
        if v.causality == "output":
            outputs.append(len(variables) + 1)
            attrs["initial"] = "exact"
        node = SubElement(variables, "ScalarVariable", attrs)
        typed = {"start": _start_text(v)}
        unit = None if no_units else units.get(v.name, v.unit)
        if v.type == "Real" and unit:
            typed["unit"] = unit
        SubElement(node, v.type, typed)
    structure = SubElement(root, "ModelStructure")
    out = SubElement(structure, "Outputs")
    for index in outputs:
        SubElement(out, "Unknown", index=str(index))
    path = Path(folder) / f"{model}.fmu"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("modelDescription.xml", tostring(root, encoding="unicode"))
    return path
