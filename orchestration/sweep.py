"""Monte Carlo sweeps on Dask distributed: ``crane sweep --config sweep.toml``.

Each sample is one closed-loop run of a base case with some component parameters (and a
wind gust) drawn from distributions declared in a TOML sweep file.  The driver reads and
validates the file, draws every sample with ``numpy.random.default_rng(seed)`` *before*
anything is submitted, and hands one task per run to a Dask cluster: by default a
``LocalCluster`` of N single-threaded worker processes on this machine, with
``--scheduler ADDRESS`` an existing cluster (its workers need this package and the FMU
paths).  A task is ``Master(config).run()`` plus its metrics; it returns a row of numbers.
The same file and seed therefore give the same per-run results whatever the number of
workers, and whatever order they finish in.

The sweep file
--------------
::

    name = "robustness"          # output folder results/sweep-<name> (default: the file name)
    description = "..."
    trajectory = "fast"          # the base case: a paper case ...
    scenario = "III"
    # scenario_file = "gust.toml"  # ... or a scenario file (relative to this file); exclusive
    coupling = "gauss-seidel"
    stop_time = 8.0              # default: until the planner has finished
    runs = 200                   # number of samples
    seed = 1                     # of numpy.random.default_rng (default 0)

    [fmus]                       # which FMU fills a role (paths relative to this file)
    plant = "../fmus/CranePlant.fmu"

    [parameters.planner]         # fixed overrides for every run
    repetitions = 1

    [distributions]              # "component.parameter" = { kind = arguments }
    "plant.m" = { uniform = [0.2, 2.0] }        # the controller keeps assuming controller.m
    "plant.alpha*" = { scale = [0.5, 1.5] }     # a glob: each match drawn on its own
    "plant.K_e*" = { scale = [0.9, 1.1] }
    "planner.l_low" = { uniform = [0.15, 0.30] }
    "plant.encoder_noise" = { uniform = [0, 2] }   # sigma in counts
    "plant.sensor_fault" = { choice = [0, 1, 2] }  # none, freeze, dropout

    [gust]                       # a wind gust on the load: plant.f_wind_x, plant.f_wind_y
    amplitude = { uniform = [0.0, 0.6] }        # N
    direction = { uniform = [0, 360] }          # deg from +X in the XY plane (default 0)
    start = { uniform = [0.5, 3.0] }            # s after the start of the run
    duration = { uniform = [0.1, 0.5] }         # s

    [bounds]                     # what counts as a miss (these are the defaults)
    end_error_mm = 1.0           # end-of-transition error must be <= this
    u_V = 24.0                   # max |u| must stay below this (the drives' limit)

    [settling]                   # the settling band (defaults); swing_deg is optional
    position_mm = 1.0
    # swing_deg = 0.5

Distribution kinds: ``uniform = [lo, hi]``, ``normal = [mean, sd]``, ``scale = [lo, hi]``
(a uniform factor on the nominal value: the base case's value where it sets one, else the
FMU's start value; Real parameters with a nonzero nominal value only) and ``choice =
[values...]`` (any type, equal odds).  A ``[gust]`` entry is a number or one of uniform,
normal, choice.  Every column of samples is drawn in file order (distributions, then gust
amplitude, direction, start, duration), ``runs`` values at a time.  Unknown keys, unknown
components or parameters, a parameter named twice, a bounded distribution leaving the
variable's min/max, and an Integer or Boolean with a continuous distribution are errors
(:class:`ConfigError`, one line), raised before anything is submitted.  The file is read with
``tomllib``; nothing in it is evaluated or unpickled.

If the plant has a ``noise_seed`` parameter and the file does not fix it, run ``i`` gets
``noise_seed = noise_seed_of(seed, i)``: the encoder noise of a run depends on the sweep's seed
and the run's index only.

Settling time
-------------
Per transition, the time from the end of its decelerating zone (the sample of the
end-of-transition error) until the trolley's XY position error stays within
``position_mm`` (and the swing amplitude ``sqrt(theta^2 + (omega/w)^2)`` within
``swing_deg``, if given) through the end of the dwell; the maximum over transitions; empty
(NaN) if some transition never settles.  See :func:`orchestration.metrics.settling`.  The
swing criterion is off by default: nothing damps the swing while the trolley stands in the
dwell, so the amplitude the decelerating zone leaves stays (fast III: 0.73 deg and 1.06 deg at
the start of the two dwells, the same at their ends) and a 0.5 deg band would only say
"never".  That residual amplitude is its own column, ``residual_swing_deg``.

Output (into ``--out``, default ``results/sweep-<name>``)
---------------------------------------------------------
``runs.csv``: one row per run: ``index``, ``status`` (complete, failed, crashed), the drawn
parameters, the metrics, ``within_bounds``, ``missed`` (which bound) and ``cause`` (of a failed
or crashed run).  ``failures.csv``: the rows that failed, crashed or missed a bound.
``summary.json``: counts and p50/p95/max of peak swing, end-of-transition error, max |u|,
settling time and residual swing, each over the complete runs that have a value (numpy's
default, linear, percentiles).  ``hist_metrics.png`` and ``scatter_<metric>.png`` (metric
against each drawn parameter).  ``sweep.toml``: the file as read.  Every file is written
under a temporary name and renamed at the end; an interrupted sweep leaves
``runs.partial.csv`` and ``error.txt``.

Failures
--------
A run that raises :class:`SimulationError` or :class:`ConfigError` (or anything else) in its
worker is a ``failed`` row with the message as its cause.  A worker process that dies (a
crash in native code, ``os._exit``) makes its run a ``crashed`` row.  The nanny restarts the
worker and the sweep goes on.  The local cluster is set up with ``worker-saturation = 1.0`` (a
worker holds only the task it is running, the rest wait at the scheduler) and
``allowed-failures = 1``: a run is tried on a second worker after its first one died, and
reported crashed when that one dies too.  So a run that happened to be assigned to a dying
worker (possible in small sweeps, whose tasks the scheduler does not queue) is not blamed, and
a run that crashes its worker crashes it twice.  (An existing cluster applies its own
``allowed-failures``.  In a sweep of at most twice as many runs as worker threads the
scheduler assigns every task at once; a run that shares a dying worker with a crashing one
twice would be blamed too.)  The crash is reported on
stderr as it happens.  The local workers also run without Dask's statistical profiler and
with slower housekeeping ticks: both take the GIL from the run.  Ctrl-C stops the sweep and
leaves ``runs.partial.csv`` (the runs done so far) and ``error.txt``.

Test hook: the environment variable ``CRANE_SWEEP_TEST_CRASH`` (read by the driver, for
tests only) holds comma-separated run indices whose worker process calls ``os._exit(1)``
instead of running.  Nothing else uses it.
"""
from __future__ import annotations

import csv
import fnmatch
import json
import logging
import math
import os
import sys
import time
import uuid
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Callable, Optional

import numpy as np

from .master import Schedule, SystemConfig
from .scenarios import ROLES, load_scenario_file, paper_case, read_toml
from .system import ConfigError, load_component, safe_name

#: environment variable of the worker-crash test hook (see the module docstring)
TEST_CRASH_ENV = "CRANE_SWEEP_TEST_CRASH"

DIST_KINDS = ("uniform", "normal", "scale", "choice")
GUST_KEYS = ("amplitude", "direction", "start", "duration")
GUST_TARGETS = ("plant.f_wind_x", "plant.f_wind_y")
_TOP_KEYS = {"name", "description", "trajectory", "scenario", "scenario_file", "coupling", "stop_time",
             "max_time", "runs", "seed", "fmus", "parameters", "distributions", "gust", "bounds", "settling"}
_BOUNDS = {"end_error_mm": 1.0, "u_V": 24.0}
_SETTLING = {"position_mm": 1.0, "swing_deg": None}

#: metric columns of runs.csv, in order; the first five are summarised with percentiles
METRICS = ("peak_swing_deg", "max_end_of_transition_error_mm", "max_abs_u_V", "settling_time_s",
           "residual_swing_deg", "max_swing_amplitude_end_constant_deg", "replan_count",
           "simulated_time_s", "steps", "wall_time_s")
SUMMARISED = METRICS[:5]
LABELS = {"peak_swing_deg": "peak swing [deg]", "max_end_of_transition_error_mm": "end-of-transition error [mm]",
          "max_abs_u_V": "max |u| [V]", "settling_time_s": "settling time [s]",
          "residual_swing_deg": "residual swing [deg]"}
#: columns that differ between repeated sweeps of the same file (everything else is identical)
TIMING_COLUMNS = ("wall_time_s",)

RUNS_CSV, FAILURES_CSV, SUMMARY_JSON, SWEEP_TOML = "runs.csv", "failures.csv", "summary.json", "sweep.toml"
PARTIAL_CSV, ERROR_TXT = "runs.partial.csv", "error.txt"


# -- the sweep file --------------------------------------------------------------------------------
@dataclass(frozen=True)
class Distribution:
    """One distribution: ``kind`` of DIST_KINDS, its arguments, and (for scale) the nominal value."""

    kind: str
    args: tuple
    nominal: Optional[float] = None

    def draw(self, rng: np.random.Generator, size: int) -> list:
        if self.kind == "uniform":
            return [float(v) for v in rng.uniform(self.args[0], self.args[1], size)]
        if self.kind == "normal":
            return [float(v) for v in rng.normal(self.args[0], self.args[1], size)]
        if self.kind == "scale":
            return [float(self.nominal * f) for f in rng.uniform(self.args[0], self.args[1], size)]
        return [self.args[int(i)] for i in rng.integers(0, len(self.args), size)]

    def support(self) -> list:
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


def load_sweep_file(path) -> SweepSpec:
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
                nominal = params.get(comp, {}).get(var.name, var.start)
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
    gust = None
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


# -- samples and tasks -----------------------------------------------------------------------------
def noise_seed_of(seed: int, index: int) -> int:
    """The plant's noise_seed of run ``index`` of a sweep with ``seed`` (31 bits)."""
    return int(np.random.SeedSequence([seed, index]).generate_state(1)[0] >> 1)


def draw_samples(spec: SweepSpec) -> list[dict[str, Any]]:
    """Every run's drawn values {column: value}, from ``default_rng(seed)``, in column order."""
    rng = np.random.default_rng(spec.seed)
    columns: dict[str, list] = {}
    for label, dist in spec.distributions:
        columns[label] = dist.draw(rng, spec.runs)
    if spec.gust is not None:
        for key in GUST_KEYS:
            value = spec.gust[key]
            columns[f"gust.{key}"] = value.draw(rng, spec.runs) if isinstance(value, Distribution) \
                else [value] * spec.runs
    if spec.per_run_noise_seed:
        columns["plant.noise_seed"] = [noise_seed_of(spec.seed, i) for i in range(spec.runs)]
    return [{c: values[i] for c, values in columns.items()} for i in range(spec.runs)]


def gust_schedules(amplitude: float, direction_deg: float, start: float, duration: float) -> list[Schedule]:
    """A rectangular gust: ``amplitude`` N along ``direction_deg`` from ``start`` for ``duration`` s."""
    rad = math.radians(direction_deg)
    times = [0.0, start, start + duration]
    return [Schedule(target, times, [0.0, amplitude * f, 0.0])
            for target, f in zip(GUST_TARGETS, (math.cos(rad), math.sin(rad)))]


def run_config(spec: SweepSpec, sample: dict[str, Any]) -> SystemConfig:
    """The SystemConfig of one sample: the base case with the drawn values."""
    params = {role: dict(v) for role, v in spec.base.parameters.items()}
    for column, value in sample.items():
        if column.startswith("gust."):
            continue
        comp, _, name = column.partition(".")
        params.setdefault(comp, {})[name] = value
    schedules = list(spec.base.schedules)
    if spec.gust is not None:
        schedules += gust_schedules(sample["gust.amplitude"], sample["gust.direction"], sample["gust.start"],
                                    sample["gust.duration"])
    return replace(spec.base, parameters=params, schedules=schedules)


def make_tasks(spec: SweepSpec, crash: Optional[set[int]] = None) -> list[dict]:
    """One task per run, validated: the first run's system is built by the master (names, types,
    connections, schedules) before any task exists.  ``crash``: test hook, see the docstring."""
    from .master import Master

    samples = draw_samples(spec)
    configs = [run_config(spec, s) for s in samples]
    Master(configs[0])                     # raises ConfigError naming the first problem
    crash = set(crash or ())
    return [{"index": i, "config": cfg, "parameters": s, "settling": dict(spec.settling),
             **({"test_crash": True} if i in crash else {})}
            for i, (cfg, s) in enumerate(zip(configs, samples))]


def crash_hook_runs() -> set[int]:
    """Run indices of the test hook ``CRANE_SWEEP_TEST_CRASH`` (tests only)."""
    raw = os.environ.get(TEST_CRASH_ENV, "").strip()
    if not raw:
        return set()
    try:
        return {int(x) for x in raw.split(",") if x.strip()}
    except ValueError:
        raise ConfigError(f"{TEST_CRASH_ENV} must be comma-separated run indices; got {raw!r}") from None


# -- one run (what a worker executes) --------------------------------------------------------------
def run_one(task: dict) -> dict:
    """One closed-loop run -> its row: index, status, cause, parameters, metrics (no figures)."""
    if task.get("test_crash"):
        os._exit(1)                         # the test hook: this worker process dies here
    from .master import Master, SimulationError
    from .metrics import compute, settling

    row: dict[str, Any] = {"index": task["index"], "status": "failed", "cause": "",
                           "parameters": dict(task["parameters"])}
    try:
        results = Master(task["config"]).run()
        m = compute(results)
        s = settling(results, **task["settling"])
        # a metric a swapped-in FMU cannot give is None (NaN in the CSV), not a failed run
        row.update({
            "peak_swing_deg": m.get("peak_swing_deg"),
            "max_end_of_transition_error_mm": m.get("max_end_of_transition_error_mm"),
            "max_abs_u_V": max(m["max_abs_u_V"].values()) if "max_abs_u_V" in m else None,
            "settling_time_s": s["settling_time_s"],
            "residual_swing_deg": s["residual_swing_deg"],
            "max_swing_amplitude_end_constant_deg": m.get("max_swing_amplitude_end_constant_deg"),
            "replan_count": m.get("replan_count"),
            "simulated_time_s": m["simulated_time_s"],
            "steps": m["steps"],
            "wall_time_s": m["wall_time_s"],
            "status": "complete",
        })
    except (SimulationError, ConfigError) as err:
        row["cause"] = str(err)
    except Exception as err:                # a bug or a surprise: one row, not the whole sweep
        row["cause"] = f"{type(err).__name__}: {err}"
    return row


def crashed_row(task: dict, cause: str) -> dict:
    return {"index": task["index"], "status": "crashed", "cause": cause, "parameters": dict(task["parameters"])}


# -- running on Dask -------------------------------------------------------------------------------
class SweepProgress:
    """``sweep NAME [####      ] 37/200 runs, 1 failed, 0 crashed, 12.3 s`` on stderr."""

    def __init__(self, label: str, total: int, stream=sys.stderr, every: float = 0.25):
        self.label, self.total, self.stream, self.every = label, total, stream, every
        self.started = time.perf_counter()
        self.last = -math.inf
        self.shown = False

    def update(self, done: int, failed: int, crashed: int, force: bool = False):
        now = time.perf_counter()
        if not force and now - self.last < self.every:
            return
        self.last = now
        bar = "#" * int(30 * done / self.total) if self.total else ""
        self.stream.write(f"\rsweep {self.label} [{bar:<30}] {done}/{self.total} runs, {failed} failed, "
                          f"{crashed} crashed, {now - self.started:6.1f} s")
        self.stream.flush()
        self.shown = True

    def message(self, line: str):
        if self.shown:
            self.stream.write("\n")
            self.shown = False
        self.stream.write(line + "\n")
        self.stream.flush()
        self.last = -math.inf

    def close(self):
        if self.shown:
            self.stream.write("\n")
            self.stream.flush()
            self.shown = False


@dataclass
class SweepRun:
    """What :func:`execute` returns: rows by index and how the cluster did."""

    rows: list[dict]
    scheduler: str
    workers: int
    startup_s: float
    run_s: float
    interrupted: bool = False


def _warm_up():
    from . import master, metrics  # noqa: F401


def _cause_of_crash(err) -> str:
    worker = getattr(getattr(err, "last_worker", None), "address", None)
    attempts = getattr(err, "allowed_failures", 0) + 1
    where = f" (the last: {worker})" if worker else ""
    if attempts == 1:
        return f"worker crashed: the worker process running this run died{where}"
    return f"worker crashed: {attempts} worker processes died running this run{where}"


def check_cluster_args(workers: Optional[int], scheduler: Optional[str]):
    if scheduler is not None and workers is not None:
        raise ConfigError("--workers sets the size of the local cluster; with --scheduler the cluster's "
                          "own workers run the sweep")
    if workers is not None and workers < 1:
        raise ConfigError(f"--workers must be at least 1; got {workers}")


def execute(tasks: list[dict], workers: Optional[int] = None, scheduler: Optional[str] = None,
            progress: Optional[SweepProgress] = None,
            on_row: Optional[Callable[[dict], None]] = None) -> SweepRun:
    """Run every task on Dask; returns the rows ordered by run index.

    ``scheduler``: address of an existing cluster; else a LocalCluster of ``workers`` processes
    (default ``os.cpu_count()``) with one thread each.  A task whose worker dies is a
    ``crashed`` row; every other task still runs.
    """
    import dask
    from dask.distributed import Client, LocalCluster, as_completed
    from distributed.scheduler import KilledWorker

    check_cluster_args(workers, scheduler)
    started = time.perf_counter()
    cluster = None
    # a run is reported crashed once two workers died while it was theirs (see the docstring);
    # no statistical profiler, and less frequent housekeeping, in the worker processes: both
    # take the GIL from the run (measured: 5-10 % of a run's time on this 2-core machine)
    settings = {"distributed.scheduler.allowed-failures": 1, "distributed.scheduler.worker-saturation": 1.0,
                "distributed.worker.profile.enabled": False, "distributed.admin.tick.interval": "1s",
                "distributed.admin.tick.limit": "60s", "distributed.admin.system-monitor.interval": "5s",
                "distributed.worker.memory.monitor-interval": "1s"}
    with dask.config.set(settings):
        try:
            if scheduler is not None:
                try:
                    client = Client(scheduler, timeout="20s")
                except (OSError, TimeoutError) as err:
                    raise ConfigError(f"cannot reach the Dask scheduler at {scheduler}: {err}") from None
                try:
                    client.wait_for_workers(1, timeout=60)
                except TimeoutError:
                    client.close()
                    raise ConfigError(f"the Dask scheduler at {scheduler} has no workers") from None
                n_workers = len(client.nthreads())
            else:
                n_workers = workers or os.cpu_count() or 1
                cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                                       host="127.0.0.1", dashboard_address=None,
                                       silence_logs=logging.CRITICAL)
                client = Client(cluster)
            address = client.scheduler.address
            try:
                client.run(_warm_up)        # imports in every worker: part of the start-up, not of run 0
            except Exception as err:
                client.close()
                raise ConfigError(f"the Dask workers at {address} cannot load this package ({type(err).__name__}: "
                                  f"{err}); install crane-cosim in their environment") from None
            startup = time.perf_counter() - started
            rows: dict[int, dict] = {}
            failed = crashed = 0
            t0 = time.perf_counter()
            if progress is not None:
                progress.started = t0
                progress.update(0, 0, 0, force=True)
            token = uuid.uuid4().hex[:10]
            # one graph update for all tasks: the scheduler sees one large group of independent
            # tasks and queues them (with worker-saturation 1.0, a worker holds only the task it runs)
            submitted = client.map(run_one, tasks, key=[f"crane-sweep-{token}-{t['index']}" for t in tasks],
                                   pure=False, retries=0)
            futures = {f.key: (f, task) for f, task in zip(submitted, tasks)}
            interrupted = False
            try:
                for future in as_completed([f for f, _ in futures.values()]):
                    task = futures[future.key][1]
                    try:
                        row = future.result()
                    except KilledWorker as err:
                        row = crashed_row(task, _cause_of_crash(err))
                    except Exception as err:    # lost connection, cancelled, unpicklable result ...
                        row = crashed_row(task, f"{type(err).__name__}: {err}")
                    finally:
                        future.release()
                    rows[row["index"]] = row
                    if row["status"] == "crashed":
                        crashed += 1
                        if progress is not None:
                            progress.message(f"crane: sweep: run {row['index']}: {row['cause']}; "
                                             "the other runs go on")
                    elif row["status"] == "failed":
                        failed += 1
                    if on_row is not None:
                        on_row(row)
                    if progress is not None:
                        progress.update(len(rows), failed, crashed, force=len(rows) == len(tasks))
            except KeyboardInterrupt:
                interrupted = True
                for f, _ in futures.values():
                    f.cancel()
            run_s = time.perf_counter() - t0
            client.close()
        finally:
            if cluster is not None:
                cluster.close()
        if progress is not None:
            progress.close()
    return SweepRun([rows[i] for i in sorted(rows)], address, n_workers, startup, run_s, interrupted)


def run_plain(tasks: list[dict]) -> list[dict]:
    """The same tasks in a plain loop in this process (reference for tests and the benchmark)."""
    return [run_one({k: v for k, v in t.items() if k != "test_crash"}) for t in tasks]


# -- results -----------------------------------------------------------------------------------------
def _value(row: dict, key: str) -> float:
    v = row.get(key)
    return float(v) if v is not None else math.nan


def judge(row: dict, bounds: dict) -> dict:
    """Add ``within_bounds`` and ``missed`` to a row."""
    if row["status"] != "complete":
        row["within_bounds"], row["missed"] = None, ""
        return row
    missed = []
    err = _value(row, "max_end_of_transition_error_mm")
    if not err <= bounds["end_error_mm"]:
        missed.append(f"end-of-transition error {err:.3f} mm > {bounds['end_error_mm']:g} mm"
                      if math.isfinite(err) else "no transition ended")
    u = _value(row, "max_abs_u_V")
    if not u < bounds["u_V"] - 1e-9:
        missed.append(f"max |u| {u:.2f} V reached the {bounds['u_V']:g} V limit")
    row["within_bounds"], row["missed"] = not missed, "; ".join(missed)
    return row


def flat_rows(spec: SweepSpec, rows: list[dict]) -> tuple[list[str], list[dict]]:
    """(header, rows) of runs.csv."""
    header = ["index", "status", *spec.columns, *METRICS, "within_bounds", "missed", "cause"]
    out = []
    for row in rows:
        judge(row, spec.bounds)
        flat = {"index": row["index"], "status": row["status"]}
        flat.update({c: row["parameters"].get(c) for c in spec.columns})
        flat.update({m: row.get(m) for m in METRICS})
        flat.update({"within_bounds": row["within_bounds"], "missed": row["missed"], "cause": row["cause"]})
        out.append(flat)
    return header, out


def _cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return "" if math.isnan(value) else repr(value)
    return str(value)


def _write_csv(path: Path, header: list[str], rows: list[dict]) -> Path:
    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for row in rows:
            w.writerow([_cell(row[h]) for h in header])
    return tmp


def percentiles(values) -> dict:
    """n, p50, p95, max of the finite values (numpy's linear percentiles); None when empty."""
    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], float)
    if not v.size:
        return {"n": 0, "p50": None, "p95": None, "max": None}
    return {"n": int(v.size), "p50": float(np.percentile(v, 50)), "p95": float(np.percentile(v, 95)),
            "max": float(v.max())}


def summarize(spec: SweepSpec, flat: list[dict], run: Optional[SweepRun] = None) -> dict:
    complete = [r for r in flat if r["status"] == "complete"]
    counts = {
        "runs": len(flat),
        "complete": len(complete),
        "failed": sum(r["status"] == "failed" for r in flat),
        "crashed": sum(r["status"] == "crashed" for r in flat),
        "within_bounds": sum(bool(r["within_bounds"]) for r in complete),
        "missed_bounds": sum(not r["within_bounds"] for r in complete),
        "end_error_over_bound": sum(not _value(r, "max_end_of_transition_error_mm") <= spec.bounds["end_error_mm"]
                                    for r in complete),
        "u_at_limit": sum(not _value(r, "max_abs_u_V") < spec.bounds["u_V"] - 1e-9 for r in complete),
        "not_settled": sum(not math.isfinite(_value(r, "settling_time_s")) for r in complete),
    }
    out = {
        "name": spec.name,
        "sweep_file": str(spec.path),
        "runs": spec.runs,
        "seed": spec.seed,
        "parameters": spec.columns,
        "counts": counts,
        "bounds": spec.bounds,
        "settling": {**spec.settling, "definition": "per transition: time from the end of the decelerating zone "
                     "until the XY position error stays within position_mm (and the swing amplitude within "
                     "swing_deg, if set) through the end of the dwell; max over transitions"},
        "metrics": {m: percentiles(_value(r, m) for r in complete) for m in SUMMARISED},
    }
    if run is not None:
        out["cluster"] = {"scheduler": run.scheduler, "workers": run.workers,
                          "startup_s": round(run.startup_s, 3), "run_s": round(run.run_s, 3),
                          "runs_per_s": round(len(flat) / run.run_s, 3) if run.run_s > 0 else None}
    return out


def _figures(spec: SweepSpec, flat: list[dict], out: Path) -> dict[Path, Path]:
    from .plots import _plt, _save

    plt = _plt()
    from matplotlib.ticker import MaxNLocator
    staged = {}
    complete = [r for r in flat if r["status"] == "complete"]
    fig, axes = plt.subplots(2, 3, figsize=(12, 7))
    for ax, m in zip(axes.flat, SUMMARISED):
        v = [x for x in (_value(r, m) for r in complete) if math.isfinite(x)]
        if v:
            ax.hist(v, bins=min(40, max(5, int(math.sqrt(len(v))) * 2)), color="tab:blue", alpha=0.8)
        if m == "max_end_of_transition_error_mm":
            ax.axvline(spec.bounds["end_error_mm"], color="tab:red", ls="--", label="bound")
        if m == "max_abs_u_V":
            ax.axvline(spec.bounds["u_V"], color="tab:red", ls="--", label="limit")
        ax.set_xlabel(LABELS[m])
        ax.set_ylabel("runs")
        ax.set_title(f"{len(v)} of {len(flat)} runs", fontsize=9)
    counts = summarize(spec, flat)["counts"]
    axes.flat[-1].axis("off")
    axes.flat[-1].text(0.05, 0.95, "\n".join(f"{k}: {v}" for k, v in counts.items()), va="top", family="monospace")
    fig.suptitle(f"sweep {spec.name}: {len(flat)} runs, seed {spec.seed}")
    fig.subplots_adjust(left=0.06, right=0.98, top=0.9, bottom=0.08, hspace=0.4, wspace=0.3)
    staged[out / "hist_metrics.png"] = _save(fig, out / "hist_metrics.png")
    # the drawn columns that vary (a fixed gust entry or the noise seed tells nothing here)
    params = [c for c in spec.columns if c != "plant.noise_seed"
              and len({r[c] for r in flat if r[c] is not None}) > 1]
    if not params:
        return staged
    ncols = min(4, len(params))
    nrows = math.ceil(len(params) / ncols)
    for m in SUMMARISED:
        fig, axes = plt.subplots(nrows, ncols, figsize=(3.2 * ncols, 2.8 * nrows), squeeze=False)
        for ax, p in zip(axes.flat, params):
            for group, color, label in ((lambda r: r["within_bounds"], "tab:blue", "within bounds"),
                                        (lambda r: not r["within_bounds"], "tab:red", "missed a bound")):
                pts = [(float(r[p]), _value(r, m)) for r in complete if group(r) and r[p] is not None]
                if pts:
                    ax.scatter(*zip(*pts), s=8, color=color, label=label)
            if m == "max_end_of_transition_error_mm":
                ax.axhline(spec.bounds["end_error_mm"], color="tab:red", ls="--", lw=0.8)
            if m == "max_abs_u_V":
                ax.axhline(spec.bounds["u_V"], color="tab:red", ls="--", lw=0.8)
            ax.set_xlabel(p, fontsize=8)
            ax.set_ylabel(LABELS[m], fontsize=8)
            ax.xaxis.set_major_locator(MaxNLocator(4))
            ax.tick_params(labelsize=7)
        for ax in list(axes.flat)[len(params):]:
            ax.axis("off")
        fig.suptitle(f"sweep {spec.name}: {LABELS[m]} against the drawn parameters (red: missed a bound)",
                     fontsize=10)
        fig.subplots_adjust(left=0.08, right=0.98, top=1 - 0.6 / (2.8 * nrows), bottom=0.5 / (2.8 * nrows),
                            hspace=0.55, wspace=0.4)
        name = f"scatter_{m}.png"
        staged[out / name] = _save(fig, out / name)
    return staged


def prepare(out: Path) -> Path:
    """Create ``out`` and remove what an earlier sweep left there."""
    out.mkdir(parents=True, exist_ok=True)
    for name in (RUNS_CSV, FAILURES_CSV, SUMMARY_JSON, SWEEP_TOML, PARTIAL_CSV, ERROR_TXT):
        (out / name).unlink(missing_ok=True)
    for pattern in ("hist_*.png", "scatter_*.png", ".*.tmp"):
        for p in out.glob(pattern):
            p.unlink()
    return out


def write_outputs(spec: SweepSpec, rows: list[dict], out: Path, run: Optional[SweepRun] = None) -> list[Path]:
    """Every output file, staged under temporary names and renamed at the end; runs.csv last."""
    header, flat = flat_rows(spec, rows)
    try:
        staged = {out / FAILURES_CSV: _write_csv(out / FAILURES_CSV, header, [
            r for r in flat if r["status"] != "complete" or not r["within_bounds"]])}
        summary = summarize(spec, flat, run)
        tmp = out / f".{SUMMARY_JSON}.tmp"
        tmp.write_text(json.dumps(summary, indent=2) + "\n")
        staged[out / SUMMARY_JSON] = tmp
        tmp = out / f".{SWEEP_TOML}.tmp"
        tmp.write_text(spec.text)
        staged[out / SWEEP_TOML] = tmp
        staged.update(_figures(spec, flat, out))
        staged[out / RUNS_CSV] = _write_csv(out / RUNS_CSV, header, flat)
    except BaseException:
        for tmp in out.glob(".*.tmp"):
            tmp.unlink(missing_ok=True)
        raise
    order = sorted(staged, key=lambda p: p.name == RUNS_CSV)
    for final in order:
        os.replace(staged[final], final)
    return order


def write_interrupted(spec: SweepSpec, rows: list[dict], out: Path, message: str) -> list[Path]:
    """What an interrupted sweep leaves: the rows so far as runs.partial.csv, and error.txt."""
    header, flat = flat_rows(spec, rows)
    os.replace(_write_csv(out / PARTIAL_CSV, header, flat), out / PARTIAL_CSV)
    (out / ERROR_TXT).write_text(message + "\n")
    return [out / PARTIAL_CSV, out / ERROR_TXT]


# -- the command -----------------------------------------------------------------------------------
def run_sweep_command(args) -> int:
    """``crane sweep --config FILE [--workers N] [--scheduler ADDRESS] [--out DIR]``."""
    check_cluster_args(args.workers, args.scheduler)
    spec = load_sweep_file(args.config)
    tasks = make_tasks(spec, crash=crash_hook_runs())
    out = prepare(Path(args.out) if args.out else Path("results") / f"sweep-{spec.name}")
    progress = SweepProgress(spec.name, len(tasks))
    where = f"the cluster at {args.scheduler}" if args.scheduler else \
        f"a local cluster of {args.workers or os.cpu_count()} worker processes"
    print(f"sweep {spec.name}: {spec.runs} runs on {where}", file=sys.stderr)
    run = execute(tasks, workers=args.workers, scheduler=args.scheduler, progress=progress)
    if run.interrupted:
        write_interrupted(spec, run.rows, out, f"interrupted after {len(run.rows)} of {spec.runs} runs")
        raise KeyboardInterrupt
    try:
        written = write_outputs(spec, run.rows, out, run)
    except KeyboardInterrupt:
        write_interrupted(spec, run.rows, out, f"interrupted while writing the outputs of all {spec.runs} runs")
        raise
    summary = json.loads((out / SUMMARY_JSON).read_text())
    c = summary["counts"]
    print(f"sweep {spec.name}: {c['runs']} runs in {run.run_s:.1f} s on {run.workers} workers "
          f"({summary['cluster']['runs_per_s']} runs/s; cluster start {run.startup_s:.1f} s): "
          f"{c['complete']} complete, {c['failed']} failed, {c['crashed']} crashed, "
          f"{c['missed_bounds']} missed a bound, {c['not_settled']} not settled")
    for m in SUMMARISED:
        p = summary["metrics"][m]
        if p["n"]:
            print(f"  {LABELS[m]:<30} p50 {p['p50']:9.4g}  p95 {p['p95']:9.4g}  max {p['max']:9.4g}  (n = {p['n']})")
    for path in written:
        print(f"  wrote {path}")
    return 0
