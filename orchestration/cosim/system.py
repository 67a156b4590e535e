"""The co-simulation system as data: components, connections, and the rules of an FMI importer.

A connection joins an output and an input that carry the same *system name*: an FMU's own
variable name, or the domain name it is mapped to (``renames``: ``voltage_x = "u_x"``).  The
connection table is computed from the model descriptions (or read from an SSD), never typed.
Validation runs before the first step and follows the rules of an FMI importer:

* an input that no other component feeds keeps its start value, with a warning (unless a
  schedule of the scenario drives it, or it is *allowed unconnected*: left so on purpose); an
  output that nothing consumes is simply recorded; a domain may refuse an unfed input that
  cannot be what the user meant (:meth:`~orchestration.cosim.rules.Rules.unfed_problems`);
* an input fed by two outputs, a type mismatch, and declared units that differ are errors; a
  missing unit on either side is compatible, with a warning;
* every problem of a system is reported at once, in one :class:`ConfigError`; the warnings
  come most telling first: inputs without a producer, then those allowed so, then one line for
  the connections whose units could not be checked.

A domain adds its own rules as data (:class:`~orchestration.cosim.rules.Rules`: the roles its
components fill, what each role must declare, the unfed inputs that need no warning, the names
an explicit connection implies); the core knows no domain.
"""
from __future__ import annotations

import functools
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, AbstractSet, Iterable, Mapping, Optional

from fmpy import read_model_description

from orchestration.cosim import fmi3
from orchestration.cosim.errors import ConfigError
from orchestration.cosim.names import did_you_mean
from orchestration.cosim.rules import NO_RULES, Rules

if TYPE_CHECKING:
    from fmpy.model_description import ModelDescription, ScalarVariable

#: an explicit connection (an SSD's): (source component, its output, target component, its input)
ExplicitConnection = tuple[str, str, str, str]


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


def unit_text(unit: Optional[str]) -> str:
    """A unit for messages: ``[V]``, or ``(none)`` for a variable that declares no unit."""
    return f"[{unit}]" if unit else "(none)"


@dataclass(frozen=True)
class Port:
    """One variable of one component.

    ``name`` is the FMU's own variable name (what its value reference belongs to), ``key`` the
    name it has in the system: the domain name it is mapped to, or its own.
    """

    component: str
    name: str
    type: str
    unit: Optional[str]
    value_reference: int
    causality: str
    key: str = ""

    def __post_init__(self):
        if not self.key:
            object.__setattr__(self, "key", self.name)

    def __str__(self):
        own = f" ({self.name})" if self.key != self.name else ""
        return f"{self.component}.{self.key}{own}"


@dataclass(frozen=True)
class Connection:
    source: Port
    target: Port


@dataclass
class ComponentInfo:
    """A component: its name, FMU file, model description, role and name mapping.

    ``role`` is the role it fills in its domain (None: none, see
    :meth:`~orchestration.cosim.rules.Rules.role_of`); ``renames`` maps the FMU's own variable
    names to system names.
    """

    name: str
    path: Path
    model_description: ModelDescription = field(repr=False)
    role: Optional[str] = None
    renames: dict[str, str] = field(default_factory=dict)

    def __post_init__(self):
        self._by_key = {self.renames.get(v.name, v.name): v for v in self.model_description.modelVariables}
        # connect() asks for the ports of each causality many times: build them once
        self._ports: dict[str, dict[str, Port]] = {}

    @property
    def model_identifier(self) -> str:
        return self.model_description.coSimulation.modelIdentifier

    @property
    def label(self) -> str:
        """``planner FMU ZVPlanner.fmu``: how messages name the component."""
        return f"{self.name} FMU {self.path.name}"

    def ports(self, causality: str) -> dict[str, Port]:
        """``{system name: Port}`` of the variables of one causality (a new dict each call)."""
        if causality not in self._ports:
            self._ports[causality] = {key: Port(self.name, v.name, v.type, _unit(v), v.valueReference, v.causality, key)
                                      for key, v in self._by_key.items() if v.causality == causality}
        return dict(self._ports[causality])

    def variable(self, key: str) -> Optional[ScalarVariable]:
        """The fmpy ScalarVariable of system name ``key``, or None."""
        return self._by_key.get(key)

    def with_renames(self, renames: Mapping[str, str]) -> "ComponentInfo":
        """A copy of this component with ``renames`` (own name -> system name) applied."""
        return ComponentInfo(self.name, self.path, self.model_description, self.role, dict(renames))


def _unit(variable: ScalarVariable) -> Optional[str]:
    if variable.unit:
        return variable.unit
    if variable.declaredType is not None and getattr(variable.declaredType, "unit", None):
        return variable.declaredType.unit
    return None


@functools.lru_cache(maxsize=64)
def _description(path: str, mtime_ns: int, size: int) -> ModelDescription:
    """fmpy's model description of the FMU file ``path``, read once per version of the file.

    A sweep validates the same three FMUs for every run: the key (path, modification time,
    size) reads a rebuilt FMU anew.  The description is shared, so nobody may change it.
    """
    return fmi3.normalized(read_model_description(path, validate=False))


def load_component(name: str, path: str | Path, role: Optional[str] = None) -> ComponentInfo:
    """Read the model description of ``path``; ConfigError if it is not a co-simulation FMU."""
    path = Path(path)
    if not path.exists():
        raise ConfigError(f"{name}: FMU file {path} does not exist")
    try:
        stat = path.stat()
        md = _description(str(path.resolve()), stat.st_mtime_ns, stat.st_size)
    except Exception as err:
        raise ConfigError(f"{name}: {path} is not a readable FMU ({err})") from None
    if md.fmiVersion not in ("2.0", "3.0") or md.coSimulation is None:
        raise ConfigError(f"{name}: {path} is not an FMI 2.0 or 3.0 co-simulation FMU")
    problems = fmi3.unsupported(md)
    if problems:
        raise ConfigError(f"{name}: {path}: " + "; ".join(problems))
    return ComponentInfo(name, path, md, role)


def apply_renames(components: list[ComponentInfo], renames: Mapping[str, Mapping[str, str]]
                  ) -> tuple[list[ComponentInfo], list[str]]:
    """The components with their name mappings applied, and the problems found in the mappings.

    A mapping must name an existing variable of the FMU, give it a valid name, and must not
    give two variables of one FMU the same system name.
    """
    by_name = {c.name: c for c in components}
    problems = []
    out = list(components)
    for comp, mapping in renames.items():
        if comp not in by_name:
            problems.append(f"rename: no component {comp!r}{did_you_mean(comp, by_name)} "
                            f"(components: {', '.join(by_name)})")
            continue
        info = by_name[comp]
        own_names = {v.name for v in info.model_description.modelVariables}
        good = {}
        for own, new in mapping.items():
            if own not in own_names:
                problems.append(f"rename {comp}.{own} = {new!r}: {info.label} has no variable {own!r}"
                                + did_you_mean(own, own_names))
            elif not isinstance(new, str) or not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_.\[\]]*", new):
                problems.append(f"rename {comp}.{own}: {new!r} is not a variable name")
            else:
                good[own] = new
        keys: dict[str, list[str]] = {}
        for v in info.model_description.modelVariables:
            keys.setdefault(good.get(v.name, v.name), []).append(v.name)
        for key, owners in keys.items():
            if len(owners) > 1:
                problems.append(f"rename: {info.label} would have two variables named {key!r}: "
                                f"{', '.join(owners)}")
        out[out.index(info)] = info.with_renames(good)
    return out, problems


@dataclass
class Wiring:
    """The validated connection table of a system and what a run should report about it."""

    connections: list[Connection]
    #: readable warnings, most telling first (inputs kept at their start value, then units)
    warnings: list[str] = field(default_factory=list)
    #: inputs no connection feeds, that keep their start value ("component.input")
    unfed: list[str] = field(default_factory=list)
    #: the unfed inputs among them that were allowed unconnected on purpose
    allowed: list[str] = field(default_factory=list)


def _pair_checks(src: Port, dst: Port, by_name: Mapping[str, ComponentInfo], problems: list[str],
                 unchecked: list[Connection]) -> None:
    """Type and unit rules of one connection; unit-less Real pairs go to ``unchecked``."""
    if src.type != dst.type:
        problems.append(f"type mismatch: {src} is {src.type}, {dst} is {dst.type}")
        return
    if src.unit and dst.unit:
        if src.unit != dst.unit:
            files = f"({by_name[src.component].path.name} -> {by_name[dst.component].path.name})"
            problems.append(f"unit mismatch: {src} {unit_text(src.unit)} feeds {dst} {unit_text(dst.unit)} {files}")
    elif src.type == "Real" and (src.unit or dst.unit):
        unchecked.append(Connection(src, dst))


def _unit_warnings(unchecked: list[Connection], by_name: Mapping[str, ComponentInfo]) -> list[str]:
    """One line for every connection whose units could not be checked (empty: none)."""
    if not unchecked:
        return []
    unitless = sorted({by_name[c.source.component if not c.source.unit else c.target.component].path.name
                       for c in unchecked})
    signals = dict.fromkeys(c.target.key if c.source.key == c.target.key else f"{c.source.key}->{c.target.key}"
                            for c in unchecked)
    declare = "declares" if len(unitless) == 1 else "declare"
    return [f"units not checked on {len(unchecked)} connections, {' and '.join(unitless)} {declare} none: "
            f"{', '.join(signals)}"]


def _unfed_warnings(unfed: list[Port], by_name: Mapping[str, ComponentInfo],
                    lead: str = "no producer, kept at the start value") -> list[str]:
    """One warning per component whose inputs have no producer and keep their start values."""
    groups: dict[str, list[Port]] = {}
    for port in unfed:
        groups.setdefault(port.component, []).append(port)
    out = []
    for comp, ports in groups.items():
        values = []
        for port in ports:
            start = getattr(by_name[comp].variable(port.key), "start", None)
            values.append(f"{port} = {start if start is not None else '(no start value)'}")
        out.append(f"{lead}: {', '.join(values)} ({by_name[comp].path.name})")
    return out


def _check_free(components: list[ComponentInfo], free: set[str], problems: list[str]) -> None:
    known = {f"{c.name}.{k}" for c in components for k in c.ports("input")}
    for item in sorted(free - known):
        problems.append(f"free input {item} does not exist (no such component input){did_you_mean(item, known)}")


def _allowed_labels(components: list[ComponentInfo], allowed: Iterable[str], problems: list[str]) -> set[str]:
    """The system labels ("component.key") of the inputs ``allowed`` names by either name; the
    names that are no input go to ``problems``."""
    labels = {f"{c.name}.{name}": f"{c.name}.{p.key}" for c in components for p in c.ports("input").values()
              for name in (p.name, p.key)}
    for item in sorted(set(allowed) - set(labels)):
        problems.append(f"allowed unconnected input {item} does not exist (no such component input)"
                        + did_you_mean(item, labels))
    return {labels[item] for item in allowed if item in labels}


@dataclass
class _Found:
    """What connecting a system finds, on the way to its :class:`Wiring`."""

    problems: list[str] = field(default_factory=list)
    connections: list[Connection] = field(default_factory=list)
    #: Real connections with a unit on one side only
    unchecked: list[Connection] = field(default_factory=list)
    #: inputs fed by nothing: with a warning, without one (the domain's rules), allowed so
    unfed: list[Port] = field(default_factory=list)
    quiet: list[Port] = field(default_factory=list)
    allowed: list[Port] = field(default_factory=list)

    def left(self, comp: ComponentInfo, port: Port, allowed: AbstractSet[str], rules: Rules) -> None:
        """Input ``port`` of ``comp`` has no producer: file it where it belongs."""
        if f"{comp.name}.{port.key}" in allowed:
            self.allowed.append(port)
        else:
            (self.quiet if rules.quiet(comp, port) else self.unfed).append(port)


def connect(components: list[ComponentInfo], free_inputs: Iterable[str] = (), rules: Rules = NO_RULES,
            allow_unconnected: Iterable[str] = ()) -> Wiring:
    """The connection table of ``components`` by shared system names, validated.

    Parameters
    ----------
    components : list of ComponentInfo
        In dataflow order; their ``renames`` already applied.
    free_inputs : iterable of "component.input"
        Inputs driven by the scenario (schedules): no producer may feed them.
    rules : Rules
        The domain's rules: what each role must declare, the unfed inputs that need no warning,
        those that cannot be meant.
    allow_unconnected : iterable of "component.input"
        Inputs left at their start value on purpose (by their system or their own name):
        neither a warning nor a refusal, but a note.

    Raises
    ------
    ConfigError
        Listing every problem of the system.
    """
    names = [c.name for c in components]
    if len(set(names)) != len(names):
        raise ConfigError(f"component names must be unique: {names}")
    found = _Found()
    free = set(free_inputs)
    _check_free(components, free, found.problems)
    allowed = _allowed_labels(components, allow_unconnected, found.problems)
    by_name = {c.name: c for c in components}
    outputs: dict[str, list[Port]] = {}
    for comp in components:
        for port in comp.ports("output").values():
            outputs.setdefault(port.key, []).append(port)
    for comp in components:
        for port in comp.ports("input").values():
            sources = [p for p in outputs.get(port.key, []) if p.component != comp.name]
            label = f"{comp.name}.{port.key}"
            if sources and (label in free or label in allowed):
                why = "follows the scenario" if label in free else "is allowed unconnected"
                found.problems.append(f"{label} {why} but {sources[0]} feeds it")
            elif label in free:
                continue
            elif len(sources) > 1:
                found.problems.append(f"input {port} is fed twice: by {sources[0]} and {sources[1]}")
            elif not sources:
                found.left(comp, port, allowed, rules)
            else:
                _pair_checks(sources[0], port, by_name, found.problems, found.unchecked)
                found.connections.append(Connection(sources[0], port))
    for comp in components:
        mine = [p for p in found.unfed if p.component == comp.name]
        if mine:
            found.problems += rules.unfed_problems(comp, mine, components)
    return _wiring(components, found, rules)


def infer_renames(components: list[ComponentInfo], connections: Iterable[ExplicitConnection],
                  rules: Rules = NO_RULES) -> dict[str, dict[str, str]]:
    """Name mappings implied by explicit connections (an SSD's), as ``rules`` read them.

    With the crane's rules, a connection ``controller.voltage_x -> plant.u_x`` tells that the
    controller's ``voltage_x`` is the contract's ``u_x``: post-processing then finds it under
    that name (:meth:`~orchestration.cosim.rules.Rules.system_name`).
    """
    by_name = {c.name: c for c in components}
    out: dict[str, dict[str, str]] = {}
    for source, output, target, input_ in connections:
        src, dst = by_name.get(source), by_name.get(target)
        if src is None or dst is None or output == input_:
            continue
        for here, own, there, theirs in ((src, output, dst, input_), (dst, input_, src, output)):
            name = rules.system_name(here, own, there, theirs)
            if name is not None:
                out.setdefault(here.name, {})[own] = name
    return out


def connect_explicit(components: list[ComponentInfo], connections: Iterable[ExplicitConnection],
                     free_inputs: Iterable[str] = (), rules: Rules = NO_RULES,
                     allow_unconnected: Iterable[str] = ()) -> Wiring:
    """Validate a given connection list ``(source, output, target, input)`` (an SSD's), by own names.

    Every named component and variable must exist with the right causality, type and unit;
    no input may be fed twice.  Inputs that no connection feeds keep their start values
    (or follow a schedule, ``free_inputs``): the connections are the author's, so none is
    refused.  Components that fill a role are checked by ``rules`` under their system names
    (``renames``, e.g. from :func:`infer_renames`).
    """
    by_name = {c.name: c for c in components}
    scheduled = set(free_inputs)
    problems: list[str] = []
    allowed = _allowed_labels(components, allow_unconnected, problems)
    unchecked: list[Connection] = []
    out: list[Connection] = []
    fed: dict[str, Port] = {}
    for source, output, target, input_ in connections:
        where = f"(connection {source}.{output} -> {target}.{input_})"
        missing = [comp for comp in (source, target) if comp not in by_name]
        if missing:
            problems.append(f"no component {missing[0]!r} {where}")
            continue
        src = next((p for p in by_name[source].ports("output").values() if p.name == output), None)
        dst = next((p for p in by_name[target].ports("input").values() if p.name == input_), None)
        if src is None:
            problems.append(f"{by_name[source].label} has no output {output!r} {where}")
        if dst is None:
            problems.append(f"{by_name[target].label} has no input {input_!r} {where}")
        if src is None or dst is None:
            continue
        label = f"{target}.{dst.key}"
        if label in fed:
            problems.append(f"input {dst} is fed twice: by {fed[label]} and {src}")
            continue
        if label in scheduled:
            problems.append(f"{label} follows a schedule but {src} feeds it")
            continue
        fed[label] = src
        _pair_checks(src, dst, by_name, problems, unchecked)
        out.append(Connection(src, dst))
    found = _Found(problems, out, unchecked)
    for comp in components:
        for port in comp.ports("input").values():
            label = f"{comp.name}.{port.key}"
            if label not in fed and label not in scheduled:
                found.left(comp, port, allowed, rules)
    return _wiring(components, found, rules)


def _wiring(components: list[ComponentInfo], found: _Found, rules: Rules) -> Wiring:
    """The end of both ways to connect: the domain's checks, every problem at once, the warnings."""
    connected = {c.source for c in found.connections} | {c.target for c in found.connections}
    problems = list(found.problems)
    for comp in components:
        problems += rules.problems(comp, connected)
    if problems:
        raise ConfigError(_ordered(problems))
    by_name = {c.name: c for c in components}
    warnings = (_unfed_warnings(found.unfed, by_name)
                + _unfed_warnings(found.allowed, by_name, "allowed unconnected, kept at the start value")
                + _unit_warnings(found.unchecked, by_name))
    return Wiring(found.connections, warnings,
                  [f"{p.component}.{p.key}" for p in found.unfed + found.allowed + found.quiet],
                  [f"{p.component}.{p.key}" for p in found.allowed])


def _ordered(problems: list[str]) -> list[str]:
    """Problems without repeats, in the order found."""
    return list(dict.fromkeys(problems))
