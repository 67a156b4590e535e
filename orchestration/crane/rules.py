"""The crane's rules for the co-simulation core: its roles and its signal contract, as data.

:class:`CraneRules` is the :class:`~orchestration.cosim.rules.Rules` of a crane system, built from
:mod:`cranefmi.contract`.  Every crane configuration carries it (``SystemConfig.rules``):

* a component named after a role (planner, controller, plant) fills that role;
* a signal the contract requires of a role, missing from its FMU, is an error naming the role,
  the FMU and the signal; a contract signal declared with another causality, another type or
  (unconnected) another unit is an error too;
* a scenario input (the wind) that nothing feeds keeps its start value without a warning;
* an explicit connection (an SSD's) from an FMU's own name to a contract name gives that FMU's
  variable the contract name (``controller.voltage_x -> plant.u_x``: the controller's
  ``voltage_x`` is ``u_x``).
"""
from __future__ import annotations

from typing import AbstractSet, Optional

from cranefmi import contract
from orchestration.cosim.rules import Rules
from orchestration.cosim.system import ComponentInfo, Port, unit_text
from orchestration.crane.signals import ROLES, SCENARIO_INPUTS


class CraneRules(Rules):
    """The roles and the signal contract of the crane (:mod:`cranefmi.contract`)."""

    def role_of(self, component: str) -> Optional[str]:
        return component if component in ROLES else None

    def _role(self, info: ComponentInfo) -> Optional[str]:
        return info.role if info.role is not None else self.role_of(info.name)

    def problems(self, info: ComponentInfo, connected: AbstractSet[Port]) -> list[str]:
        """What the contract asks of the role ``info`` fills and it does not give."""
        role = self._role(info)
        if role is None:
            return []
        problems: list[str] = []
        for sig in contract.for_role(role):
            causality = sig.causality_for(role)
            assert causality is not None            # for_role gives the signals the role produces or consumes
            port = info.ports(causality).get(sig.name)
            if port is None:
                var = info.variable(sig.name)
                if var is not None:
                    problems.append(f"{info.label}: {info.name}.{sig.name} is a {var.causality}; the contract "
                                    f"needs an {causality}")
                elif role in sig.required_by:
                    problems.append(f"{info.label} lacks required {causality} {sig.name!r} of the contract "
                                    f"(role {role})")
                continue
            if port.type != sig.type:
                problems.append(f"type mismatch: {port} is {port.type}, the contract's {sig.name} is {sig.type}")
            elif port not in connected and port.unit and sig.unit and port.unit != sig.unit:
                problems.append(f"unit mismatch: {port} {unit_text(port.unit)}, the contract's {sig.name} is "
                                f"{unit_text(sig.unit)} ({info.path.name})")
        return problems

    def quiet(self, info: ComponentInfo, port: Port) -> bool:
        return self._role(info) is not None and port.key in SCENARIO_INPUTS

    def system_name(self, here: ComponentInfo, own: str, there: ComponentInfo, theirs: str) -> Optional[str]:
        role = self._role(here)
        if role is None or not contract.is_signal(theirs) or contract.is_signal(own):
            return None
        sig = contract.signal(theirs)
        return theirs if sig.causality_for(role) and sig.causality_for(self._role(there) or "") else None


#: the rules every crane configuration carries
CRANE_RULES = CraneRules()

__all__ = ["CraneRules", "CRANE_RULES"]
