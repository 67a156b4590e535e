"""The contract between the three roles: the signals a third-party FMU may produce or consume.

This module is the single source of truth for what connects the crane system.  The variable
tables of the three FMUs declare their contract rows from it, the master connects and checks
systems with it, the metrics and figures know which signals they need from it, the SSP export
orders its components by it, and the contract table of docs/contract.md is generated from it.

The contract is a minimum, not a mould:

* **Required** signals must be declared by the roles named in ``required_by``: the plant's five
  measurements (producer), the controller's three voltages (producer, and the plant that they
  drive), and the planner's six references (producer).
* **Optional** signals may be missing.  An optional input with no producer keeps its start
  value (the run records a warning); an optional output with no consumer is simply recorded.
* **Units** are optional, as FMI 2.0 makes them: a missing unit is compatible with any unit.
* **Names** can be mapped per role (an FMU's ``voltage_x`` is the contract's ``u_x``).

Every FMU may declare more variables; they are recorded, and connected by name where another
component declares the same name.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

#: the roles, in dataflow (Gauss-Seidel) order: planner -> controller -> plant
ROLES: tuple[str, ...] = ("planner", "controller", "plant")

#: the roles in the order a host that initializes one FMU after the other should use: the
#: plant's measurements come from its state, the planner's references from its parameters
#: and time, and the controller computes from both
SOURCES_FIRST: tuple[str, ...] = ("plant", "planner", "controller")

#: producer of a signal that no FMU produces: the scenario's schedules (start value otherwise)
SCENARIO = "scenario"


@dataclass(frozen=True)
class Signal:
    """One signal of the contract.

    Parameters
    ----------
    name : str
        Contract name; an FMU may declare it under another name and map it (``rename``).
    unit : str or None
        SI unit of a Real signal (None: dimensionless or not Real).
    type : {"Real", "Integer", "Boolean"}
    producer : str
        Role that outputs it, or :data:`SCENARIO` for an input that no FMU feeds.
    consumers : tuple of str
        Roles that take it as an input (empty: recorded for post-processing only).
    required_by : tuple of str
        Roles that must declare it; empty for an optional signal.
    description : str
        What it is, in one line.
    """

    name: str
    unit: Optional[str]
    type: str
    producer: str
    consumers: tuple[str, ...]
    required_by: tuple[str, ...]
    description: str

    @property
    def required(self) -> bool:
        """True if some role must declare the signal."""
        return bool(self.required_by)

    def roles(self) -> tuple[str, ...]:
        """Roles that declare the signal: the producer (unless the scenario) and the consumers."""
        own = () if self.producer == SCENARIO else (self.producer,)
        return own + tuple(c for c in self.consumers if c not in own)

    def causality_for(self, role: str) -> Optional[str]:
        """"output" for the producer, "input" for a consumer, None for any other role."""
        if role == self.producer:
            return "output"
        if role in self.consumers:
            return "input"
        return None


def _signals(producer, consumers, required_by, unit, type_, rows):
    return tuple(Signal(name, unit if u is None else u, type_, producer, consumers, required_by, text)
                 for name, u, text in rows)


_MEASUREMENTS = _signals("plant", ("controller",), ("plant",), None, "Real", (
    ("x_meas", "m", "trolley position X as counted by the encoder, at t_k"),
    ("y_meas", "m", "trolley position Y as counted by the encoder, at t_k"),
    ("l_meas", "m", "rope length as counted by the encoder, at t_k"),
    ("theta_x_meas", "rad", "swing angle in X as counted by the encoder, at t_k"),
    ("theta_y_meas", "rad", "swing angle in Y as counted by the encoder, at t_k"),
))
_VOLTAGES = _signals("controller", ("plant",), ("controller", "plant"), "V", "Real", (
    ("u_x", None, "armature voltage of the travelling motor, held over the step"),
    ("u_y", None, "armature voltage of the traversing motor, held over the step"),
    ("u_l", None, "armature voltage of the hoist motor, held over the step"),
))
_REFERENCES = _signals("planner", ("controller",), ("planner",), None, "Real", (
    ("x_ref", "m", "reference trolley position X of sample k"),
    ("v_x_ref", "m/s", "reference trolley velocity X of sample k"),
    ("y_ref", "m", "reference trolley position Y of sample k"),
    ("v_y_ref", "m/s", "reference trolley velocity Y of sample k"),
    ("l_ref", "m", "reference rope length of sample k"),
    ("v_l_ref", "m/s", "reference rope length rate of sample k"),
))
_COMMANDS = _signals("planner", ("controller",), (), "m/s2", "Real", (
    ("a_x_cmd", None, "commanded reference acceleration X of sample k (the paper's uc)"),
    ("a_y_cmd", None, "commanded reference acceleration Y of sample k"),
    ("a_l_cmd", None, "commanded reference hoisting acceleration of sample k"),
))
_SWING_ESTIMATES = _signals("controller", ("planner",), (), None, "Real", (
    ("theta_x_est", "rad", "swing observer angle X, prediction for t_k+1"),
    ("omega_x_est", "rad/s", "swing observer rate X, prediction for t_k+1"),
    ("theta_y_est", "rad", "swing observer angle Y, prediction for t_k+1"),
    ("omega_y_est", "rad/s", "swing observer rate Y, prediction for t_k+1"),
))
_WIND = _signals(SCENARIO, ("plant",), (), "N", "Real", (
    ("f_wind_x", None, "external force on the load along X (a schedule of the scenario)"),
    ("f_wind_y", None, "external force on the load along Y (a schedule of the scenario)"),
))
_TRUE_STATE = _signals("plant", (), (), None, "Real", (
    ("x", "m", "true trolley position X"),
    ("v_x", "m/s", "true trolley velocity X"),
    ("y", "m", "true trolley position Y"),
    ("v_y", "m/s", "true trolley velocity Y"),
    ("l", "m", "true rope length"),
    ("v_l", "m/s", "true rope length rate"),
    ("theta_x", "rad", "true swing angle in X"),
    ("omega_x", "rad/s", "true swing rate in X"),
    ("theta_y", "rad", "true swing angle in Y"),
    ("omega_y", "rad/s", "true swing rate in Y"),
    ("load_x", "m", "load position X"),
    ("load_y", "m", "load position Y"),
    ("load_z", "m", "load position Z (up; the trolley is at z = 0)"),
))
_PLAN_REAL = _signals("planner", (), (), None, "Real", (
    ("a_x_ref", "m/s2", "planned (uncorrected, not re-planned) acceleration X of sample k"),
    ("a_y_ref", "m/s2", "planned (uncorrected, not re-planned) acceleration Y of sample k"),
    ("t_b_replan", "s", "decelerating time of the current (or latest) decelerating zone"),
    ("t_end", "s", "end of the experiment, as far as the planner knows it"),
))
_PLAN_INTEGER = _signals("planner", (), (), None, "Integer", (
    ("zone", None, "zone of sample k: 0 rest, 1 accelerating, 2 constant velocity, 3 decelerating"),
    ("transition", None, "transition of sample k, 1-based, kept during the dwell that follows"),
    ("replan_branch", None, "branch of the re-planning flowchart taken last (-1 none yet)"),
    ("replan_count", None, "number of decelerating zones re-planned with a longer time so far"),
))
_FINISHED = _signals("planner", (), (), None, "Boolean", (
    ("finished", None, "true after the step that reaches the end of the experiment: the run stops"),
))

#: every signal of the contract, in table order
SIGNALS: tuple[Signal, ...] = (_MEASUREMENTS + _VOLTAGES + _REFERENCES + _COMMANDS + _SWING_ESTIMATES
                               + _WIND + _TRUE_STATE + _PLAN_REAL + _PLAN_INTEGER + _FINISHED)

_BY_NAME = {s.name: s for s in SIGNALS}
if len(_BY_NAME) != len(SIGNALS):  # pragma: no cover - a table error, caught at import
    raise ValueError("a contract signal is declared twice")


def signal(name: str) -> Signal:
    """The contract signal ``name`` (KeyError naming it if there is none)."""
    try:
        return _BY_NAME[name]
    except KeyError:
        raise KeyError(f"{name!r} is not a signal of the contract") from None


def is_signal(name: str) -> bool:
    """True if ``name`` is a contract signal."""
    return name in _BY_NAME


def for_role(role: str) -> tuple[Signal, ...]:
    """The signals that ``role`` produces or consumes, in table order."""
    if role not in ROLES:
        raise KeyError(f"unknown role {role!r}; roles are {', '.join(ROLES)}")
    return tuple(s for s in SIGNALS if s.causality_for(role) is not None)


def required(role: str) -> tuple[Signal, ...]:
    """The signals that ``role`` must declare."""
    return tuple(s for s in for_role(role) if role in s.required_by)


def scenario_inputs() -> tuple[Signal, ...]:
    """Inputs that no FMU feeds: the scenario's schedules drive them."""
    return tuple(s for s in SIGNALS if s.producer == SCENARIO)


def column(signal_name: str) -> str:
    """The results column of a contract signal: ``<producer>.<name>`` (``<consumer>.<name>`` for
    a scenario input)."""
    s = signal(signal_name)
    role = s.consumers[0] if s.producer == SCENARIO else s.producer
    return f"{role}.{s.name}"
