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
from typing import Optional

from .build import FMU_DIR, RECIPES
from .master import COUPLINGS, Schedule, SystemConfig
from .system import ConfigError, safe_name

#: roles in dataflow (Gauss-Seidel) order: planner -> controller -> plant
ROLES = ("planner", "controller", "plant")

TRAJECTORIES = {"slow": 0, "fast": 1}            # values of the planner's `trajectory` parameter

PAPER_CASES = {
    "I": {"controller": {"feedforward": False}, "planner": {"swing_control": False}},
    "II": {"controller": {"feedforward": True}, "planner": {"swing_control": False}},
    "III": {"controller": {"feedforward": True}, "planner": {"swing_control": True}},
}

#: inputs no component feeds: the scenario's schedules drive them (start value otherwise)
FREE_INPUTS = ("plant.f_wind_x", "plant.f_wind_y")

#: the plant starts where the planner's reference starts (its outputs after initialization)
INIT_LINKS = (("planner", "x_ref", "plant", "x0"), ("planner", "y_ref", "plant", "y0"),
              ("planner", "l_ref", "plant", "l0"))

STOP_WHEN = ("planner", "finished")
STOP_ESTIMATE = ("planner", "t_end")


def default_fmus(fmu_dir: Path = FMU_DIR) -> dict[str, Path]:
    return {role: Path(fmu_dir) / f"{RECIPES[role].model_name}.fmu" for role in ROLES}


def contract() -> tuple[tuple[str, str, str], ...]:
    """Connections of the reference system, from the three variable tables (no name typed here)."""
    from controller_fmu.variables import VARIABLES as controller
    from crane_plant_fmu.variables import VARIABLES as plant
    from planner_fmu.variables import VARIABLES as planner

    tables = {"planner": planner, "controller": controller, "plant": plant}
    out = []
    for target, table in tables.items():
        for var in table:
            if var.causality != "input":
                continue
            for source, other in tables.items():
                if source != target and any(v.name == var.name and v.causality == "output" for v in other):
                    out.append((source, target, var.name))
    return tuple(out)


def paper_case(trajectory: str = "fast", scenario: str = "III", fmus: Optional[dict] = None,
               coupling: str = "gauss-seidel") -> SystemConfig:
    """The SystemConfig of one of the paper's six cases."""
    if trajectory not in TRAJECTORIES:
        raise ConfigError(f"unknown trajectory {trajectory!r}; choose one of {', '.join(TRAJECTORIES)}")
    if scenario not in PAPER_CASES:
        raise ConfigError(f"unknown scenario {scenario!r}; choose one of {', '.join(PAPER_CASES)}")
    params = {role: dict(values) for role, values in PAPER_CASES[scenario].items()}
    params.setdefault("planner", {})["trajectory"] = TRAJECTORIES[trajectory]
    components = default_fmus()
    components.update(fmus or {})
    return SystemConfig(components=components, parameters=params, free_inputs=FREE_INPUTS,
                        init_links=INIT_LINKS, contract=contract(), coupling=coupling,
                        stop_when=STOP_WHEN, stop_estimate=STOP_ESTIMATE)


# -- TOML scenario files -------------------------------------------------------------------------
_TOP_KEYS = {"name", "description", "trajectory", "scenario", "coupling", "stop_time", "max_time",
             "fmus", "parameters", "schedule"}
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
        raise ConfigError(f"{Path(path).name}: unknown key(s) {', '.join(sorted(unknown))}; "
                          f"known: {', '.join(sorted(known))}")
    return data, text


def load_scenario_file(path, base: Optional[SystemConfig] = None) -> tuple[str, SystemConfig]:
    """Read a TOML scenario file; returns (name, SystemConfig).

    Keys: ``name``, ``description``, ``trajectory`` ("slow"/"fast"), ``scenario`` ("I"/"II"/
    "III"), ``coupling``, ``stop_time`` [s] (default: until the planner has finished),
    ``max_time`` [s], ``[fmus]`` role = path (relative to the file), ``[parameters.<role>]``
    name = value, and ``[[schedule]]`` tables with ``input`` ("plant.f_wind_x"), ``times`` [s]
    and ``values`` (held from each time on).
    """
    path = Path(path)
    data, _ = read_toml(path, "scenario", _TOP_KEYS)
    fmus = data.get("fmus", {})
    if not isinstance(fmus, dict):
        raise ConfigError(f"{path.name}: [fmus] must be a table of role = path")
    for role in fmus:
        if role not in ROLES:
            raise ConfigError(f"{path.name}: [fmus] names unknown role {role!r}; roles are {', '.join(ROLES)}")
    fmus = {role: (path.parent / p).resolve() for role, p in fmus.items()}
    cfg = base or paper_case(str(data.get("trajectory", "fast")), str(data.get("scenario", "III")))
    components = dict(cfg.components)
    components.update(fmus)
    params = {role: dict(v) for role, v in cfg.parameters.items()}
    overrides = data.get("parameters", {})
    if not isinstance(overrides, dict):
        raise ConfigError(f"{path.name}: [parameters] must hold one table per role")
    for role, values in overrides.items():
        if role not in ROLES:
            raise ConfigError(f"{path.name}: [parameters.{role}] names unknown role {role!r}")
        if not isinstance(values, dict):
            raise ConfigError(f"{path.name}: [parameters.{role}] must be a table of name = value")
        params.setdefault(role, {}).update(values)
    schedules = []
    for i, entry in enumerate(data.get("schedule", [])):
        if not isinstance(entry, dict):
            raise ConfigError(f"{path.name}: schedule entry {i + 1} must be a table")
        bad = set(entry) - _SCHEDULE_KEYS
        missing = _SCHEDULE_KEYS - set(entry)
        if bad or missing:
            raise ConfigError(f"{path.name}: schedule entry {i + 1}: "
                              + (f"unknown key(s) {', '.join(sorted(bad))}" if bad else
                                 f"missing {', '.join(sorted(missing))}"))
        try:
            times = [float(t) for t in entry["times"]]
            values = [float(v) for v in entry["values"]]
        except (TypeError, ValueError):
            raise ConfigError(f"{path.name}: schedule entry {i + 1}: times and values must be numbers") from None
        schedules.append(Schedule(str(entry["input"]), times, values))
    coupling = str(data.get("coupling", cfg.coupling))
    if coupling not in COUPLINGS:
        raise ConfigError(f"{path.name}: unknown coupling {coupling!r}; choose one of {', '.join(COUPLINGS)}")
    stop_time = data.get("stop_time")
    cfg = replace(cfg, components=components, parameters=params, schedules=schedules, coupling=coupling,
                  stop_time=float(stop_time) if stop_time is not None else None,
                  stop_when=None if stop_time is not None else cfg.stop_when,
                  max_time=float(data.get("max_time", cfg.max_time)))
    return safe_name(str(data.get("name", path.stem)), "scenario name"), cfg
