"""The crane's signals that the orchestration reads by name, from the contract (:mod:`cranefmi.contract`).

The co-simulation core knows no signal of the crane; what it needs from them comes from here,
through the crane's rules (:mod:`orchestration.crane.rules`) and observers
(:mod:`orchestration.crane.status`).
"""
from __future__ import annotations

from cranefmi import contract

#: the roles, in dataflow (Gauss-Seidel) order: planner -> controller -> plant
ROLES: tuple[str, ...] = contract.ROLES

#: the inputs a scenario drives (the wind on the load): unfed, they keep their start value
#: without a warning, since a scenario without wind is the normal case
SCENARIO_INPUTS: frozenset[str] = frozenset(s.name for s in contract.scenario_inputs())

#: the load's swing angles about x and y [rad], as results columns ("plant.theta_x", ...)
SWING: tuple[str, str] = (contract.column("theta_x"), contract.column("theta_y"))

__all__ = ["ROLES", "SCENARIO_INPUTS", "SWING"]
