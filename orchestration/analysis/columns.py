"""The signals the metrics read, as results columns named through :mod:`cranefmi.contract`, and the
planner's zone codes."""
from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Union

from cranefmi import contract

__all__ = ["ZONE_REST", "ZONE_ACCEL", "ZONE_CONST", "ZONE_DECEL", "AXES", "SWING_AXES", "POSITION",
           "POSITION_MEAS", "REFERENCE", "VELOCITY_REF", "VOLTAGE", "THETA", "OMEGA", "THETA_MEAS", "THETA_EST",
           "OMEGA_EST", "ROPE", "LOAD", "ZONES", "T_B_REPLAN", "REPLAN_BRANCH", "REPLAN_COUNT", "CAPTURED",
           "PENDULUM", "flat"]

#: the planner's zones (``planner.zone``): rest, accelerating, constant velocity, decelerating
ZONE_REST, ZONE_ACCEL, ZONE_CONST, ZONE_DECEL = 0, 1, 2, 3
AXES = ("x", "y", "l")
SWING_AXES = ("x", "y")


def _columns(template: str, axes: tuple[str, ...] = AXES) -> dict[str, str]:
    """{axis: results column} of the contract signals ``template.format(axis)``."""
    return {a: contract.column(template.format(a)) for a in axes}


POSITION = _columns("{}")                               # plant.x, plant.y, plant.l: true state
POSITION_MEAS = _columns("{}_meas")                     # plant.x_meas, ...: encoder readings
REFERENCE = _columns("{}_ref")                          # planner.x_ref, ...
VELOCITY_REF = _columns("v_{}_ref")                     # planner.v_x_ref, ...
VOLTAGE = _columns("u_{}")                              # controller.u_x, ...
THETA = _columns("theta_{}", SWING_AXES)                # plant.theta_x, plant.theta_y: true
OMEGA = _columns("omega_{}", SWING_AXES)                # plant.omega_x, plant.omega_y: true
THETA_MEAS = _columns("theta_{}_meas", SWING_AXES)      # plant.theta_x_meas, ...: encoder
THETA_EST = _columns("theta_{}_est", SWING_AXES)        # controller.theta_x_est, ...
OMEGA_EST = _columns("omega_{}_est", SWING_AXES)        # controller.omega_x_est, ...
ROPE = contract.column("l")                             # plant.l: the rope's length
LOAD = _columns("load_{}", ("x", "y", "z"))             # plant.load_x, ...: the load's centre of mass
ZONES = (contract.column("zone"), contract.column("transition"))
T_B_REPLAN = contract.column("t_b_replan")
REPLAN_BRANCH = contract.column("replan_branch")
REPLAN_COUNT = contract.column("replan_count")


def flat(*groups: Union[Mapping[str, str], Iterable[str]]) -> tuple[str, ...]:
    """The columns of some {axis: column} groups (or sequences of columns), in order."""
    return tuple(c for g in groups for c in (g.values() if isinstance(g, Mapping) else g))


#: the columns whose values the per-transition metrics read at a transition's particular rows
CAPTURED = tuple(dict.fromkeys(flat(REFERENCE, POSITION, POSITION_MEAS, THETA, OMEGA, LOAD)
                               + (ROPE, T_B_REPLAN, REPLAN_BRANCH)))
#: what the pendulum length is computed from when all of it is recorded (see pendulum_lengths)
PENDULUM = (POSITION["x"], POSITION["y"], *LOAD.values())
