"""Scenarios as data: the paper's six cases and TOML scenario files.

A scenario names which FMU fills each role, parameter overrides per component, input
schedules (wind on the load), stop time and coupling.  The paper's cases (section 6.2)::

    scenario  feedforward (controller)  load swing control (planner)
    I         off                       off
    II        on                        off
    III       on                        on

each for the ``slow`` and the ``fast`` trajectory of Table 2.  Unknown keys, unknown
components and unknown parameters are errors (checked against the model descriptions
by the master at start-up).
"""
from __future__ import annotations

import tomllib
from dataclasses import replace
from pathlib import Path
from typing import Mapping, Optional

from cranefmi import contract
from orchestration.cosim.config import COUPLINGS, Schedule, SystemConfig
from orchestration.cosim.errors import ConfigError
from orchestration.cosim.names import did_you_mean
from orchestration.cosim.system import safe_name
from orchestration.crane.fmus import fmu_paths
from orchestration.crane.overrides import merged
from orchestration.crane.rules import CRANE_RULES

#: roles in dataflow (Gauss-Seidel) order: planner -> controller -> plant
ROLES = contract.ROLES

TRAJECTORIES = {"slow": 0, "fast": 1}            # values of the planner's `trajectory` parameter

PAPER_CASES = {
    "I": {"controller": {"feedforward": False}, "planner": {"swing_control": False}},
    "II": {"controller": {"feedforward": True}, "planner": {"swing_control": False}},
    "III": {"controller": {"feedforward": True}, "planner": {"swing_control": True}},
}

#: inputs no component feeds: the scenario's schedules drive them (start value otherwise)
FREE_INPUTS = tuple(f"{s.consumers[0]}.{s.name}" for s in contract.scenario_inputs())

#: the plant starts where the planner's reference starts (its outputs after initialization)
INIT_LINKS = (("planner", "x_ref", "plant", "x0"), ("planner", "y_ref", "plant", "y0"),
              ("planner", "l_ref", "plant", "l0"))

STOP_WHEN = ("planner", "finished")
STOP_ESTIMATE = ("planner", "t_end")


def default_fmus(folder: Optional[str | Path] = None) -> dict[str, Path]:
    """{role: path} of the project's own FMUs in ``folder`` (default: see :func:`~orchestration.crane.fmus.fmu_dir`)."""
    return fmu_paths(ROLES, folder)


def paper_case(trajectory: str = "fast", scenario: str = "III", fmus: Optional[Mapping[str, Path]] = None,
               coupling: str = "gauss-seidel") -> SystemConfig:
    """The SystemConfig of one of the paper's six cases.

    The scenario's switches and the trajectory are *presets*: they apply to the FMUs that
    declare them, so a third-party controller or planner runs the same case without them.
    """
    if trajectory not in TRAJECTORIES:
        raise ConfigError(f"unknown trajectory {trajectory!r}; choose one of {', '.join(TRAJECTORIES)}")
    if scenario not in PAPER_CASES:
        raise ConfigError(f"unknown scenario {scenario!r}; choose one of {', '.join(PAPER_CASES)}")
    presets: dict[str, dict[str, object]] = {role: dict(values) for role, values in PAPER_CASES[scenario].items()}
    presets.setdefault("planner", {})["trajectory"] = TRAJECTORIES[trajectory]
    components = default_fmus()
    components.update(fmus or {})
    return SystemConfig(components=components, presets=presets, free_inputs=FREE_INPUTS,
                        init_links=INIT_LINKS, coupling=coupling,
                        stop_when=STOP_WHEN, stop_estimate=STOP_ESTIMATE, rules=CRANE_RULES)


# -- TOML scenario files -------------------------------------------------------------------------
_TOP_KEYS = {"name", "description", "trajectory", "scenario", "coupling", "stop_time", "max_time",
             "output_interval", "record", "fmus", "parameters", "rename", "allow_unconnected", "schedule"}
_SCHEDULE_KEYS = {"input", "times", "values"}


def read_toml(path: Path, what: str, known: set[str]) -> tuple[dict, str]:
    """The TOML file ``path`` as (data, text), or ConfigError; keys outside ``known`` are errors.

    ``what`` names the kind of file in the messages ("scenario", "sweep").
    """
    try:
        text = Path(path).read_text()
    except FileNotFoundError:
        raise ConfigError(f"{what} file {path} does not exist") from None
    except OSError as err:
        raise ConfigError(f"{what} file {path} cannot be read: {err.strerror}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise ConfigError(f"{what} file {path} is not valid TOML: {err}") from None
    unknown = set(data) - known
    if unknown:
        raise ConfigError(f"{Path(path).name}: unknown key(s) "
                          f"{', '.join(k + did_you_mean(k, known) for k in sorted(unknown))}; "
                          f"known: {', '.join(sorted(known))}")
    return data, text


def _number(value) -> bool:
    """A TOML integer or float (a boolean is not a number here)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _tables(path: Path, data: dict, key: str, problems: list[str]) -> dict[str, dict]:
    """``[key.<role>]`` tables of a scenario file, checked for roles and shape."""
    tables = data.get(key, {})
    if not isinstance(tables, dict):
        problems.append(f"{path.name}: [{key}] must hold one table per role")
        return {}
    out = {}
    for role, values in tables.items():
        if role not in ROLES:
            problems.append(f"{path.name}: [{key}.{role}] names unknown role {role!r}{did_you_mean(role, ROLES)}; "
                            f"roles are {', '.join(ROLES)}")
        elif not isinstance(values, dict):
            problems.append(f"{path.name}: [{key}.{role}] must be a table of name = value")
        else:
            out[role] = values
    return out


def _schedules(path: Path, entries: object, problems: list[str]) -> list[Schedule]:
    schedules: list[Schedule] = []
    if not isinstance(entries, list):
        problems.append(f"{path.name}: [[schedule]] entries must be tables")
        return schedules
    for i, entry in enumerate(entries):
        where = f"{path.name}: schedule entry {i + 1}"
        if not isinstance(entry, dict):
            problems.append(f"{where} must be a table")
            continue
        bad, missing = set(entry) - _SCHEDULE_KEYS, _SCHEDULE_KEYS - set(entry)
        if bad or missing:
            problems.append(f"{where}: " + (f"unknown key(s) {', '.join(k + did_you_mean(k, _SCHEDULE_KEYS) for k in sorted(bad))}" if bad else
                                            f"missing {', '.join(sorted(missing))}"))
            continue
        times, values = entry["times"], entry["values"]
        if not (isinstance(times, list) and isinstance(values, list)
                and all(_number(v) for v in times + values)) or not isinstance(entry["input"], str):
            problems.append(f"{where}: input must be a string, times and values lists of numbers")
            continue
        schedules.append(Schedule(entry["input"], [float(t) for t in times], [float(v) for v in values]))
    return schedules


def _check_values(path: Path, data: dict, problems: list[str]) -> None:
    """The scenario file's strings, numbers of seconds and record patterns, checked."""
    for key in ("name", "description", "trajectory", "scenario", "coupling"):
        if key in data and not isinstance(data[key], str):
            problems.append(f"{path.name}: {key} must be a string, got {data[key]!r}")
    for key in ("stop_time", "max_time", "output_interval"):
        if key in data and not _number(data[key]):
            problems.append(f"{path.name}: {key} must be a number of seconds, got {data[key]!r}")
    allowed = data.get("allow_unconnected", [])
    if not (isinstance(allowed, list) and all(isinstance(a, str) and "." in a for a in allowed)):
        problems.append(f"{path.name}: allow_unconnected must be a list of \"role.input\" strings, got {allowed!r}")
    record = data.get("record")
    if record is not None and not (isinstance(record, str) or (
            isinstance(record, list) and record and all(isinstance(r, str) for r in record))):
        problems.append(f"{path.name}: record must be a list of patterns over <component>.<variable> "
                        f"(or one comma-separated string), got {record!r}")


def _fmus(path: Path, data: dict, problems: list[str]) -> dict:
    """The ``[fmus]`` table (role = path), checked; empty if it is not a table."""
    fmus = data.get("fmus", {})
    if not isinstance(fmus, dict):
        problems.append(f"{path.name}: [fmus] must be a table of role = path")
        return {}
    for role, fmu in list(fmus.items()):
        if role not in ROLES:
            problems.append(f"{path.name}: [fmus] names unknown role {role!r}{did_you_mean(role, ROLES)}; "
                            f"roles are {', '.join(ROLES)}")
        elif not isinstance(fmu, str):
            problems.append(f"{path.name}: [fmus] {role} must be a path string")
    return fmus


def load_scenario_file(path: str | Path, base: Optional[SystemConfig] = None) -> tuple[str, SystemConfig]:
    """Read a TOML scenario file; returns (name, SystemConfig).

    Keys: ``name``, ``description``, ``trajectory`` ("slow"/"fast"), ``scenario`` ("I"/"II"/
    "III"), ``coupling``, ``stop_time`` [s] (default: until the planner has finished, else the
    planner FMU's DefaultExperiment stopTime), ``max_time`` [s], ``output_interval`` [s] and ``record``
    (globs over ``<component>.<variable>``) for what results.csv holds, ``[fmus]`` role = path
    (relative to the file), ``[parameters.<role>]`` name = value, ``[rename.<role>]``
    fmu_name = "contract_name", ``allow_unconnected`` (``["controller.xm"]``: inputs kept at their
    start value on purpose), and ``[[schedule]]`` tables with ``input`` ("plant.f_wind_x"),
    ``times`` [s] and ``values`` (held from each time on).  Every problem of the file is
    reported at once.
    """
    path = Path(path)
    data, _ = read_toml(path, "scenario", _TOP_KEYS)
    problems: list[str] = []
    _check_values(path, data, problems)
    fmus = _fmus(path, data, problems)
    overrides = _tables(path, data, "parameters", problems)
    renames = _tables(path, data, "rename", problems)
    for role, mapping in renames.items():
        for own, new in mapping.items():
            if not isinstance(new, str):
                problems.append(f"{path.name}: [rename.{role}] {own} must map to a contract name string")
    schedules = _schedules(path, data.get("schedule", []), problems)
    coupling = data.get("coupling", base.coupling if base else "gauss-seidel")
    if isinstance(coupling, str) and coupling not in COUPLINGS:
        problems.append(f"{path.name}: unknown coupling {coupling!r}; choose one of {', '.join(COUPLINGS)}")
    if problems:
        raise ConfigError(problems)
    cfg = base or paper_case(data.get("trajectory", "fast"), data.get("scenario", "III"))
    components = dict(cfg.components)
    components.update({role: (path.parent / p).resolve() for role, p in fmus.items()})
    record = data.get("record")
    stop_time = data.get("stop_time")
    cfg = replace(cfg, components=components, parameters=merged(cfg.parameters, overrides),
                  renames=merged(cfg.renames, renames), schedules=schedules,
                  allow_unconnected=tuple(dict.fromkeys(cfg.allow_unconnected + tuple(data.get("allow_unconnected", [])))),
                  coupling=coupling, stop_time=float(stop_time) if stop_time is not None else None,
                  stop_when=None if stop_time is not None else cfg.stop_when,
                  max_time=float(data.get("max_time", cfg.max_time)),
                  output_interval=data.get("output_interval", cfg.output_interval),
                  record=(tuple(record.split(",")) if isinstance(record, str) else tuple(record)) if record
                  else cfg.record)
    return safe_name(str(data.get("name", path.stem)), "scenario name"), cfg
