"""The variable table: one row per FMU variable, the single source of truth.

A slave registers its FMI variables from its table, the model description is
written from it, and a master builds its connections from the names it carries.

Ranges.  FMI 2.0 ``min``/``max`` are inclusive: a value exactly at a declared bound is
valid.  A row's ``min``/``max`` are declared in the model description only when they are
inclusive.  An exclusive bound (``min_open``/``max_open``: ``m > 0``, ``|theta| < pi/2``) has
no FMI equivalent, so it is not declared: the FMU enforces it, and the description of the
variable states the valid range.

Contract rows.  A row for a signal of :mod:`cranefmi.contract` is made with
:func:`contract_input` / :func:`contract_output`, which take its name, unit and type from
the contract and check that the FMU's role really consumes / produces it.
"""
from __future__ import annotations

import math
import sys
from dataclasses import Field, dataclass, fields
from typing import Any, ClassVar, Iterable, Mapping, Optional, Self, Union

from . import contract
from .units import UNITS

Number = Union[float, int, bool]

CAUSALITIES = ("parameter", "input", "output")
_HALF_PI = math.pi / 2
TYPES = ("Real", "Integer", "Boolean")


@dataclass(frozen=True)
class Variable:
    """One FMI 2.0 scalar variable.

    Parameters
    ----------
    name : str
        FMI name; a connection joins an output and an input of the same name.
    causality : {"parameter", "input", "output"}
    start : float, int or bool
        Start value (for parameters: the paper's value).
    unit : str, optional
        SI unit, a key of :data:`cranefmi.units.UNITS` (Real only).
    description : str
    type : {"Real", "Integer", "Boolean"}
    min, max : float, optional
        Valid range, enforced by the FMU (see :meth:`check`).  An inclusive bound is
        declared as ``min``/``max`` in the model description.
    min_open, max_open : bool
        Bound excluded (``m > 0`` rather than ``m >= 0``; Real only).  FMI 2.0 ranges are
        inclusive, so an excluded bound is not declared (:attr:`declared_min`,
        :attr:`declared_max`): it is enforced by the FMU and stated in the description that
        the model description carries (:attr:`declared_description`).
    depends_on : tuple of str
        Outputs only: the inputs whose value the output follows at once, without a doStep
        (direct feedthrough).  Empty (the default): the output changes only in doStep.  The
        model description's ``dependencies`` are written from it.
    """

    name: str
    causality: str
    start: Number
    unit: Optional[str] = None
    description: str = ""
    type: str = "Real"
    min: Optional[float] = None
    max: Optional[float] = None
    min_open: bool = False
    max_open: bool = False
    depends_on: tuple[str, ...] = ()

    def __post_init__(self):
        if self.causality not in CAUSALITIES:
            raise ValueError(f"{self.name}: unknown causality {self.causality!r}")
        if self.type not in TYPES:
            raise ValueError(f"{self.name}: unknown type {self.type!r}")
        if self.unit is not None and self.unit not in UNITS:
            raise ValueError(f"{self.name}: unit {self.unit!r} has no definition")
        if not self.description:
            raise ValueError(f"{self.name}: every variable needs a description")
        if (self.min_open or self.max_open) and self.type != "Real":
            raise ValueError(f"{self.name}: only a Real can have an excluded bound")
        if (self.min_open and self.min is None) or (self.max_open and self.max is None):
            raise ValueError(f"{self.name}: an excluded bound needs its value")
        if self.type != "Boolean" and self.check(self.start) is not None:
            raise ValueError(f"{self.name}: start {self.start} outside its own range")
        if self.depends_on and self.causality != "output":
            raise ValueError(f"{self.name}: only an output can depend on inputs")

    # -- range ------------------------------------------------------------
    @property
    def declared_min(self) -> Optional[float]:
        """``min`` of the model description: the lower bound if it is inclusive, else None."""
        return None if self.min_open else self.min

    @property
    def declared_max(self) -> Optional[float]:
        """``max`` of the model description: the upper bound if it is inclusive, else None."""
        return None if self.max_open else self.max

    @property
    def declared_description(self) -> str:
        """Description of the model description: an excluded bound, declared nowhere else, is stated."""
        if self.min_open or self.max_open:
            return f"{self.description}; valid range {self.range_text()}"
        return self.description

    def range_text(self) -> str:
        """Human-readable valid range, e.g. ``(0, inf) kg`` or ``(-pi/2, pi/2) rad``."""
        lo = "-inf" if self.min is None else _number(self.min)
        hi = "inf" if self.max is None else _number(self.max)
        left = "(" if (self.min is None or self.min_open) else "["
        right = ")" if (self.max is None or self.max_open) else "]"
        unit = f" {self.unit}" if self.unit else ""
        return f"{left}{lo}, {hi}{right}{unit}"

    def check(self, value: Number) -> Optional[str]:
        """Return an error message if ``value`` is not valid for this variable, else None.

        A Real must be finite and inside its range (an excluded bound is outside it); an
        Integer inside its range; every Boolean is valid.
        """
        if self.type == "Boolean":
            return None
        if self.type == "Real" and not math.isfinite(value):
            return f"{self.name} = {value} is not a finite number; valid range {self.range_text()}"
        lo, hi = self.min, self.max
        bad = (
            (lo is not None and (value < lo or (self.min_open and value == lo)))
            or (hi is not None and (value > hi or (self.max_open and value == hi)))
        )
        if bad:
            return f"{self.name} = {_number(value)} is outside its valid range {self.range_text()}"
        return None


def _number(value: Number) -> str:
    """``value`` for a message: short (``0``, ``-1``, ``0.1``), exact where short would round it,
    and ``pi/2`` for the swing angles' bounds."""
    if isinstance(value, float) and abs(value) == _HALF_PI:
        return "pi/2" if value > 0 else "-pi/2"
    short = f"{value:g}"
    return short if float(short) == value else repr(value)


def closed_bounds(spec: Variable) -> tuple[float, float]:
    """Closed, finite interval equivalent to the valid range of a Real (inf excluded).

    Used only inside the FMU, for the per-step fast path; an excluded bound is never declared.
    """
    big = sys.float_info.max
    lo = -big if spec.min is None else (math.nextafter(spec.min, math.inf) if spec.min_open else spec.min)
    hi = big if spec.max is None else (math.nextafter(spec.max, -math.inf) if spec.max_open else spec.max)
    return float(lo), float(hi)


def parameter(name: str, start: Number, unit: Optional[str] = None, description: str = "", **kw: Any) -> Variable:
    """Shorthand for a parameter row."""
    return Variable(name, "parameter", start, unit, description, **kw)


def input_(name: str, start: Number, unit: Optional[str] = None, description: str = "", **kw: Any) -> Variable:
    """Shorthand for an input row."""
    return Variable(name, "input", start, unit, description, **kw)


def output(name: str, unit: Optional[str] = None, description: str = "", start: Number = 0.0, **kw: Any) -> Variable:
    """Shorthand for an output row."""
    return Variable(name, "output", start, unit, description, **kw)


#: start value of an output whose row gives none, by type
_OUTPUT_START = {"Real": 0.0, "Integer": 0, "Boolean": False}


def _contract_row(role: str, name: str, causality: str, start: Optional[Number], description: str,
                  kw: dict[str, Any]) -> Variable:
    signal = contract.signal(name)
    taken = sorted({"unit", "type"} & set(kw))
    if taken:
        raise TypeError(f"{name}: the {' and '.join(taken)} of a contract signal "
                        f"{'come' if len(taken) > 1 else 'comes'} from cranefmi.contract, not from the table")
    if signal.causality_for(role) != causality:
        verb = {"output": "produce", "input": "consume"}[causality]
        raise ValueError(f"{name}: the {role} role does not {verb} it (contract: {signal.producer} "
                         f"produces it, {', '.join(signal.consumers) or 'no role'} consumes it)")
    if start is None:
        start = _OUTPUT_START[signal.type]
    return Variable(name, causality, start, signal.unit, description, type=signal.type, **kw)


def contract_input(role: str, name: str, start: Number, description: str, **kw: Any) -> Variable:
    """Row of the contract signal ``name`` that ``role`` consumes: name, unit and type from
    :mod:`cranefmi.contract` (ValueError if the role does not consume it)."""
    return _contract_row(role, name, "input", start, description, kw)


def contract_output(role: str, name: str, description: str, start: Optional[Number] = None, **kw: Any) -> Variable:
    """Row of the contract signal ``name`` that ``role`` produces: name, unit and type from
    :mod:`cranefmi.contract` (ValueError if the role does not produce it).  ``start``
    defaults to 0 of the signal's type."""
    return _contract_row(role, name, "output", start, description, kw)


def contract_problems(table: Iterable[Variable], role: str) -> list[str]:
    """What keeps ``table`` from declaring the contract of ``role`` exactly.

    Every signal that the role produces or consumes must be declared under its own name,
    as an output or an input, with the contract's unit and type (a parameter of that name is
    a problem too).  Empty list: the table agrees with the contract.
    """
    rows = {v.name: v for v in table}
    problems = []
    for signal in contract.for_role(role):
        row = rows.get(signal.name)
        causality = signal.causality_for(role)
        if row is None:
            problems.append(f"{role} lacks {causality} {signal.name!r} of the contract")
            continue
        got = (row.causality, row.unit, row.type)
        want = (causality, signal.unit, signal.type)
        if got != want:
            problems.append(f"{role} declares {signal.name!r} as (causality, unit, type) = {got}, "
                            f"the contract as {want}")
    return problems


def names(table: Iterable[Variable], causality: str) -> tuple[str, ...]:
    """Names of the rows of one causality, in table order."""
    return tuple(v.name for v in table if v.causality == causality)


def defaults(table: Iterable[Variable]) -> dict[str, Number]:
    """``{name: start}`` of the parameters: the paper's configuration."""
    return {v.name: v.start for v in table if v.causality == "parameter"}


def validate_table(table: Iterable[Variable]) -> None:
    """Raise ValueError if two rows share a name or an output depends on anything but an input."""
    rows = list(table)
    seen = set()
    for v in rows:
        if v.name in seen:
            raise ValueError(f"variable {v.name!r} appears twice in the table")
        seen.add(v.name)
    inputs = set(names(rows, "input"))
    for v in rows:
        wrong = [name for name in v.depends_on if name not in inputs]
        if wrong:
            raise ValueError(f"output {v.name!r} depends on {wrong}, which are not inputs of the table")


class TableParameters:
    """Mixin of an FMU's parameter dataclass: the paper's values come from its variable table.

    A subclass sets ``TABLE`` (its variable table) and ``KIND`` (a word for messages).
    """

    TABLE: ClassVar[tuple[Variable, ...]] = ()
    KIND: ClassVar[str] = ""
    # declared, not defined: every subclass is a dataclass, which defines it (this tells the type
    # checker so; the mixin itself has no such attribute, and dataclass ignores a ClassVar)
    __dataclass_fields__: ClassVar[dict[str, Field[Any]]]

    @classmethod
    def paper(cls, **overrides: Number) -> Self:
        """The paper's configuration, with optional overrides by name (KeyError if unknown)."""
        values = dict(defaults(cls.TABLE))
        unknown = set(overrides) - set(values)
        if unknown:
            raise KeyError(f"unknown {cls.KIND} parameter(s): {sorted(unknown)}")
        values.update(overrides)
        return cls(**values)

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> Self:
        """The fields of the dataclass, read by name from ``values``."""
        return cls(**{f.name: values[f.name] for f in fields(cls)})
