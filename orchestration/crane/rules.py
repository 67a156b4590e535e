"""The crane's rules for the co-simulation core: its roles and its signal contract, as data.

:class:`CraneRules` is the :class:`~orchestration.cosim.rules.Rules` of a crane system, built from
:mod:`cranefmi.contract`.  Every crane configuration carries it (``SystemConfig.rules``):

* a component named after a role (planner, controller, plant) fills that role;
* a signal the contract requires of a role, missing from its FMU, is an error naming the role,
  the FMU and the signal; a contract signal declared with another causality, another type or
  (unconnected) another unit is an error too;
* a scenario input (the wind) that nothing feeds keeps its start value without a warning;
* an input that nothing feeds, under a name that is no contract signal, while a contract signal
  its role reads goes unconsumed, cannot be what the user meant: it is refused, with the
  ``--rename`` lines that would connect it (:mod:`orchestration.crane.matching` finds them by
  name, unit and description), unless it is allowed unconnected; a missing required signal
  names the FMU's own variable that is closest to it the same way;
* an explicit connection (an SSD's) from an FMU's own name to a contract name gives that FMU's
  variable the contract name (``controller.voltage_x -> plant.u_x``: the controller's
  ``voltage_x`` is ``u_x``).
"""
from __future__ import annotations

from typing import AbstractSet, Optional, Sequence

from cranefmi import contract
from orchestration.cosim.rules import Rules
from orchestration.cosim.system import ComponentInfo, Port, unit_text
from orchestration.crane.matching import Candidate, assign
from orchestration.crane.signals import ROLES, SCENARIO_INPUTS


def candidate(info: ComponentInfo, port: Port) -> Candidate:
    """What the matching knows of ``port``: its own name, its description, its declared unit."""
    var = info.variable(port.key)
    return Candidate(port.name, (var.description or "") if var is not None else "", port.unit, port.type)


def rename_option(info: ComponentInfo, own: str, name: str) -> str:
    """``--rename controller.xm=x_meas``: the command-line option mapping ``own`` to ``name``."""
    return f"--rename {info.name}.{own}={name}"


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
        hints = self._missing_hints(info, role)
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
                                    f"(role {role}){hints.get(sig.name, '')}")
                continue
            if port.type != sig.type:
                problems.append(f"type mismatch: {port} is {port.type}, the contract's {sig.name} is {sig.type}")
            elif port not in connected and port.unit and sig.unit and port.unit != sig.unit:
                problems.append(f"unit mismatch: {port} {unit_text(port.unit)}, the contract's {sig.name} is "
                                f"{unit_text(sig.unit)} ({info.path.name})")
        return problems

    def _missing_hints(self, info: ComponentInfo, role: str) -> dict[str, str]:
        """``{required signal: "; closest: --rename ..."}`` for the required signals ``info`` lacks,
        from its variables of that causality whose names are no contract signal."""
        keys = {p.name: p.key for causality in ("input", "output") for p in info.ports(causality).values()}
        return {signal: (f"; closest: {rename_option(info, own, signal)}" if own != signal else
                         f"; the FMU's {own} is renamed to {keys[own]!r}: drop that rename")
                for signal, own in self._closest_for_missing(info, role).items()}

    def _closest_for_missing(self, info: ComponentInfo, role: str) -> dict[str, str]:
        """``{required signal: own name}``: the closest variable of the same causality, whose name
        is no contract signal, for each required signal that ``info`` lacks."""
        out: dict[str, str] = {}
        for causality in ("input", "output"):
            missing = [s for s in contract.required(role) if s.causality_for(role) == causality
                       and info.variable(s.name) is None]
            spare = [candidate(info, p) for p in info.ports(causality).values() if not contract.is_signal(p.key)]
            if missing and spare:
                out.update({names[0]: own for own, names in assign(spare, missing, alternatives=0).items()})
        return out

    def unfed_problems(self, info: ComponentInfo, unfed: Sequence[Port],
                       components: Sequence[ComponentInfo]) -> list[str]:
        """Inputs of ``info`` under names of their own, fed by nothing, while a contract signal its
        role reads is produced and goes unconsumed: refused, with the renames that connect them."""
        role = self._role(info)
        own = [p for p in unfed if not contract.is_signal(p.key)]
        offered = self._offered(info, role, components) if role is not None and own else {}
        chosen = assign([candidate(info, p) for p in own], [contract.signal(n) for n in offered])
        lines, options = [], []
        for port in own:
            names = chosen.get(port.name)
            if not names:
                continue
            options.append(rename_option(info, port.name, names[0]))
            lines.append(f"{port} has no producer while {offered[names[0]]} goes unconsumed: {options[-1]}"
                         + (f" (else {', '.join(names[1:])})" if names[1:] else ""))
        if lines:
            # the required outputs it lacks too, so that one paste connects the component
            options += [rename_option(info, own, signal) for signal, own in
                        self._closest_for_missing(info, role).items() if own != signal] if role else []
            first = next(p for p in own if p.name in chosen)
            lines.append(f"to connect them all: {' '.join(options)}; to keep an input at its start value on "
                         f"purpose: --allow-unconnected {info.name}.{first.name}")
        return lines

    def _offered(self, info: ComponentInfo, role: str, components: Sequence[ComponentInfo]) -> dict[str, Port]:
        """``{signal: producer's port}``: the contract signals ``role`` reads that another component
        produces and ``info`` does not read under that name."""
        producers = {self._role(c): c for c in components if c is not info}
        read = set(info.ports("input"))
        offered: dict[str, Port] = {}
        for sig in contract.for_role(role):
            source = producers.get(sig.producer)
            port = source.ports("output").get(sig.name) if source is not None else None
            if sig.causality_for(role) == "input" and sig.name not in read and port is not None:
                offered[sig.name] = port
        return offered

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
