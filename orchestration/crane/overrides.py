"""Overrides of a system from the command line or a file: parameters and renamed signals per role.

``--set ROLE.PARAMETER=VALUE`` (:func:`parse_set`, the value a TOML value) and
``--rename ROLE.FMU_NAME=CONTRACT_NAME`` (:func:`parse_rename`) are parsed here, once, and
merged into a configuration by :func:`with_parameters` and :func:`with_renames`;
``--allow-unconnected ROLE.INPUT`` by :func:`with_allowed_unconnected`; a scenario or
sweep file's ``[parameters.<role>]`` tables merge the same way (:func:`merged`).  Later values
win, role by role and name by name.
"""
from __future__ import annotations

import tomllib
from collections.abc import Iterable, Mapping
from dataclasses import replace
from typing import Any, TypeVar

from orchestration.cosim.config import SystemConfig
from orchestration.cosim.errors import ConfigError
from orchestration.cosim.names import did_you_mean
from orchestration.crane.signals import ROLES

__all__ = ["parse_set", "parse_rename", "merged", "with_parameters", "with_renames", "with_allowed_unconnected"]

_V = TypeVar("_V")


def _split(item: str, where: str, form: str, text_needed: bool = False) -> tuple[str, str, str]:
    """``ROLE.NAME=TEXT`` -> (role, name, text); ConfigError naming ``form`` if it is not that (or,
    with ``text_needed``, if TEXT is blank), or if ROLE is not a role."""
    left, sep, text = str(item).partition("=")
    role, dot, name = left.strip().partition(".")
    if not sep or not dot or not name or (text_needed and not text.strip()):
        raise ConfigError(f"{where} {item!r}: write {form}")
    if role not in ROLES:
        raise ConfigError(f"{where} {item!r}: unknown role {role!r}{did_you_mean(role, ROLES)}; "
                          f"roles are {', '.join(ROLES)}")
    return role, name.strip(), text


def parse_set(items: Iterable[str], where: str = "--set") -> dict[str, dict[str, Any]]:
    """``["plant.m=1.2", ...]`` -> ``{"plant": {"m": 1.2}}``; values are TOML values."""
    out: dict[str, dict[str, Any]] = {}
    for item in items:
        role, name, text = _split(item, where, "ROLE.PARAMETER=VALUE, e.g. plant.m=1.2")
        try:
            value = tomllib.loads(f"v = {text.strip()}")["v"]
        except tomllib.TOMLDecodeError:
            raise ConfigError(f"{where} {item!r}: {text.strip()!r} is not a value (a number, true/false, "
                              "or a quoted string)") from None
        out.setdefault(role, {})[name] = value
    return out


def parse_rename(items: Iterable[str], where: str = "--rename") -> dict[str, dict[str, str]]:
    """``["controller.voltage_x=u_x", ...]`` -> ``{"controller": {"voltage_x": "u_x"}}``."""
    out: dict[str, dict[str, str]] = {}
    for item in items:
        role, own, new = _split(item, where, "ROLE.FMU_NAME=CONTRACT_NAME, e.g. controller.voltage_x=u_x",
                                text_needed=True)
        out.setdefault(role, {})[own] = new.strip()
    return out


def merged(base: Mapping[str, Mapping[str, _V]], *updates: Mapping[str, Mapping[str, _V]]) -> dict[str, dict[str, _V]]:
    """``base`` with every update merged in, role by role: ``{role: {name: value}}`` (new dicts)."""
    out = {role: dict(values) for role, values in base.items()}
    for update in updates:
        for role, values in update.items():
            out.setdefault(role, {}).update(values)
    return out


def with_parameters(cfg: SystemConfig, overrides: Mapping[str, Mapping[str, Any]]) -> SystemConfig:
    """``cfg`` with the explicit parameters ``{role: {name: value}}`` set over its own."""
    return replace(cfg, parameters=merged(cfg.parameters, overrides))


def with_renames(cfg: SystemConfig, renames: Mapping[str, Mapping[str, str]]) -> SystemConfig:
    """``cfg`` with the renames ``{role: {FMU name: contract name}}`` added to its own."""
    return replace(cfg, renames=merged(cfg.renames, renames))


def with_allowed_unconnected(cfg: SystemConfig, items: Iterable[str],
                             where: str = "--allow-unconnected") -> SystemConfig:
    """``cfg`` with the inputs ``["controller.xm", ...]`` kept at their start value on purpose."""
    labels = []
    for item in items:
        role, dot, name = str(item).strip().partition(".")
        if not dot or not name.strip() or "=" in name:
            raise ConfigError(f"{where} {item!r}: write ROLE.INPUT, e.g. controller.xm")
        if role not in ROLES:
            raise ConfigError(f"{where} {item!r}: unknown role {role!r}{did_you_mean(role, ROLES)}; "
                              f"roles are {', '.join(ROLES)}")
        labels.append(f"{role}.{name.strip()}")
    return replace(cfg, allow_unconnected=tuple(dict.fromkeys(cfg.allow_unconnected + tuple(labels))))
