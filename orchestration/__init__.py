"""crane-cosim's orchestration: the co-simulation core, the crane's rules, studies and the CLI.

The few names a notebook needs are here (:mod:`orchestration.api`)::

    import orchestration as crane
    run = crane.run(parameters={"plant.m": 1.5})
    run["plant.theta_x"], run.metrics["peak_swing_deg"]

They load on first use, so that importing a subpackage (the core, ``orchestration.cosim``,
which needs numpy and fmpy only) does not load the studies and their figures.
"""
from __future__ import annotations

import importlib
from typing import Any

__all__ = ["Run", "case", "scenario", "run", "compare", "COMPARED"]


def __getattr__(name: str) -> Any:
    if name in __all__:
        return getattr(importlib.import_module("orchestration.api"), name)
    raise AttributeError(f"module 'orchestration' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *__all__])
