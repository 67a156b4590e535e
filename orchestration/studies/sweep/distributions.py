"""The distributions of a sweep file: what each entry draws, and its checks against the parameter.

``uniform = [lo, hi]``, ``normal = [mean, sd]``, ``scale = [lo, hi]`` (times the nominal value)
and ``choice = [values]`` (of the parameter's type); the extremes a distribution can reach are
checked against the parameter's valid range (:func:`check_range`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional

import numpy as np

from orchestration.cosim.errors import ConfigError

__all__ = ["DIST_KINDS", "Distribution", "parse_distribution", "check_range", "is_number"]

#: distribution kinds of ``[distributions]`` and of ``[gust]`` entries
DIST_KINDS = ("uniform", "normal", "scale", "choice")


@dataclass(frozen=True)
class Distribution:
    """One distribution: ``kind`` of DIST_KINDS, its arguments, and (for scale) the nominal value."""

    kind: str
    args: tuple
    nominal: Optional[float] = None

    def draw(self, rng: np.random.Generator, size: int) -> list:
        """``size`` values from ``rng`` (Python floats; a choice gives its values as they are)."""
        if self.kind == "uniform":
            return [float(v) for v in rng.uniform(self.args[0], self.args[1], size)]
        if self.kind == "normal":
            return [float(v) for v in rng.normal(self.args[0], self.args[1], size)]
        if self.kind == "scale":
            return [float(self.nominal * f) for f in rng.uniform(self.args[0], self.args[1], size)]
        return [self.args[int(i)] for i in rng.integers(0, len(self.args), size)]

    def support(self) -> Optional[list]:
        """The extreme values it can take (None: unbounded)."""
        if self.kind == "uniform":
            return list(self.args)
        if self.kind == "scale":
            return [self.nominal * self.args[0], self.nominal * self.args[1]]
        if self.kind == "choice":
            return list(self.args)
        return None


def is_number(value: Any) -> bool:
    """A TOML integer or float (a boolean is not a number here)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _choice(where: str, args: Any, var_type: str) -> Distribution:
    """``choice = [values]``: every value of the parameter's type."""
    if not isinstance(args, list) or not args:
        raise ConfigError(f"{where}: choice needs a non-empty list of values")
    values = []
    for v in args:
        ok = {"Real": is_number(v), "Integer": isinstance(v, int) and not isinstance(v, bool),
              "Boolean": isinstance(v, bool)}.get(var_type, False)
        if not ok:
            raise ConfigError(f"{where} is {var_type}; choice value {v!r} is not one")
        values.append(float(v) if var_type == "Real" else v)
    return Distribution("choice", tuple(values))


def parse_distribution(where: str, spec: Any, var_type: str = "Real") -> Distribution:
    """The distribution of a sweep file's entry ``spec`` for a parameter of ``var_type``; ``where``
    names it in the ConfigError."""
    if not isinstance(spec, dict) or len(spec) != 1:
        raise ConfigError(f"{where}: a distribution is a table with one of {', '.join(DIST_KINDS)}, "
                          f"e.g. {{ uniform = [0.2, 2.0] }}; got {spec!r}")
    (kind, args), = spec.items()
    if kind not in DIST_KINDS:
        raise ConfigError(f"{where}: unknown distribution {kind!r}; known: {', '.join(DIST_KINDS)}")
    if kind == "choice":
        return _choice(where, args, var_type)
    if var_type != "Real":
        raise ConfigError(f"{where} is {var_type}: use choice = [...] (a {kind} distribution draws reals)")
    if not isinstance(args, list) or len(args) != 2 or not all(is_number(v) for v in args):
        raise ConfigError(f"{where}: {kind} needs two numbers, e.g. {kind} = [0.5, 1.5]; got {args!r}")
    a, b = float(args[0]), float(args[1])
    if not (math.isfinite(a) and math.isfinite(b)):
        raise ConfigError(f"{where}: {kind} arguments must be finite; got {args!r}")
    if kind == "normal" and b < 0:
        raise ConfigError(f"{where}: normal = [mean, sd] needs sd >= 0; got {args!r}")
    if kind in ("uniform", "scale") and b < a:
        raise ConfigError(f"{where}: {kind} = [lo, hi] needs lo <= hi; got {args!r}")
    return Distribution(kind, (a, b))


def check_range(path: Path, label: str, var: Any, dist: Distribution) -> None:
    """ConfigError if ``dist`` reaches outside the valid range of the model variable ``var``."""
    support = dist.support()
    if support is None or var.type == "Boolean":
        return
    lo = float(var.min) if var.min is not None else -math.inf
    hi = float(var.max) if var.max is not None else math.inf
    for value in support:
        if not lo <= float(value) <= hi:
            raise ConfigError(f"{path.name}: {label}: {dist.kind} reaches {float(value):g}, outside its valid range "
                              f"[{lo:g}, {hi:g}]")
