"""The co-simulation system as data: components, connections by name, start-up validation.

A connection joins an output and an input that carry the same name (``04-cosimulation.md``),
so the connection table is computed from the model descriptions, never typed.  Validation
runs before the first step and raises :class:`ConfigError` with one readable line:

* every input is fed by exactly one output of another component, or is explicitly left
  to the scenario (``free_inputs``, e.g. the wind force on the load);
* output and input agree in type and unit;
* the system keeps every connection of the reference system (the contract), so a
  replacement FMU lacking ``theta_x_meas`` is named as such.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

from fmpy import read_model_description


class ConfigError(Exception):
    """A system, scenario or FMU that cannot run; the message is one readable line."""


_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,63}")


def safe_name(name: str, what: str = "name") -> str:
    """``name`` if it can be a file name inside an output folder, else ConfigError.

    Names from user files (scenario and SSP names) become folder names; a '/' or '..'
    in one must not lead the tool to write elsewhere.
    """
    if not isinstance(name, str) or not _NAME.fullmatch(name) or ".." in name:
        raise ConfigError(f"{what} {name!r} may only use letters, digits, '.', '_' and '-' "
                          "(at most 64, starting with a letter or digit)")
    return name


@dataclass(frozen=True)
class Port:
    """One variable of one component."""

    component: str
    name: str
    type: str
    unit: Optional[str]
    value_reference: int
    causality: str

    def __str__(self):
        return f"{self.component}.{self.name}"


@dataclass(frozen=True)
class Connection:
    source: Port
    target: Port


@dataclass
class ComponentInfo:
    """A component: its role name, FMU file and what its model description declares."""

    name: str
    path: Path
    model_description: object = field(repr=False)

    @property
    def model_identifier(self) -> str:
        return self.model_description.coSimulation.modelIdentifier

    def ports(self, causality: str) -> dict[str, Port]:
        return {v.name: Port(self.name, v.name, v.type, _unit(v), v.valueReference, v.causality)
                for v in self.model_description.modelVariables if v.causality == causality}

    def variable(self, name: str):
        for v in self.model_description.modelVariables:
            if v.name == name:
                return v
        return None


def _unit(variable) -> Optional[str]:
    if variable.unit:
        return variable.unit
    if variable.declaredType is not None and getattr(variable.declaredType, "unit", None):
        return variable.declaredType.unit
    return None


def load_component(name: str, path) -> ComponentInfo:
    """Read the model description of ``path``; ConfigError if it is not a co-simulation FMU."""
    path = Path(path)
    if not path.exists():
        raise ConfigError(f"{name}: FMU file {path} does not exist")
    try:
        md = read_model_description(str(path), validate=False)
    except Exception as err:
        raise ConfigError(f"{name}: {path} is not a readable FMU ({err})") from None
    if md.fmiVersion != "2.0" or md.coSimulation is None:
        raise ConfigError(f"{name}: {path} is not an FMI 2.0 co-simulation FMU")
    return ComponentInfo(name, path, md)


def connect(components: list[ComponentInfo], free_inputs=(), contract=None) -> list[Connection]:
    """The connection table of ``components`` by shared names, validated.

    Parameters
    ----------
    components : list of ComponentInfo
    free_inputs : iterable of "component.input"
        Inputs deliberately fed by the scenario (or left at their start value).
    contract : iterable of (source component, target component, variable name), optional
        Connections the system must contain.
    """
    names = [c.name for c in components]
    if len(set(names)) != len(names):
        raise ConfigError(f"component names must be unique: {names}")
    free = set(free_inputs)
    known_inputs = {f"{c.name}.{n}" for c in components for n in c.ports("input")}
    for item in sorted(free - known_inputs):
        raise ConfigError(f"free input {item} does not exist (no such component input)")
    outputs: dict[str, list[Port]] = {}
    for comp in components:
        for port in comp.ports("output").values():
            outputs.setdefault(port.name, []).append(port)
    by_name = {c.name: c for c in components}
    # the contract first: its message names the FMU that lacks a variable
    for source, target, name in contract or ():
        if source not in by_name or target not in by_name:
            continue
        if name not in by_name[source].ports("output"):
            raise ConfigError(f"{source} FMU {by_name[source].path.name} lacks output {name!r} of the contract "
                              f"({source}.{name} -> {target}.{name})")
        if name not in by_name[target].ports("input"):
            raise ConfigError(f"{target} FMU {by_name[target].path.name} lacks input {name!r} of the contract "
                              f"({source}.{name} -> {target}.{name})")
    connections = []
    for comp in components:
        for port in comp.ports("input").values():
            sources = [p for p in outputs.get(port.name, []) if p.component != comp.name]
            label = f"{comp.name}.{port.name}"
            if label in free:
                if sources:
                    raise ConfigError(f"{label} is declared free but {sources[0]} feeds it")
                continue
            if not sources:
                raise ConfigError(f"input {label} of {comp.path.name} is not fed: no other component has an "
                                  f"output named {port.name!r}")
            if len(sources) > 1:
                raise ConfigError(f"input {label} is fed twice: by {sources[0]} and {sources[1]}")
            src = sources[0]
            if src.type != port.type:
                raise ConfigError(f"type mismatch: {src} is {src.type}, {label} is {port.type}")
            if src.unit != port.unit:
                raise ConfigError(f"unit mismatch: {src} [{src.unit}] feeds {label} [{port.unit}] "
                                  f"({by_name[src.component].path.name} -> {comp.path.name})")
            connections.append(Connection(src, port))
    return connections


def connect_explicit(components: list[ComponentInfo], connections, free_inputs=()) -> list[Connection]:
    """Validate a given connection list ``(source, output, target, input)`` (e.g. an SSD's).

    Every named component and variable must exist with the right causality, type and unit;
    no input may be fed twice.  Inputs that no connection feeds keep their start values
    (or follow a schedule, ``free_inputs``).
    """
    by_name = {c.name: c for c in components}
    scheduled = set(free_inputs)
    out, fed = [], {}
    for source, output, target, input_ in connections:
        for comp in (source, target):
            if comp not in by_name:
                raise ConfigError(f"connection {source}.{output} -> {target}.{input_}: no component {comp!r}")
        src = by_name[source].ports("output").get(output)
        dst = by_name[target].ports("input").get(input_)
        if src is None:
            raise ConfigError(f"{source} FMU {by_name[source].path.name} has no output {output!r} "
                              f"(connection {source}.{output} -> {target}.{input_})")
        if dst is None:
            raise ConfigError(f"{target} FMU {by_name[target].path.name} has no input {input_!r} "
                              f"(connection {source}.{output} -> {target}.{input_})")
        label = f"{target}.{input_}"
        if label in fed:
            raise ConfigError(f"input {label} is fed twice: by {fed[label]} and {src}")
        if label in scheduled:
            raise ConfigError(f"{label} follows a schedule but {src} feeds it")
        if src.type != dst.type:
            raise ConfigError(f"type mismatch: {src} is {src.type}, {label} is {dst.type}")
        if src.unit != dst.unit:
            raise ConfigError(f"unit mismatch: {src} [{src.unit}] feeds {label} [{dst.unit}] "
                              f"({by_name[source].path.name} -> {by_name[target].path.name})")
        fed[label] = src
        out.append(Connection(src, dst))
    return out
