"""The variable table: one row per FMU variable, the single source of truth.

A slave registers its FMI variables from its table, the model description is
written from it, and a master builds its connections from the names it carries.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import ClassVar, Iterable, Mapping, Optional, Union

from .units import UNITS

Number = Union[float, int, bool]

CAUSALITIES = ("parameter", "input", "output")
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
        Valid range, written to the model description and enforced on set.
    min_open, max_open : bool
        Bound excluded (``m > 0`` rather than ``m >= 0``).  FMI ranges are
        closed, so an open bound is enforced here and stated in the description.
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

    def __post_init__(self):
        if self.causality not in CAUSALITIES:
            raise ValueError(f"{self.name}: unknown causality {self.causality!r}")
        if self.type not in TYPES:
            raise ValueError(f"{self.name}: unknown type {self.type!r}")
        if self.unit is not None and self.unit not in UNITS:
            raise ValueError(f"{self.name}: unit {self.unit!r} has no definition")
        if not self.description:
            raise ValueError(f"{self.name}: every variable needs a description")
        if self.type == "Real" and self.check(float(self.start)) is not None:
            raise ValueError(f"{self.name}: start {self.start} outside its own range")

    # -- range ------------------------------------------------------------
    def range_text(self) -> str:
        """Human-readable valid range, e.g. ``(0, inf) kg``."""
        lo = "-inf" if self.min is None else f"{self.min:g}"
        hi = "inf" if self.max is None else f"{self.max:g}"
        left = "(" if (self.min is None or self.min_open) else "["
        right = ")" if (self.max is None or self.max_open) else "]"
        unit = f" {self.unit}" if self.unit else ""
        return f"{left}{lo}, {hi}{right}{unit}"

    def check(self, value: float) -> Optional[str]:
        """Return an error message if ``value`` is not valid for this variable, else None."""
        if not math.isfinite(value):
            return f"{self.name} = {value} is not a finite number; valid range {self.range_text()}"
        lo, hi = self.min, self.max
        bad = (
            (lo is not None and (value < lo or (self.min_open and value == lo)))
            or (hi is not None and (value > hi or (self.max_open and value == hi)))
        )
        if bad:
            return f"{self.name} = {value:g} is outside its valid range {self.range_text()}"
        return None


def parameter(name, start, unit=None, description="", **kw) -> Variable:
    """Shorthand for a parameter row."""
    return Variable(name, "parameter", start, unit, description, **kw)


def input_(name, start, unit=None, description="", **kw) -> Variable:
    """Shorthand for an input row."""
    return Variable(name, "input", start, unit, description, **kw)


def output(name, unit=None, description="", start=0.0, **kw) -> Variable:
    """Shorthand for an output row."""
    return Variable(name, "output", start, unit, description, **kw)


def names(table: Iterable[Variable], causality: str) -> tuple[str, ...]:
    """Names of the rows of one causality, in table order."""
    return tuple(v.name for v in table if v.causality == causality)


def defaults(table: Iterable[Variable]) -> dict[str, Number]:
    """``{name: start}`` of the parameters: the paper's configuration."""
    return {v.name: v.start for v in table if v.causality == "parameter"}


def validate_table(table: Iterable[Variable]) -> None:
    """Raise ValueError if two rows share a name."""
    seen = set()
    for v in table:
        if v.name in seen:
            raise ValueError(f"variable {v.name!r} appears twice in the table")
        seen.add(v.name)


class TableParameters:
    """Mixin of an FMU's parameter dataclass: the paper's values come from its variable table.

    A subclass sets ``TABLE`` (its variable table) and ``KIND`` (a word for messages).
    """

    TABLE: ClassVar[tuple] = ()
    KIND: ClassVar[str] = ""

    @classmethod
    def paper(cls, **overrides):
        """The paper's configuration, with optional overrides by name (KeyError if unknown)."""
        values = dict(defaults(cls.TABLE))
        unknown = set(overrides) - set(values)
        if unknown:
            raise KeyError(f"unknown {cls.KIND} parameter(s): {sorted(unknown)}")
        values.update(overrides)
        return cls(**values)

    @classmethod
    def from_mapping(cls, values: Mapping):
        """The fields of the dataclass, read by name from ``values``."""
        return cls(**{f.name: values[f.name] for f in fields(cls)})
