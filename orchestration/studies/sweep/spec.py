"""The sweep file: :func:`load_sweep_file` reads and checks it into a :class:`SweepSpec`.

The format (base case, ``runs``, ``seed``, fixed overrides, distributions, ``[gust]``,
``[bounds]``, ``[settling]``) is documented in ``docs/sweeps.md``.  The file is read with
``tomllib`` and checked against the FMUs' model descriptions; nothing is run, and nothing in
it is evaluated.  Every problem is one :class:`~orchestration.cosim.errors.ConfigError` line,
found in the order of the file's parts: the base case, the runs and the seed, the
distributions (:mod:`.distributions`), the gust, the bounds and the settling band.
"""
from __future__ import annotations

import fnmatch
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Optional

from orchestration.cosim.config import SystemConfig
from orchestration.cosim.errors import ConfigError
from orchestration.cosim.system import ComponentInfo, load_component, safe_name
from orchestration.crane.overrides import merged
from orchestration.crane.scenarios import ROLES, load_scenario_file, paper_case, read_toml
from orchestration.studies.sweep.distributions import (
    DIST_KINDS,
    Distribution,
    check_range,
    is_number,
    parse_distribution,
)

__all__ = ["GUST_KEYS", "GUST_TARGETS", "SweepSpec", "load_sweep_file"]

#: the keys of ``[gust]``, in draw order
GUST_KEYS = ("amplitude", "direction", "start", "duration")
#: the inputs a gust drives
GUST_TARGETS = ("plant.f_wind_x", "plant.f_wind_y")
_TOP_KEYS = {"name", "description", "trajectory", "scenario", "scenario_file", "coupling", "stop_time",
             "max_time", "runs", "seed", "fmus", "parameters", "distributions", "gust", "bounds", "settling"}
_BOUNDS = {"end_error_mm": 1.0, "u_V": 24.0}
_SETTLING = {"position_mm": 1.0, "swing_deg": None}


@dataclass
class SweepSpec:
    """A parsed and checked sweep file."""

    name: str
    path: Path
    base: SystemConfig
    runs: int
    seed: int
    #: (label "component.parameter", distribution), in draw order (globs expanded)
    distributions: list[tuple[str, Distribution]]
    #: gust key -> number or Distribution; None without a [gust] table
    gust: Optional[dict[str, Any]] = None
    bounds: dict = field(default_factory=lambda: dict(_BOUNDS))
    settling: dict = field(default_factory=lambda: dict(_SETTLING))
    #: whether each run gets its own plant.noise_seed
    per_run_noise_seed: bool = False
    text: str = ""

    @property
    def columns(self) -> list[str]:
        """Parameter columns of runs.csv."""
        cols = [label for label, _ in self.distributions]
        if self.gust is not None:
            cols += [f"gust.{k}" for k in GUST_KEYS]
        if self.per_run_noise_seed:
            cols.append("plant.noise_seed")
        return cols


def _expect_table(path: Path, data: dict, key: str) -> dict:
    value = data.get(key, {})
    if not isinstance(value, dict):
        raise ConfigError(f"{path.name}: {key} must be a table")
    return value


def _options(path: Path, data: dict, key: str, defaults: dict) -> dict:
    table = _expect_table(path, data, key)
    unknown = set(table) - set(defaults)
    if unknown:
        raise ConfigError(f"{path.name}: [{key}] has unknown key(s) {', '.join(sorted(unknown))}; "
                          f"known: {', '.join(defaults)}")
    out = dict(defaults)
    for k, v in table.items():
        if not is_number(v) or not v > 0:
            raise ConfigError(f"{path.name}: [{key}] {k} must be a positive number; got {v!r}")
        out[k] = float(v)
    return out


# -- the base case -----------------------------------------------------------------------------------
def _scenario(path: Path, data: dict) -> SystemConfig:
    """The case the sweep varies: a scenario file's, or a paper case."""
    if "scenario_file" not in data:
        return paper_case(str(data.get("trajectory", "fast")), str(data.get("scenario", "III")))
    if "trajectory" in data or "scenario" in data:
        raise ConfigError(f"{path.name}: scenario_file and trajectory/scenario are exclusive "
                          "(set them in the scenario file)")
    if not isinstance(data["scenario_file"], str):
        raise ConfigError(f"{path.name}: scenario_file must be a path")
    _, base = load_scenario_file(path.parent / data["scenario_file"])
    return base


def _per_role(path: Path, data: dict, key: str, kind: type, unknown: str, wrong: str) -> dict:
    """The table ``[key]``: one entry per role, each a ``kind``.  ``unknown`` and ``wrong`` are the
    messages (``str.format`` with ``file``, ``role`` and ``roles``) of an entry that names no role
    and of one of another kind."""
    table = _expect_table(path, data, key)
    for role, value in table.items():
        if role not in ROLES:
            raise ConfigError(unknown.format(file=path.name, role=role, roles=", ".join(ROLES)))
        if not isinstance(value, kind):
            raise ConfigError(wrong.format(file=path.name, role=role))
    return table


def _components(path: Path, data: dict, base: SystemConfig) -> dict[str, Path]:
    """The base case's FMUs with those of ``[fmus]`` (paths relative to the file)."""
    fmus = _per_role(path, data, "fmus", str, "{file}: [fmus] names unknown role {role!r}; roles are {roles}",
                     "{file}: [fmus] {role} must be a path")
    components = dict(base.components)
    components.update({role: (path.parent / p).resolve() for role, p in fmus.items()})
    return components


def _parameters(path: Path, data: dict, base: SystemConfig) -> tuple[dict[str, dict], set[str]]:
    """The base case's parameters with those of ``[parameters.<role>]``, and the labels fixed there."""
    tables = _per_role(path, data, "parameters", dict, "{file}: [parameters.{role}] names unknown role {role!r}",
                       "{file}: [parameters.{role}] must be a table of name = value")
    fixed = {f"{role}.{name}" for role, values in tables.items() for name in values}
    return merged(base.parameters, tables), fixed


def _base_case(path: Path, data: dict) -> tuple[SystemConfig, set[str]]:
    """The system every run starts from (base case, FMUs, fixed parameters, coupling, stop and
    maximum time), and the parameter labels fixed in the file."""
    base = _scenario(path, data)
    components = _components(path, data, base)
    params, fixed = _parameters(path, data, base)
    coupling = data.get("coupling", base.coupling)
    stop_time = data.get("stop_time")
    if stop_time is not None and not is_number(stop_time):
        raise ConfigError(f"{path.name}: stop_time must be a number of seconds")
    max_time = data.get("max_time", base.max_time)
    if not is_number(max_time):
        raise ConfigError(f"{path.name}: max_time must be a number of seconds")
    base = replace(base, components=components, parameters=params, coupling=str(coupling),
                   stop_time=float(stop_time) if stop_time is not None else base.stop_time,
                   stop_when=None if stop_time is not None else base.stop_when, max_time=float(max_time))
    return base, fixed


def _runs_and_seed(path: Path, data: dict) -> tuple[int, int]:
    runs = data.get("runs")
    if not isinstance(runs, int) or isinstance(runs, bool) or runs < 1:
        raise ConfigError(f"{path.name}: runs must be a positive integer; got {runs!r}")
    seed = data.get("seed", 0)
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise ConfigError(f"{path.name}: seed must be a non-negative integer; got {seed!r}")
    return runs, seed


# -- the distributions -------------------------------------------------------------------------------
def _flatten_distributions(path: Path, table: dict) -> list[tuple[str, Any]]:
    """``"plant.m" = {...}`` and ``[distributions.plant] m = {...}`` alike -> [(label, spec)]."""
    out = []
    for key, value in table.items():
        if "." in key:
            out.append((key, value))
        elif key in ROLES and isinstance(value, dict) and not (set(value) & set(DIST_KINDS)):
            out += [(f"{key}.{name}", spec) for name, spec in value.items()]
        else:
            raise ConfigError(f"{path.name}: [distributions] key {key!r} must be \"component.parameter\" "
                              f"(components: {', '.join(ROLES)})")
    return out


def _matched(path: Path, key: str, infos: dict[str, ComponentInfo]) -> tuple[str, list[Any]]:
    """(component, its parameters that ``key`` names: one, or those its glob matches)."""
    comp, _, pattern = key.partition(".")
    if comp not in infos:
        raise ConfigError(f"{path.name}: distribution {key!r} names unknown component {comp!r}; "
                          f"components: {', '.join(infos)}")
    info = infos[comp]
    if any(ch in pattern for ch in "*?["):
        parameters = [v for v in info.model_description.modelVariables if v.causality == "parameter"]
        matched = [v for v in parameters if fnmatch.fnmatchcase(v.name, pattern)]
        if not matched:
            raise ConfigError(f"{path.name}: distribution {key!r} matches no parameter of {comp} ({info.path.name})")
        return comp, matched
    var = info.variable(pattern)
    if var is None:
        raise ConfigError(f"{path.name}: {comp} ({info.path.name}) has no parameter {pattern!r}")
    if var.causality != "parameter":
        raise ConfigError(f"{path.name}: {key} is not a parameter (causality {var.causality})")
    return comp, [var]


def _check_label(path: Path, key: str, label: str, comp: str, seen: dict[str, str], fixed: set[str]) -> None:
    """ConfigError for a parameter drawn twice, fixed and drawn, or the derived noise seed."""
    if label in seen:
        raise ConfigError(f"{path.name}: {label} is drawn twice (by {seen[label]!r} and {key!r})")
    if label in fixed:
        raise ConfigError(f"{path.name}: {label} is both fixed in [parameters.{comp}] and drawn")
    if label == "plant.noise_seed":
        raise ConfigError(f"{path.name}: plant.noise_seed is derived from the seed and the run index; "
                          "fix it in [parameters.plant] to give every run the same noise")


def _with_nominal(path: Path, label: str, dist: Distribution, nominal: Any) -> Distribution:
    """A scale distribution with the parameter's nominal value (its fixed value, else its start)."""
    try:
        nominal = float(nominal)
    except (TypeError, ValueError):
        nominal = 0.0
    if nominal == 0.0:
        raise ConfigError(f"{path.name}: {label}: scale needs a nonzero nominal value and its "
                          f"value is {nominal:g}; use uniform = [lo, hi]")
    return replace(dist, nominal=nominal)


def _distributions(path: Path, data: dict, base: SystemConfig, infos: dict[str, ComponentInfo],
                   fixed: set[str]) -> list[tuple[str, Distribution]]:
    """[(label, distribution)] of ``[distributions]``, globs expanded, checked against the FMUs."""
    dists: list[tuple[str, Distribution]] = []
    seen: dict[str, str] = {}
    for key, spec in _flatten_distributions(path, _expect_table(path, data, "distributions")):
        comp, matched = _matched(path, key, infos)
        for var in matched:
            label = f"{comp}.{var.name}"
            _check_label(path, key, label, comp, seen, fixed)
            seen[label] = key
            dist = parse_distribution(f"{path.name}: {key}" + (f" ({label})" if label != key else ""),
                                      spec, var.type)
            if dist.kind == "scale":
                dist = _with_nominal(path, label, dist, base.parameters.get(comp, {}).get(var.name, var.start))
            check_range(path, label, var, dist)
            dists.append((label, dist))
    return dists


# -- the gust ------------------------------------------------------------------------------------------
def _gust_value(path: Path, key: str, value: Any) -> Any:
    """A gust entry: a number, or a distribution other than scale; start and duration are >= 0."""
    if is_number(value):
        entry: Any = float(value)
    else:
        entry = parse_distribution(f"{path.name}: gust.{key}", value)
        if entry.kind == "scale":
            raise ConfigError(f"{path.name}: gust.{key}: scale has no nominal value here; use uniform")
    low = entry if isinstance(entry, float) else (entry.support() or [0.0])[0]
    if key in ("start", "duration") and low < 0:
        raise ConfigError(f"{path.name}: gust.{key} must be >= 0 s; got {value!r}")
    return entry


def _gust(path: Path, data: dict, base: SystemConfig) -> dict[str, Any]:
    """The ``[gust]`` table: each key a number or a distribution."""
    table = _expect_table(path, data, "gust")
    unknown = set(table) - set(GUST_KEYS)
    if unknown:
        raise ConfigError(f"{path.name}: [gust] has unknown key(s) {', '.join(sorted(unknown))}; "
                          f"known: {', '.join(GUST_KEYS)}")
    missing = {"amplitude", "start", "duration"} - set(table)
    if missing:
        raise ConfigError(f"{path.name}: [gust] needs {', '.join(sorted(missing))}")
    gust = {key: _gust_value(path, key, table.get(key, 0.0)) for key in GUST_KEYS}
    taken = [s.target for s in base.schedules if s.target in GUST_TARGETS]
    if taken:
        raise ConfigError(f"{path.name}: the [gust] and a schedule of the base case both drive {taken[0]}")
    return gust


# -- the file ------------------------------------------------------------------------------------------
def load_sweep_file(path: str | Path) -> SweepSpec:
    """Read and check a sweep file against the FMUs' model descriptions (nothing is run)."""
    path = Path(path)
    data, text = read_toml(path, "sweep", _TOP_KEYS)
    base, fixed = _base_case(path, data)
    runs, seed = _runs_and_seed(path, data)
    infos = {role: load_component(role, p) for role, p in base.components.items()}
    dists = _distributions(path, data, base, infos, fixed)
    gust = _gust(path, data, base) if "gust" in data else None
    plant = infos.get("plant")
    per_run_seed = (plant is not None and plant.variable("noise_seed") is not None
                    and "noise_seed" not in base.parameters.get("plant", {}))
    name = safe_name(data.get("name", path.stem), f"{path.name}: sweep name")
    return SweepSpec(name=name, path=path, base=base, runs=runs, seed=seed, distributions=dists, gust=gust,
                     bounds=_options(path, data, "bounds", _BOUNDS),
                     settling=_options(path, data, "settling", _SETTLING),
                     per_run_noise_seed=per_run_seed, text=text)
