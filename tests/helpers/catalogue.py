"""The project's FMUs as the conformance suites see them: every entry of the catalogue.

A suite parametrized over :data:`KEYS` covers a new FMU as soon as it is in
:data:`orchestration.crane.fmus.CATALOGUE`; what it needs to know of an FMU (its variables,
their valid ranges and start values) comes from the slave's own variable table.
"""
from __future__ import annotations

import importlib

from cranefmi.variables import Variable
from orchestration.crane.fmus import CATALOGUE

#: the catalogue keys, in its order (``build(key)`` builds that FMU)
KEYS: tuple[str, ...] = tuple(CATALOGUE)


def slave_class(key: str) -> type:
    """The slave class of catalogue entry ``key``."""
    module, name = CATALOGUE[key].slave.split(":")
    return getattr(importlib.import_module(module), name)


def table(key: str) -> tuple[Variable, ...]:
    """The variable table the slave of catalogue entry ``key`` registers."""
    return tuple(slave_class(key).VARIABLES)


def rows(key: str, causality: str) -> list[Variable]:
    """The rows of ``key``'s table with that causality, in table order."""
    return [v for v in table(key) if v.causality == causality]
