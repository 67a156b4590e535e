"""What makes two runs the same: the configuration a run folder holds, and its hash.

A run folder belongs to the configuration that made it.  :class:`RunIdentity` is that
configuration as plain data (every field of the :class:`~orchestration.cosim.config.SystemConfig`
plus what the run adds to it: the engine, the real-time pacing, whether figures are drawn),
its hash, and the command line that asked for it.  Two runs are the same when their hashes are
equal; :meth:`RunIdentity.differences` names the settings where two differ, for the message
that refuses a run into another configuration's folder.

An FMU counts by its path.  A system read from an SSP archive is extracted into a new
temporary folder every time: ``roots`` names such a folder by something that stays (the
archive's own hash), so that the same archive is the same configuration.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

import numpy as np

from orchestration.cosim.config import SystemConfig

__all__ = ["RunIdentity", "file_hash", "describe"]

#: hex digits of the hash kept
HASH_DIGITS = 16


def file_hash(path: str | Path) -> str:
    """The SHA-256 of a file's bytes, in hex (the first :data:`HASH_DIGITS` digits)."""
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()[:HASH_DIGITS]


def _plain(value: Any, roots: Mapping[Path, str]) -> Any:
    """``value`` as JSON data: dataclasses as dicts, paths as text (under ``roots``' names)."""
    if isinstance(value, Path):
        for root, label in roots.items():
            if value == root or root in value.parents:
                return f"{label}/{value.relative_to(root).as_posix()}"
        return str(value)
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _plain(getattr(value, f.name), roots) for f in dataclasses.fields(value)}
    if isinstance(value, Mapping):
        return {str(k): _plain(v, roots) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v, roots) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return type(value).__qualname__        # an object such as the domain's rules: by its kind


def _digest(config: Mapping[str, Any]) -> str:
    text = json.dumps(config, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:HASH_DIGITS]


@dataclass(frozen=True)
class RunIdentity:
    """The configuration of one run, its hash and the command that asked for it.

    Attributes
    ----------
    config : dict
        Every setting that decides what the run writes, as JSON data.
    config_hash : str
        The hash of ``config`` (:data:`HASH_DIGITS` hex digits): equal for the same configuration.
    command : str or None
        The command line, as typed (None when a script ran it).
    """

    config: dict[str, Any]
    config_hash: str
    command: Optional[str] = field(default=None, compare=False)

    @classmethod
    def of(cls, cfg: SystemConfig, engine: str = "fmpy", realtime: Optional[Mapping[str, Any]] = None,
           figures: bool = True, command: Optional[str] = None,
           roots: Optional[Mapping[str | Path, str]] = None) -> "RunIdentity":
        """The identity of running ``cfg`` on ``engine``, paced by ``realtime`` ({"factor", "strict"},
        None: not paced), with or without figures; ``roots`` names temporary folders by what stays."""
        named = {Path(k): v for k, v in (roots or {}).items()}
        config = {"system": _plain(cfg, named), "engine": engine,
                  "realtime": dict(realtime) if realtime is not None else None, "figures": bool(figures)}
        return cls(config=config, config_hash=_digest(config), command=command)

    @classmethod
    def from_record(cls, record: Mapping[str, Any]) -> Optional["RunIdentity"]:
        """The identity a folder recorded (:meth:`record`), or None if the record holds none."""
        config, digest = record.get("config"), record.get("config_hash")
        if not isinstance(config, dict) or not isinstance(digest, str):
            return None
        command = record.get("command")
        return cls(config=config, config_hash=digest, command=command if isinstance(command, str) else None)

    def record(self) -> dict[str, Any]:
        """The identity as JSON data, as the folder keeps it."""
        return {"command": self.command, "config_hash": self.config_hash, "config": self.config}

    def differences(self, other: "RunIdentity") -> list[str]:
        """The settings in which ``other`` differs from this one (``stop_time``, ``parameters``, ...)."""
        mine, theirs = _flat(self.config), _flat(other.config)
        return [key for key in dict.fromkeys([*mine, *theirs]) if mine.get(key) != theirs.get(key)]


def _flat(config: Mapping[str, Any]) -> dict[str, Any]:
    """The system's settings beside the run's own, on one level (``stop_time``, ``engine``, ...)."""
    system = config.get("system")
    out = {k: v for k, v in config.items() if k != "system"}
    if isinstance(system, Mapping):
        out.update(system)
    return out


def describe(names: Sequence[str]) -> str:
    """``stop_time, parameters and record``: a list of settings in a sentence."""
    names = list(names)
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]
