"""The sweep file: :func:`load_sweep_file` reads and checks it into a :class:`SweepSpec`.

The format (base case, ``runs``, ``seed``, fixed overrides, distributions, ``[gust]``,
``[bounds]``, ``[settling]``) is documented in ``docs/sweeps.md``.  The file is read with
``tomllib`` and checked against the FMUs' model descriptions; nothing is run, and nothing in
it is evaluated.  Every problem is one :class:`~orchestration.cosim.system.ConfigError` line.
"""
from __future__ import annotations

import fnmatch
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Optional

import numpy as np

from orchestration.cosim.config import SystemConfig
from orchestration.cosim.errors import ConfigError
from orchestration.cosim.system import load_component, safe_name
from orchestration.crane.scenarios import ROLES, load_scenario_file, paper_case, read_toml

#: distribution kinds of ``[distributions]`` and of ``[gust]`` entries
DIST_KINDS = ("uniform", "normal", "scale", "choice")
#: the keys of ``[gust]``, in draw order
GUST_KEYS = ("amplitude", "direction", "start", "duration")
#: the inputs a gust drives
GUST_TARGETS = ("plant.f_wind_x", "plant.f_wind_y")
_TOP_KEYS = {"name", "description", "trajectory", "scenario", "scenario_file", "coupling", "stop_time",
             "max_time", "runs", "seed", "fmus", "parameters", "distributions", "gust", "bounds", "settling"}
_BOUNDS = {"end_error_mm": 1.0, "u_V": 24.0}
_SETTLING = {"position_mm": 1.0, "swing_deg": None}


@dataclass(frozen=True)
class Distribution:
    """One distribution: ``kind`` of DIST_KINDS, its arguments, and (for scale) the nominal value."""

    kind: str
    args: tuple
    nominal: Optional[float] = None

    def draw(self, rng: np.random.Generator, size: int) -> list:
        """``size`` values from ``rng`` (Python floats; a choice gives its values as they are)."""
        if self.kind == "uniform":
            return [float(v) for v in rng.uniform(self.args[0], self.args[1], size)]
        if self.kind == "normal":
            return [float(v) for v in rng.normal(self.args[0], self.args[1], size)]
        if self.kind == "scale":
            return [float(self.nominal * f) for f in rng.uniform(self.args[0], self.args[1], size)]
        return [self.args[int(i)] for i in rng.integers(0, len(self.args), size)]

    def support(self) -> Optional[list]:
        """The extreme values it can take (None: unbounded)."""
        if self.kind == "uniform":
            return list(self.args)
        if self.kind == "scale":
            return [self.nominal * self.args[0], self.nominal * self.args[1]]
        if self.kind == "choice":
            return list(self.args)
        return None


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


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _parse_distribution(where: str, spec, var_type: str = "Real") -> Distribution:
    if not isinstance(spec, dict) or len(spec) != 1:
        raise ConfigError(f"{where}: a distribution is a table with one of {', '.join(DIST_KINDS)}, "
                          f"e.g. {{ uniform = [0.2, 2.0] }}; got {spec!r}")
    (kind, args), = spec.items()
    if kind not in DIST_KINDS:
        raise ConfigError(f"{where}: unknown distribution {kind!r}; known: {', '.join(DIST_KINDS)}")
    if kind == "choice":
        if not isinstance(args, list) or not args:
            raise ConfigError(f"{where}: choice needs a non-empty list of values")
        values = []
        for v in args:
            ok = {"Real": _number(v), "Integer": isinstance(v, int) and not isinstance(v, bool),
                  "Boolean": isinstance(v, bool)}.get(var_type, False)
            if not ok:
                raise ConfigError(f"{where} is {var_type}; choice value {v!r} is not one")
            values.append(float(v) if var_type == "Real" else v)
        return Distribution(kind, tuple(values))
    if var_type != "Real":
        raise ConfigError(f"{where} is {var_type}: use choice = [...] (a {kind} distribution draws reals)")
    if not isinstance(args, list) or len(args) != 2 or not all(_number(v) for v in args):
        raise ConfigError(f"{where}: {kind} needs two numbers, e.g. {kind} = [0.5, 1.5]; got {args!r}")
    a, b = float(args[0]), float(args[1])
    if not (math.isfinite(a) and math.isfinite(b)):
        raise ConfigError(f"{where}: {kind} arguments must be finite; got {args!r}")
    if kind == "normal" and b < 0:
        raise ConfigError(f"{where}: normal = [mean, sd] needs sd >= 0; got {args!r}")
    if kind in ("uniform", "scale") and b < a:
        raise ConfigError(f"{where}: {kind} = [lo, hi] needs lo <= hi; got {args!r}")
    return Distribution(kind, (a, b))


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
        if not _number(v) or not v > 0:
            raise ConfigError(f"{path.name}: [{key}] {k} must be a positive number; got {v!r}")
        out[k] = float(v)
    return out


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


def load_sweep_file(path: str | Path) -> SweepSpec:
    """Read and check a sweep file against the FMUs' model descriptions (nothing is run)."""
    path = Path(path)
    data, text = read_toml(path, "sweep", _TOP_KEYS)
    # -- base case
    if "scenario_file" in data:
        if "trajectory" in data or "scenario" in data:
            raise ConfigError(f"{path.name}: scenario_file and trajectory/scenario are exclusive "
                              "(set them in the scenario file)")
        if not isinstance(data["scenario_file"], str):
            raise ConfigError(f"{path.name}: scenario_file must be a path")
        _, base = load_scenario_file(path.parent / data["scenario_file"])
    else:
        base = paper_case(str(data.get("trajectory", "fast")), str(data.get("scenario", "III")))
    fmus = _expect_table(path, data, "fmus")
    for role, p in fmus.items():
        if role not in ROLES:
            raise ConfigError(f"{path.name}: [fmus] names unknown role {role!r}; roles are {', '.join(ROLES)}")
        if not isinstance(p, str):
            raise ConfigError(f"{path.name}: [fmus] {role} must be a path")
    components = dict(base.components)
    components.update({role: (path.parent / p).resolve() for role, p in fmus.items()})
    params = {role: dict(v) for role, v in base.parameters.items()}
    for role, values in _expect_table(path, data, "parameters").items():
        if role not in ROLES:
            raise ConfigError(f"{path.name}: [parameters.{role}] names unknown role {role!r}")
        if not isinstance(values, dict):
            raise ConfigError(f"{path.name}: [parameters.{role}] must be a table of name = value")
        params.setdefault(role, {}).update(values)
    fixed = {f"{role}.{name}" for role, values in _expect_table(path, data, "parameters").items()
             for name in values}
    coupling = data.get("coupling", base.coupling)
    stop_time = data.get("stop_time")
    if stop_time is not None and not _number(stop_time):
        raise ConfigError(f"{path.name}: stop_time must be a number of seconds")
    max_time = data.get("max_time", base.max_time)
    if not _number(max_time):
        raise ConfigError(f"{path.name}: max_time must be a number of seconds")
    base = replace(base, components=components, parameters=params, coupling=str(coupling),
                   stop_time=float(stop_time) if stop_time is not None else base.stop_time,
                   stop_when=None if stop_time is not None else base.stop_when, max_time=float(max_time))
    # -- runs and seed
    runs = data.get("runs")
    if not isinstance(runs, int) or isinstance(runs, bool) or runs < 1:
        raise ConfigError(f"{path.name}: runs must be a positive integer; got {runs!r}")
    seed = data.get("seed", 0)
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise ConfigError(f"{path.name}: seed must be a non-negative integer; got {seed!r}")
    # -- distributions, against the model descriptions
    infos = {role: load_component(role, p) for role, p in components.items()}
    dists: list[tuple[str, Distribution]] = []
    seen: dict[str, str] = {}
    for key, spec in _flatten_distributions(path, _expect_table(path, data, "distributions")):
        comp, _, pattern = key.partition(".")
        if comp not in infos:
            raise ConfigError(f"{path.name}: distribution {key!r} names unknown component {comp!r}; "
                              f"components: {', '.join(infos)}")
        info = infos[comp]
        parameters = [v for v in info.model_description.modelVariables if v.causality == "parameter"]
        if any(ch in pattern for ch in "*?["):
            matched = [v for v in parameters if fnmatch.fnmatchcase(v.name, pattern)]
            if not matched:
                raise ConfigError(f"{path.name}: distribution {key!r} matches no parameter of {comp} "
                                  f"({info.path.name})")
        else:
            var = info.variable(pattern)
            if var is None:
                raise ConfigError(f"{path.name}: {comp} ({info.path.name}) has no parameter {pattern!r}")
            if var.causality != "parameter":
                raise ConfigError(f"{path.name}: {key} is not a parameter (causality {var.causality})")
            matched = [var]
        for var in matched:
            label = f"{comp}.{var.name}"
            if label in seen:
                raise ConfigError(f"{path.name}: {label} is drawn twice (by {seen[label]!r} and {key!r})")
            if label in fixed:
                raise ConfigError(f"{path.name}: {label} is both fixed in [parameters.{comp}] and drawn")
            if label == "plant.noise_seed":
                raise ConfigError(f"{path.name}: plant.noise_seed is derived from the seed and the run index; "
                                  "fix it in [parameters.plant] to give every run the same noise")
            seen[label] = key
            dist = _parse_distribution(f"{path.name}: {key}" + (f" ({label})" if label != key else ""),
                                       spec, var.type)
            if dist.kind == "scale":
                nominal: Any = params.get(comp, {}).get(var.name, var.start)
                try:
                    nominal = float(nominal)
                except (TypeError, ValueError):
                    nominal = 0.0
                if nominal == 0.0:
                    raise ConfigError(f"{path.name}: {label}: scale needs a nonzero nominal value and its "
                                      f"value is {nominal:g}; use uniform = [lo, hi]")
                dist = replace(dist, nominal=nominal)
            _check_range(path, label, var, dist)
            dists.append((label, dist))
    # -- gust
    gust: Optional[dict[str, Any]] = None
    if "gust" in data:
        table = _expect_table(path, data, "gust")
        unknown = set(table) - set(GUST_KEYS)
        if unknown:
            raise ConfigError(f"{path.name}: [gust] has unknown key(s) {', '.join(sorted(unknown))}; "
                              f"known: {', '.join(GUST_KEYS)}")
        missing = {"amplitude", "start", "duration"} - set(table)
        if missing:
            raise ConfigError(f"{path.name}: [gust] needs {', '.join(sorted(missing))}")
        gust = {}
        for key in GUST_KEYS:
            value = table.get(key, 0.0)
            if _number(value):
                gust[key] = float(value)
            else:
                dist = _parse_distribution(f"{path.name}: gust.{key}", value)
                if dist.kind == "scale":
                    raise ConfigError(f"{path.name}: gust.{key}: scale has no nominal value here; use uniform")
                gust[key] = dist
            low = gust[key] if isinstance(gust[key], float) else (gust[key].support() or [0.0])[0]
            if key in ("start", "duration") and low < 0:
                raise ConfigError(f"{path.name}: gust.{key} must be >= 0 s; got {table[key]!r}")
        taken = [s.target for s in base.schedules if s.target in GUST_TARGETS]
        if taken:
            raise ConfigError(f"{path.name}: the [gust] and a schedule of the base case both drive {taken[0]}")
    plant = infos.get("plant")
    per_run_seed = (plant is not None and plant.variable("noise_seed") is not None
                    and "noise_seed" not in params.get("plant", {}))
    name = safe_name(data.get("name", path.stem), f"{path.name}: sweep name")
    return SweepSpec(name=name, path=path, base=base, runs=runs, seed=seed, distributions=dists, gust=gust,
                     bounds=_options(path, data, "bounds", _BOUNDS),
                     settling=_options(path, data, "settling", _SETTLING),
                     per_run_noise_seed=per_run_seed, text=text)


def _check_range(path: Path, label: str, var, dist: Distribution):
    support = dist.support()
    if support is None or var.type == "Boolean":
        return
    lo = float(var.min) if var.min is not None else -math.inf
    hi = float(var.max) if var.max is not None else math.inf
    for value in support:
        if not lo <= float(value) <= hi:
            raise ConfigError(f"{path.name}: {label}: {dist.kind} reaches {float(value):g}, outside its valid range "
                              f"[{lo:g}, {hi:g}]")
