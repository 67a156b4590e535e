"""``crane describe FMU [--role ROLE]``: an FMU's variables and how they map onto the contract.

One row per variable (causality, type, unit, bounds, start, the contract signal it is or may be,
description), then what the role requires and the FMU lacks.  Without ``--role`` the role is
the one the FMU fits best: the most variables named as, or closest to, the signals the role
produces and consumes.  A variable under a name of its own gets the contract signal closest to
it (:mod:`orchestration.crane.matching`) as a ready ``--rename`` option.
"""
from __future__ import annotations

import argparse
from typing import Any, Optional

from cranefmi import contract
from orchestration.cosim.system import ComponentInfo, load_component
from orchestration.crane.matching import STRONG, assign, fit, score
from orchestration.crane.rules import candidate, rename_option
from orchestration.crane.signals import ROLES

__all__ = ["add_parser", "describe_lines", "guess_role"]

_CAUSALITIES = ("input", "output", "parameter", "calculatedParameter", "local", "independent")


def _signals(role: str, causality: str) -> list[contract.Signal]:
    return [s for s in contract.for_role(role) if s.causality_for(role) == causality]


def guess_role(info: ComponentInfo) -> str:
    """The role ``info`` fits best: contract names with the role's causality count double, then
    the variables the matching pairs closely with the role's other signals."""
    def fitness(role: str) -> tuple[int, int]:
        exact, close = 0, 0
        for causality in ("input", "output"):
            ports = info.ports(causality)
            exact += sum(1 for s in _signals(role, causality) if s.name in ports)
            spare = [candidate(info, p) for p in ports.values() if not contract.is_signal(p.key)]
            close += fit(spare, [s for s in _signals(role, causality) if s.name not in ports])
        return 2 * exact + close, exact

    return max(ROLES, key=fitness)


def _suggestions(info: ComponentInfo, role: str) -> dict[str, str]:
    """``{own name: signal}`` for the variables under names of their own that are close to a signal."""
    out: dict[str, str] = {}
    for causality in ("input", "output"):
        ports = info.ports(causality)
        spare = [candidate(info, p) for p in ports.values() if not contract.is_signal(p.key)]
        free = [s for s in _signals(role, causality) if s.name not in ports]
        by_own = {c.name: c for c in spare}
        out.update({own: names[0] for own, names in assign(spare, free, alternatives=0).items()
                    if (score(by_own[own], contract.signal(names[0])) or 0.0) >= STRONG})
    return out


def _mapping(info: ComponentInfo, role: str, name: str, causality: str, hints: dict[str, str]) -> str:
    """What variable ``name`` is in the contract, as the table's 'contract' column says it."""
    if contract.is_signal(name):
        sig = contract.signal(name)
        expected = sig.causality_for(role)
        need = " (required)" if role in sig.required_by else ""
        if expected == causality:
            other = sig.consumers if causality == "output" else (sig.producer,)
            return f"= {name}{need}, {'to' if causality == 'output' else 'from'} {', '.join(other) or 'results'}"
        if expected is None:
            return f"{name}: not a signal of the {role}"
        return f"{name}: the contract needs an {expected}"
    if name in hints:
        return f"~ {hints[name]}? {rename_option(info, name, hints[name])}"
    return "-"


def _number(value: object) -> str:
    return "" if value is None else str(value)


def describe_lines(path: str, role: Optional[str] = None) -> list[str]:
    """The lines ``crane describe`` prints for the FMU ``path`` in ``role`` (None: the best fit)."""
    guessed = role is None
    info = load_component(role or "fmu", path)
    role = role or guess_role(info)
    info = load_component(role, path, role)
    md = info.model_description
    how = "fits best; choose another with --role" if guessed else "as given"
    lines = [f"{info.path.name}: {md.modelName}, FMI {md.fmiVersion} co-simulation, "
             f"{md.generationTool or 'unknown tool'}; role {role} ({how})"]
    if md.description:
        lines.append(f"  {md.description}")
    hints = _suggestions(info, role)
    header = ("causality", "name", "type", "unit", "min", "max", "start", "contract", "description")
    rows = []
    order = {c: i for i, c in enumerate(_CAUSALITIES)}
    for v in sorted(md.modelVariables, key=lambda v: order.get(v.causality, len(order))):
        unit = v.unit or getattr(v.declaredType, "unit", None)
        rows.append((v.causality, v.name, v.type, unit or "", _number(v.min), _number(v.max), _number(v.start),
                     _mapping(info, role, v.name, v.causality, hints), v.description or ""))
    widths = [max(len(str(r[i])) for r in [header, *rows]) for i in range(len(header) - 1)]
    for row in [header, *rows]:
        lines.append("  " + "  ".join(str(c).ljust(w) for c, w in zip(row, widths)) + "  " + row[-1])
    lines += _missing_lines(info, role, hints)
    return [line.rstrip() for line in lines]


def _missing_lines(info: ComponentInfo, role: str, hints: dict[str, str]) -> list[str]:
    """What the role requires that the FMU lacks, with the rename that would give it."""
    required = contract.required(role)
    missing = [s for s in required if getattr(info.variable(s.name), "causality", None) != s.causality_for(role)]
    if not missing:
        return [f"required by the contract (role {role}): all {len(required)} declared"]
    by_signal = {signal: own for own, signal in hints.items()}
    items = [f"{s.name} ({s.causality_for(role)}" + (f"; closest: {rename_option(info, by_signal[s.name], s.name)})"
                                                    if s.name in by_signal else ")") for s in missing]
    return [f"required by the contract (role {role}), missing {len(missing)} of {len(required)}: {', '.join(items)}"]


def _cmd_describe(args: argparse.Namespace) -> int:
    for line in describe_lines(args.fmu, args.role):
        print(line)
    return 0


def add_parser(sub: "argparse._SubParsersAction[Any]") -> argparse.ArgumentParser:
    """Register ``crane describe`` with the subcommands ``sub``."""
    d = sub.add_parser("describe", help="list an FMU's variables (causality, type, unit, bounds, start, "
                                        "description) and how they map onto the contract")
    d.add_argument("fmu", metavar="FMU", help="the FMU file")
    d.add_argument("--role", choices=ROLES, help="the role to map it onto (default: the one it fits best)")
    d.set_defaults(func=_cmd_describe)
    return d
