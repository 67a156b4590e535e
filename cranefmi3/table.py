"""The FMI 3.0 face of a :class:`cranefmi.slave.TableSlave`, for pythonfmu3.

An FMU's FMI 3.0 slave is its FMI 2.0 slave class with :class:`Fmi3Table` in front and
pythonfmu3's ``Fmi3Slave`` behind (the build writes that class into the entry script)::

    class CranePlant(Fmi3Table, crane_plant_fmu.slave.CranePlant, Fmi3Slave): ...

so the model, the variable table, every check, every message and every step are the FMI 2.0
slave's own; this class only changes what differs between the two standards:

* the variables registered are pythonfmu3's (``Float64``, ``Int32``, ``Boolean``), with the
  same value references (the table's row indices), names, descriptions and start values;
* pythonfmu3's binary calls ``get_float64``/``set_float64``/``get_int32``/``set_int32``: they
  are the FMI 2.0 slave's ``get_real``/``set_real``/``get_integer``/``set_integer``, fast paths
  included; the types the tables never use (Int64, UInt64, String) are refused with a logged
  error instead of pythonfmu3's exception (which would free the Python instance);
* messages are logged with the FMI 3.0 status of the same value (fmi2Error and fmi3Error are
  both 3); a status shim in front of pythonfmu3's binary turns a logged error into fmi3Error;
* the model description is pythonfmu3's, completed from the table: units, inclusive bounds,
  exact start values, no time stamp, the outputs' dependencies and a deterministic
  instantiationToken.

This module imports the standard library, pythonfmu3 and :mod:`cranefmi` only.  It is not part
of :mod:`cranefmi`, which every FMI 2.0 FMU ships as well: those never import pythonfmu3.
"""
from __future__ import annotations

import hashlib
import uuid
from typing import Any, Callable, Optional, Sequence
from xml.etree.ElementTree import Element, SubElement

from pythonfmu3 import Fmi3Causality, Fmi3Initial, Fmi3Variability
from pythonfmu3.default_experiment import DefaultExperiment
from pythonfmu3.enums import Fmi3Status
from pythonfmu3.fmi3slave import Fmi3SlaveBase
from pythonfmu3.variables import Boolean, Float64, Int32

from cranefmi import __version__
from cranefmi.errors import ModelError
from cranefmi.units import UNITS
from cranefmi.variables import Variable

__all__ = ["Fmi3Table", "instantiation_token", "pythonfmu3_variable", "complete_fmi3_description"]

#: namespace of the instantiation tokens (not the FMI 2.0 GUIDs' namespace: the two builds differ)
_TOKEN_NAMESPACE = uuid.UUID("0c6f3b52-8a41-4d0e-b7e9-3f5a2d1c9e84")

_CAUSALITY = {
    "parameter": Fmi3Causality.parameter,
    "input": Fmi3Causality.input,
    "output": Fmi3Causality.output,
}
_TYPE = {"Real": Float64, "Integer": Int32, "Boolean": Boolean}
_ELEMENT = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}


def instantiation_token(model_name: str, table: Sequence[Variable]) -> str:
    """The instantiationToken of ``model_name`` built from ``table``: the same sources, the same token.

    A UUID derived from the model name, the project's version and a hash of the table's rows
    (names, causalities, types, units, bounds, start values, descriptions).
    """
    digest = hashlib.sha256(repr(tuple(table)).encode()).hexdigest()
    return "{" + str(uuid.uuid5(_TOKEN_NAMESPACE, f"{model_name}-{__version__}-{digest}")) + "}"


def pythonfmu3_variable(spec: Variable, getter: Callable[[], Any], setter: Callable[[Any], None],
                        output_variability: str) -> Any:
    """The pythonfmu3 variable of table row ``spec``, read and written through ``getter``/``setter``.

    The same causality, variability and initial as the FMI 2.0 build
    (:func:`cranefmi.description.pythonfmu_variable`): parameters fixed, outputs exact and
    ``output_variability`` when Real, inputs continuous when Real, every Int32 and Boolean discrete.
    """
    kw: dict[str, Any] = dict(causality=_CAUSALITY[spec.causality], description=spec.declared_description)
    if spec.causality == "parameter":
        kw["variability"] = Fmi3Variability.fixed
    elif spec.causality == "output":
        kw["initial"] = Fmi3Initial.exact
        kw["variability"] = (Fmi3Variability[output_variability] if spec.type == "Real"
                             else Fmi3Variability.discrete)
    else:
        kw["variability"] = Fmi3Variability.continuous if spec.type == "Real" else Fmi3Variability.discrete
    return _TYPE[spec.type](spec.name, getter=getter, setter=setter, **kw)


def _start_text(spec: Variable, value: Any) -> str:
    if spec.type == "Boolean":
        return "true" if value else "false"
    return repr(float(value)) if spec.type == "Real" else str(int(value))


def complete_fmi3_description(root: Element, table: Sequence[Variable], starts: Sequence[Any], generation_tool: str,
                              co_simulation: dict[str, str]) -> Element:
    """Complete pythonfmu3's ``fmiModelDescription`` ``root`` from ``table``, in place; returns it.

    No time stamp (reproducible builds), ``generationTool``, the CoSimulation capabilities
    ``co_simulation``, the UnitDefinitions of the units used, each variable's unit, inclusive
    bounds and exact start value (``starts``, by row: the values the slave holds before
    initialization, as the FMI 2.0 build declares them), and every Output's ``dependencies`` (the inputs of its row's
    ``depends_on``, none by default: it changes only in doStep).
    """
    cs, variables = root.find("CoSimulation"), root.find("ModelVariables")
    structure = root.find("ModelStructure")
    if cs is None or variables is None or structure is None:
        raise ValueError("not a co-simulation model description: no CoSimulation, ModelVariables or ModelStructure")
    root.attrib.pop("generationDateAndTime", None)
    root.set("generationTool", generation_tool)
    for name, value in co_simulation.items():
        cs.set(name, value)
    _write_units(root, cs, table)
    by_name = {v.name: v for v in table}
    row_of = {v.name: i for i, v in enumerate(table)}
    vr_of = {}
    for node in variables:
        if node.get("causality") == "independent":
            continue
        spec = by_name[node.get("name", "")]
        vr_of[spec.name] = node.get("valueReference", "")
        if node.tag != _ELEMENT[spec.type]:
            raise ValueError(f"{spec.name}: pythonfmu3 wrote a {node.tag}, the table says {spec.type}")
        if spec.type == "Real" and spec.unit:
            node.set("unit", spec.unit)
        if spec.type in ("Real", "Integer"):
            # FMI 3.0 bounds are inclusive too: an excluded bound is stated in the description only
            lo, hi = spec.declared_min, spec.declared_max
            if lo is not None:
                node.set("min", repr(float(lo)) if spec.type == "Real" else str(int(lo)))
            if hi is not None:
                node.set("max", repr(float(hi)) if spec.type == "Real" else str(int(hi)))
        if "start" in node.attrib:
            node.attrib.pop("start")
            node.set("start", _start_text(spec, starts[row_of[spec.name]]))
    _write_dependencies(structure, by_name, vr_of)
    return root


def _write_units(root: Element, cs: Element, table: Sequence[Variable]) -> None:
    """The UnitDefinitions of the units ``table`` uses (and the independent variable's), after ``cs``."""
    for old in root.findall("UnitDefinitions"):
        root.remove(old)
    used = sorted({v.unit for v in table if v.unit} | {"s"})     # "s": the independent variable's
    if used:
        unit_defs = Element("UnitDefinitions")
        for name in used:
            unit = SubElement(unit_defs, "Unit", name=name)
            if UNITS[name]:
                SubElement(unit, "BaseUnit", {k: str(e) for k, e in UNITS[name].items()})
        # schema order: ModelExchange, CoSimulation, ScheduledExecution, UnitDefinitions, ...
        root.insert(list(root).index(cs) + 1, unit_defs)


def _write_dependencies(structure: Element, by_name: dict[str, Variable], vr_of: dict[str, str]) -> None:
    """Every Output's ``dependencies``: the value references of its row's ``depends_on``."""
    names_at = {vr: name for name, vr in vr_of.items()}
    for unknown in structure.iterfind("Output"):
        spec = by_name[names_at[unknown.get("valueReference", "")]]
        depends_on = tuple(getattr(spec, "depends_on", ()))
        unknown.set("dependencies", " ".join(vr_of[name] for name in depends_on))
        unknown.set("dependenciesKind", " ".join("dependent" for _ in depends_on))
        if not depends_on:
            del unknown.attrib["dependenciesKind"]


def _refused(kind: str) -> Callable[..., Any]:
    """A getter or setter of a type no table declares: a logged refusal, never an exception."""
    def refuse(self: Any, vrs: Sequence[int], *values: Any) -> Any:
        verb = "set" if values else "get"
        self._error(f"{verb}{kind} of value references {self._names(list(vrs))}: this FMU declares no {kind} "
                    "variable")
        return None if values else []
    return refuse


class Fmi3Table:
    """The FMI 3.0 adaptor in front of an FMU's :class:`~cranefmi.slave.TableSlave` subclass (see the module).

    It defines nothing of the model: every method here maps an FMI 3.0 call onto the FMI 2.0
    slave's method of the same job.
    """

    log_categories = Fmi3SlaveBase.log_categories
    #: a refusal names the FMI 3.0 call and type (``getFloat64 ... not Float64``)
    FMI_TYPE_NAMES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}
    #: the CoSimulation capabilities, as the FMI 2.0 build declares them
    CO_SIMULATION = {"needsExecutionTool": "true", "canHandleVariableCommunicationStepSize": "true",
                     "canBeInstantiatedOnlyOncePerProcess": "false", "canGetAndSetFMUState": "false",
                     "canSerializeFMUState": "false", "hasEventMode": "false"}

    def __init__(self, **kwargs: Any) -> None:
        # what pythonfmu3's base would set (pythonfmu's runs instead, first in the order of bases)
        self.event_indicators: list[int] = []
        self.type_definitions: dict[str, Any] = {}
        self.units: dict[str, Any] = {}
        super().__init__(**kwargs)
        table = type(self).VARIABLES  # type: ignore[attr-defined]
        self.guid = instantiation_token(self.MODEL_NAME, table)  # type: ignore[attr-defined]
        cls = type(self)
        self.author, self.license = getattr(cls, "author", None), getattr(cls, "license", None)
        self.copyright = None
        # FMI 3.0 wants exactly one independent variable; it comes after the table's rows, so
        # that every row keeps its index as value reference.  Its value is the host's own
        # communication point: a get of it is refused, naming it (it is not one of the Reals); a
        # set of it before initialization is the start time (see _set_start_time).
        self.time_vr = len(table)
        self.register_variable(Float64("time", causality=Fmi3Causality.independent,
                                       variability=Fmi3Variability.continuous, unit="s",
                                       description="the independent variable: simulation time",
                                       getter=lambda: 0.0))

    # -- registration and logging: pythonfmu3's --------------------------------------------
    register_variable = Fmi3SlaveBase.register_variable

    def _make_variable(self, index: int, spec: Variable) -> Any:
        values = self.values  # type: ignore[attr-defined]
        return pythonfmu3_variable(spec, lambda: values[index],
                                   lambda value: self._set_checked(index, spec, value),  # type: ignore[attr-defined]
                                   self.OUTPUT_VARIABILITY)  # type: ignore[attr-defined]

    def log(self, msg: str, status: Any = Fmi3Status.ok, category: Optional[str] = None,
            debug: bool = False) -> None:
        """pythonfmu3's log, with the FMI 3.0 status of the same value as ``status``."""
        Fmi3SlaveBase.log(self, msg, Fmi3Status(int(status)), category, debug)

    def _check_type(self, vrs: Sequence[int], kind: Any) -> None:
        """The FMI 2.0 slave's type check, by the table's types rather than pythonfmu's classes."""
        name = kind.__name__
        wanted = {"Integer": self._int_vrs, "Boolean": self._bool_vrs}[name]  # type: ignore[attr-defined]
        wrong = [vr for vr in vrs if vr not in wanted]
        if wrong:
            fmi3 = self.FMI_TYPE_NAMES[name]
            raise ModelError(f"set{fmi3} of value references that are not {fmi3}: "
                             f"{self._names(wrong)}")

    def _names(self, vrs: Sequence[int]) -> list:
        table = self.VARIABLES  # type: ignore[attr-defined]
        return ["time" if vr == self.time_vr else table[vr].name if 0 <= vr < len(table) else vr for vr in vrs]

    # -- the calls of pythonfmu3's binary, by name ------------------------------------------
    def get_float64(self, vrs: Sequence[int]) -> list[float]:
        return self.get_real(vrs)  # type: ignore[attr-defined]

    def set_float64(self, vrs: Sequence[int], values: Sequence[float]) -> Any:
        if vrs and vrs[0] == self.time_vr:
            return self._set_start_time(vrs, values)
        return self.set_real(vrs, values)  # type: ignore[attr-defined]

    def _set_start_time(self, vrs: Sequence[int], values: Sequence[float]) -> None:
        """The experiment's start time, which pythonfmu3 does not pass on: the status shim sets it
        as the independent variable's value at fmi3EnterInitializationMode (a host may not)."""
        if len(vrs) != 1 or len(values) != 1 or self._initialized:  # type: ignore[attr-defined]
            self._error("time is the independent variable: a host cannot set it")  # type: ignore[attr-defined]
            return
        self.setup_experiment(values[0])  # type: ignore[attr-defined]

    def get_int32(self, vrs: Sequence[int]) -> list[int]:
        return self.get_integer(vrs)  # type: ignore[attr-defined]

    def set_int32(self, vrs: Sequence[int], values: Sequence[int]) -> Any:
        return self.set_integer(vrs, values)  # type: ignore[attr-defined]

    get_int64 = _refused("Int64")
    set_int64 = _refused("Int64")
    get_uint64 = _refused("UInt64")
    set_uint64 = _refused("UInt64")
    get_string = _refused("String")
    set_string = _refused("String")

    def enter_initialization_mode(self) -> None:
        """Nothing to do: the start time came just before (:meth:`_set_start_time`)."""

    def terminate(self) -> None:
        """Nothing to do: the instance keeps its state until it is freed or reset."""

    # -- the model description ----------------------------------------------------------------
    def to_xml(self, model_options: Optional[dict[str, str]] = None) -> Element:
        # the FMI 2.0 slave's default experiment, a class attribute (as pythonfmu reads it)
        fmi2 = getattr(type(self), "default_experiment", None)
        self.default_experiment = None if fmi2 is None else DefaultExperiment(
            fmi2.start_time, fmi2.stop_time, fmi2.step_size, getattr(fmi2, "tolerance", None))
        root = Fmi3SlaveBase.to_xml(self, model_options if model_options is not None else {})
        return complete_fmi3_description(root, self.VARIABLES, self.values,  # type: ignore[attr-defined]
                                         f"crane-cosim {__version__} (pythonfmu3)", self.CO_SIMULATION)
