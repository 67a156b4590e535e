"""A table row as pythonfmu registers it, and the model description completed from the table.

pythonfmu 0.7 declares neither units nor bounds, writes a time stamp and a start attribute of
its own choosing; :func:`complete_model_description` rewrites its XML from the variable table.
"""
from __future__ import annotations

from typing import Any, Callable, Sequence
from xml.etree.ElementTree import Element, SubElement

from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Variability
from pythonfmu.variables import Boolean, Integer, Real

from .units import UNITS
from .variables import Variable

__all__ = ["pythonfmu_variable", "complete_model_description", "declare_dependencies"]

_CAUSALITY = {
    "parameter": Fmi2Causality.parameter,
    "input": Fmi2Causality.input,
    "output": Fmi2Causality.output,
}
_TYPE = {"Real": Real, "Integer": Integer, "Boolean": Boolean}


def pythonfmu_variable(spec: Variable, getter: Callable[[], Any], setter: Callable[[Any], None],
                       output_variability: str) -> Any:
    """The pythonfmu variable of table row ``spec``, read and written through ``getter``/``setter``.

    Parameters are fixed, outputs exact with ``output_variability`` ("continuous" or "discrete")
    when Real, inputs continuous when Real; every Integer and Boolean is discrete.
    """
    kw: dict[str, Any] = dict(causality=_CAUSALITY[spec.causality], description=spec.declared_description)
    if spec.causality == "parameter":
        kw["variability"] = Fmi2Variability.fixed
    elif spec.causality == "output":
        kw["initial"] = Fmi2Initial.exact
        kw["variability"] = (
            Fmi2Variability[output_variability]
            if spec.type == "Real" else Fmi2Variability.discrete
        )
    else:
        kw["variability"] = (
            Fmi2Variability.continuous if spec.type == "Real" else Fmi2Variability.discrete
        )
    return _TYPE[spec.type](spec.name, getter=getter, setter=setter, **kw)


def complete_model_description(root: Element, table: Sequence[Variable], generation_tool: str) -> Element:
    """Complete pythonfmu's ``fmiModelDescription`` ``root`` from ``table``, in place; returns it.

    No time stamp (reproducible builds), ``generationTool``, the UnitDefinitions of the units
    used, each variable's unit and inclusive bounds, Boolean start values as ``true``/``false``.
    """
    co_simulation, variables = root.find("CoSimulation"), root.find("ModelVariables")
    if co_simulation is None or variables is None:
        raise ValueError("not a co-simulation model description: no CoSimulation or ModelVariables")
    root.attrib.pop("generationDateAndTime", None)
    root.set("generationTool", generation_tool)
    used = sorted({v.unit for v in table if v.unit})
    if used:
        unit_defs = Element("UnitDefinitions")
        for name in used:
            unit = SubElement(unit_defs, "Unit", name=name)
            exps = UNITS[name]
            if exps:
                SubElement(unit, "BaseUnit", {k: str(e) for k, e in exps.items()})
        # schema order: CoSimulation, UnitDefinitions, TypeDefinitions, LogCategories, ...
        position = list(root).index(co_simulation) + 1
        root.insert(position, unit_defs)
    by_name = {v.name: v for v in table}
    for node in variables:
        spec = by_name[node.get("name", "")]
        typed = node[0]
        if spec.type == "Real" and spec.unit:
            typed.set("unit", spec.unit)
        if spec.type in ("Real", "Integer"):
            # FMI 2.0 bounds are inclusive: an excluded bound is not declared (the description states it)
            lo, hi = spec.declared_min, spec.declared_max
            if lo is not None:
                typed.set("min", repr(float(lo)) if spec.type == "Real" else str(int(lo)))
            if hi is not None:
                typed.set("max", repr(float(hi)) if spec.type == "Real" else str(int(hi)))
        if spec.type == "Boolean":
            typed.set("start", "true" if spec.start else "false")
        # FMI wants start after the other attributes only by convention; move it last
        if "start" in typed.attrib:
            start = typed.attrib.pop("start")
            typed.set("start", start)
    declare_dependencies(root, table)
    return root


def declare_dependencies(root: Element, table: Sequence[Variable]) -> None:
    """Write ``dependencies`` and ``dependenciesKind`` on every Unknown of the ModelStructure, in place.

    FMI 2.0 reads a missing ``dependencies`` as "depends on every known", i.e. direct
    feedthrough from every input: hosts then see algebraic loops where there are none.  Each
    Unknown lists the inputs of its row's ``depends_on`` (an empty list: it changes only in
    doStep), all of kind ``dependent``.
    """
    variables = root.find("ModelVariables")
    structure = root.find("ModelStructure")
    if variables is None or structure is None:
        raise ValueError("not a model description: no ModelVariables or ModelStructure")
    by_name = {v.name: v for v in table}
    # ScalarVariable indices are 1-based, in document order
    index = {node.get("name", ""): str(position) for position, node in enumerate(variables, start=1)}
    name_at = {position: name for name, position in index.items()}
    for group in ("Outputs", "Derivatives", "InitialUnknowns"):
        for unknown in structure.iterfind(f"{group}/Unknown"):
            spec = by_name[name_at[unknown.get("index", "")]]
            unknown.set("dependencies", " ".join(index[name] for name in spec.depends_on))
            unknown.set("dependenciesKind", " ".join("dependent" for _ in spec.depends_on))
