"""The fmpy-based co-simulation master.

A thin loop over fmpy's ctypes functions: value references and buffers are resolved once
at start-up, each communication step is a fixed sequence of ``fmi2SetReal`` / ``fmi2DoStep``
/ ``fmi2GetReal`` calls on preallocated arrays, and time is ``t_k = t_0 + k h``.

Coupling
    ``gauss-seidel`` (default): components step one after the other in dataflow order,
    each reading the outputs its sources produced *in this step* (planner -> controller ->
    plant reproduces the paper's discrete loop with no added delay).  ``jacobi``: every
    component steps on the outputs of the previous step (one step of delay on every
    connection; libcosim's scheme).

Recording
    Row 0 holds the outputs after initialization at t_0; row k+1 the outputs after the step
    [t_k, t_k+1], time-stamped t_k+1.  A discrete component's row k+1 is what it holds over
    that step (its sample-k output); the plant's is its state at t_k+1.
"""
from __future__ import annotations

import ctypes
import signal
import time as _time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional

import numpy as np
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
from fmpy import calloc, free

from . import interrupts
from .archive import safe_extract
from .system import (ComponentInfo, ConfigError, Connection, apply_renames, connect, connect_explicit,
                     infer_renames, load_component)

COUPLINGS = ("gauss-seidel", "jacobi")


class RunInterrupted(Exception):
    """The run was interrupted (SIGINT or SIGTERM) between two steps, at ``time`` [s]."""

    def __init__(self, time: float, signum: int = signal.SIGINT):
        self.time, self.signum = time, signum
        super().__init__(f"interrupted at t = {time:.2f} s")

    @property
    def exit_code(self) -> int:
        return interrupts.EXIT_CODES.get(self.signum, 130)


class SimulationError(Exception):
    """A component failed during the run; carries component, time and its log message."""

    def __init__(self, component: str, time: float, function: str, status: int, message: str):
        self.component, self.time, self.function, self.status, self.log = component, time, function, status, message
        label = {2: "discard", 3: "error", 4: "fatal"}.get(status, str(status))
        super().__init__(f"{component} failed at t = {time:.2f} s ({function} -> {label}): {message}")


@dataclass
class Schedule:
    """A time schedule for a free input: zero-order hold of ``values`` from each of ``times`` on."""

    target: str                 # "component.input"
    times: list[float]
    values: list[float]

    def sample(self, t: np.ndarray, before: float = np.nan) -> np.ndarray:
        """Values at times ``t`` [s]; ``before`` until the first time (the input's start value).

        The master refuses non-finite schedule values, so NaN can mark "before the first time".
        """
        times = np.asarray(self.times, float)
        values = np.asarray(self.values, float)
        idx = np.searchsorted(times, t + 1e-9, side="right") - 1
        return np.where(idx >= 0, values[np.clip(idx, 0, None)], before)


@dataclass
class SystemConfig:
    """Everything a run needs, as data.

    ``components`` is ordered in dataflow (Gauss-Seidel) order.  ``parameters`` are set
    explicitly (a component that lacks one is an error); ``presets`` are soft: each applies
    only where the FMU declares it (the paper's switches), and the run records the ones it
    skipped.  ``init_links`` copy an output of an initialized component into a parameter of a
    later one before it initializes, e.g. the plant starts where the planner's reference
    starts; they are soft like presets.  ``renames`` map, per component, an FMU's own variable
    names to system (contract) names.
    """

    components: dict[str, Path]
    parameters: dict[str, dict[str, object]] = field(default_factory=dict)
    presets: dict[str, dict[str, object]] = field(default_factory=dict)
    renames: dict[str, dict[str, str]] = field(default_factory=dict)
    free_inputs: tuple[str, ...] = ()
    init_links: tuple[tuple[str, str, str, str], ...] = ()
    #: check the components that fill a role against the contract (cranefmi.contract)
    use_contract: bool = True
    schedules: list[Schedule] = field(default_factory=list)
    coupling: str = "gauss-seidel"
    step_size: float = 0.01
    start_time: float = 0.0
    stop_time: Optional[float] = None
    #: (component, Boolean output): stop once it is true.  Without that output the run ends at
    #: the component's DefaultExperiment stopTime, and without one it cannot start.
    stop_when: Optional[tuple[str, str]] = None
    #: (component, output) read after initialization that estimates the end of the run: what an
    #: exported system (SSP, OSP) uses as its fixed stop time when ``stop_when`` has none
    stop_estimate: Optional[tuple[str, str]] = None
    #: explicit connections (source, output, target, input) by the FMUs' own names, e.g. from an
    #: SSD; None: by system name
    connections: Optional[tuple[tuple[str, str, str, str], ...]] = None
    max_time: float = 3600.0


@dataclass
class Results:
    """Recorded outputs: ``data[:, j]`` is column ``columns[j]`` ("component.variable")."""

    time: np.ndarray
    columns: list[str]
    data: np.ndarray
    complete: bool
    wall_time: float
    steps: int
    error: Optional[str] = None
    meta: dict = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.data[:, self.columns.index(name)]

    def has(self, name: str) -> bool:
        return name in self.columns


class _Instance:
    """One loaded FMU with its buffers (internal to the master)."""

    def __init__(self, info: ComponentInfo):
        self.info = info
        self.name = info.name
        self.messages: list[tuple[int, str]] = []
        self.unzip_dir = safe_extract(info.path)

        def logger(_env, _instance, status, _category, message):
            if status >= 1:
                self.messages.append((status, message.decode("utf-8", "replace")))

        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = fmi2CallbackLoggerTYPE(logger)
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        md = info.model_description
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=self.unzip_dir,
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=info.name)
        self.instantiated = False

    def last_message(self) -> str:
        for status, msg in reversed(self.messages):
            if status >= 2:
                return msg.strip().splitlines()[0] if msg.strip() else msg
        return "no message logged"

    def function(self, name):
        return self.fmu._functions[name]

    def close(self):
        if self.instantiated:
            try:
                self.function("fmi2Terminate")(self.fmu.component)
                self.function("fmi2FreeInstance")(self.fmu.component)
            finally:
                self.instantiated = False
                self.fmu.freeLibrary()
        import shutil

        shutil.rmtree(self.unzip_dir, ignore_errors=True)


class Master:
    """Load, connect, initialize and step the components of a :class:`SystemConfig`."""

    def __init__(self, config: SystemConfig):
        if config.coupling not in COUPLINGS:
            raise ConfigError(f"unknown coupling {config.coupling!r}; choose one of {', '.join(COUPLINGS)}")
        if not config.step_size > 0:
            raise ConfigError(f"step size must be positive, got {config.step_size}")
        self.config = config
        infos = [load_component(name, path) for name, path in config.components.items()]
        renames = {comp: dict(m) for comp, m in config.renames.items()}
        if config.connections is not None:
            for comp, mapping in infer_renames(infos, config.connections).items():
                renames.setdefault(comp, {}).update(mapping)
        self.infos, problems = apply_renames(infos, renames)
        self.renames = {c.name: dict(c.renames) for c in self.infos if c.renames}
        schedule_targets = [s.target for s in config.schedules]
        free = set(config.free_inputs) | set(schedule_targets)
        try:
            if config.connections is None:
                wiring = connect(self.infos, free, config.use_contract)
            else:
                wiring = connect_explicit(self.infos, config.connections, free, config.use_contract)
        except ConfigError as err:
            problems += err.problems
            wiring = None
        #: what the run reports about its system: warnings, presets and links skipped, stop rule
        self.warnings: list[str] = list(wiring.warnings) if wiring else []
        self.connections: list[Connection] = wiring.connections if wiring else []
        self.skipped: list[dict] = []
        problems += self._check_parameters()
        problems += self._check_schedules()
        problems += self._resolve_stop()
        if problems:
            raise ConfigError(list(dict.fromkeys(problems)))

    # -- start-up validation ------------------------------------------------------------
    def _check_parameters(self) -> list[str]:
        """Explicit parameters must exist; presets and init links apply where they can."""
        by_name = {i.name: i for i in self.infos}
        problems = []
        self.parameters: dict[str, dict[str, object]] = {}
        for comp, params in self.config.presets.items():
            for name, value in params.items():
                reason = self._preset_refusal(by_name.get(comp), comp, name, value)
                if reason:
                    self.skipped.append({"preset": f"{comp}.{name}", "value": value, "reason": reason})
                else:
                    self.parameters.setdefault(comp, {})[name] = value
        for comp, params in self.config.parameters.items():
            if comp not in by_name:
                problems.append(f"parameters given for unknown component {comp!r}")
                continue
            for name, value in params.items():
                var = by_name[comp].variable(name)
                if var is None:
                    problems.append(f"{comp} ({by_name[comp].path.name}) has no variable {name!r}")
                elif var.causality != "parameter":
                    problems.append(f"{comp}.{name} is a {var.causality}, not a parameter")
                else:
                    try:
                        _coerce(var, value, f"{comp}.{name}")
                    except ConfigError as err:
                        problems.append(str(err))
                    self.parameters.setdefault(comp, {})[name] = value
        self.init_links = []
        for link in self.config.init_links:
            src, out, dst, param = link
            missing = [f"{comp} has no {causality} {name!r}" for comp, name, causality in
                       ((src, out, "output"), (dst, param, "parameter"))
                       if not (comp in by_name and by_name[comp].variable(name) is not None
                               and by_name[comp].variable(name).causality == causality)]
            if missing:
                self.skipped.append({"preset": f"{dst}.{param} = {src}.{out}", "value": None,
                                     "reason": "; ".join(missing)})
            else:
                self.init_links.append(link)
        return problems

    @staticmethod
    def _preset_refusal(info: Optional[ComponentInfo], comp: str, name: str, value) -> Optional[str]:
        """Why a preset does not apply to ``info`` (None: it applies)."""
        if info is None:
            return f"no component {comp!r}"
        var = info.variable(name)
        if var is None or var.causality != "parameter":
            return f"{info.path.name} has no parameter {name!r}"
        try:
            _coerce(var, value, f"{comp}.{name}")
        except ConfigError:
            return f"{info.path.name} declares {name!r} as {var.type}"
        return None

    def _check_schedules(self) -> list[str]:
        by_name = {i.name: i for i in self.infos}
        problems = []
        for s in self.config.schedules:
            comp, _, name = s.target.partition(".")
            var = by_name[comp].variable(name) if comp in by_name else None
            if var is None or var.causality != "input" or var.type != "Real":
                problems.append(f"schedule target {s.target} is not a Real input of a component")
            elif len(s.times) != len(s.values) or not s.times:
                problems.append(f"schedule for {s.target}: times and values must be non-empty and of equal length")
            elif any(b < a for a, b in zip(s.times, s.times[1:])):
                problems.append(f"schedule for {s.target}: times must be increasing")
            else:
                bad = [v for v in list(s.times) + list(s.values) if not np.isfinite(v)]
                if bad:
                    problems.append(f"schedule for {s.target}: times and values must be finite numbers, "
                                    f"got {bad[0]}")
        return problems

    def _resolve_stop(self) -> list[str]:
        """The run's end: the stop time, else a Boolean output, else a DefaultExperiment stopTime."""
        cfg = self.config
        self.stop_time, self.stop_when, self.stop_estimate = cfg.stop_time, None, None
        by_name = {i.name: i for i in self.infos}
        if cfg.stop_estimate is not None:
            comp, name = cfg.stop_estimate
            if comp in by_name and by_name[comp].variable(name) is not None:
                self.stop_estimate = cfg.stop_estimate
        if cfg.stop_time is not None:
            self.stop_rule = f"stop time {cfg.stop_time!r} s"
            return check_stop_time(cfg.stop_time, cfg.start_time, cfg.step_size)
        if cfg.stop_when is None:
            self.stop_rule = f"at most {cfg.max_time:g} s"
            return []
        comp, name = cfg.stop_when
        info = by_name.get(comp)
        if info is None:
            return [f"stop condition names unknown component {comp!r}"]
        var = info.variable(name)
        if var is not None and var.causality == "output" and var.type == "Boolean":
            self.stop_when = cfg.stop_when
            self.stop_rule = f"when {comp}.{name} becomes true (at most {cfg.max_time:g} s)"
            return []
        experiment = info.model_description.defaultExperiment
        stop = getattr(experiment, "stopTime", None) if experiment is not None else None
        if stop is not None:
            self.stop_time = float(stop)
            self.stop_rule = f"the DefaultExperiment stopTime {self.stop_time:g} s of {info.label}"
            return [f"{info.label}: DefaultExperiment {p}" for p in
                    check_stop_time(self.stop_time, cfg.start_time, cfg.step_size)]
        return [f"{info.label} has no Boolean output {name!r} and no DefaultExperiment stopTime: "
                "give the stop time (--stop-time SECONDS, or stop_time in a scenario file)"]

    def initial_values(self) -> tuple[dict[str, dict[str, object]], Optional[float]]:
        """Initialize every component once and report what a fixed description needs.

        Returns the parameter values the initial-state links resolve to (``{component:
        {parameter: value}}``, e.g. the plant's start where the planner's reference starts)
        and the value of ``stop_estimate`` (None without one).  Every instance is freed.
        """
        cfg = self.config
        instances = []
        try:
            for info in self.infos:
                instances.append(_Instance(info))
            self._initialize(instances, cfg.start_time)
            by_name = {i.name: i for i in instances}
            linked: dict[str, dict[str, object]] = {}
            for src, out, dst, param in self.init_links:
                value = _get_one(by_name[src], by_name[src].info.variable(out), cfg.start_time)
                linked.setdefault(dst, {})[param] = value
            stop = None
            if self.stop_estimate is not None:
                comp, name = self.stop_estimate
                stop = float(_get_one(by_name[comp], by_name[comp].info.variable(name), cfg.start_time))
            return linked, stop
        finally:
            for inst in instances:
                inst.close()

    # -- run ------------------------------------------------------------------------------
    def run(self, progress: Optional[Callable[[float, float], None]] = None, sink=None,
            window: int = 4096) -> Results:
        """Run to the stop time (or until ``stop_when``).

        With ``sink``, a callable ``sink(first_row, columns, data)``, the recorded rows are
        handed over in blocks of ``window`` steps as the run goes (memory stays constant) and
        the returned Results hold no rows.  Every instance is freed whatever happens.  A
        component failure raises
        :class:`SimulationError`, an interrupt :class:`RunInterrupted`; both carry the partial
        results (``err.results``, marked incomplete).
        """
        cfg = self.config
        h, t0 = cfg.step_size, cfg.start_time
        horizon = self.stop_time if self.stop_time is not None else cfg.max_time
        n_max = int(round((horizon - t0) / h))
        if n_max < 1:
            raise ConfigError(f"stop time {horizon} must be at least one step after the start {t0}")
        instances = []
        started = _time.perf_counter()
        self.startup_time = None
        plan = None
        k = 0
        # SIGINT/SIGTERM are recorded, never raised inside an FMU's code; the loop stops
        # between steps (see orchestration.interrupts)
        with interrupts.deferred():
            try:
                for info in self.infos:
                    instances.append(_Instance(info))
                self._initialize(instances, t0)
                interrupts.check()
                plan = _StepPlan(instances, self.connections, cfg, n_max, self.stop_when)
                plan.allocate(window + 1 if sink is not None else n_max + 1)
                self.startup_time = _time.perf_counter() - started
                k = plan.loop(t0, h, n_max, progress, _deduplicated(sink) if sink is not None else None,
                              interrupts.pending)
            except (SimulationError, KeyboardInterrupt, interrupts.Interrupted) as err:
                k = plan.steps_done if plan is not None else 0
                if not isinstance(err, SimulationError):
                    err = RunInterrupted(t0 + k * h, getattr(err, "signum", signal.SIGINT))
                # a refusal before the first step is the configuration's (a parameter out of range)
                err.during_startup = plan is None
                err.results = self._results(plan, t0, h, k, False, _time.perf_counter() - started, str(err))
                raise err from None
            finally:
                for inst in instances:
                    inst.close()
        return self._results(plan, t0, h, k, True, _time.perf_counter() - started, None)

    def _results(self, plan, t0, h, k, complete, wall, error):
        if plan is not None and plan.real is not None and getattr(plan, "base", 0) == 0 and k < plan.real.shape[0]:
            columns, data = plan.data(k + 1)
        elif plan is not None:
            columns, data = plan.columns + plan.disc_columns, np.zeros((0, len(plan.columns + plan.disc_columns)))
        else:
            columns, data = [], np.zeros((0, 0))
        keep = _unique_columns(columns)
        return Results(time=t0 + h * np.arange(data.shape[0]), columns=[columns[i] for i in keep],
                       data=data[:, keep], complete=complete, wall_time=wall, steps=k, error=error,
                       meta={"coupling": self.config.coupling, "step_size": h,
                             "components": {i.name: str(i.path) for i in self.infos},
                             # unpacking, loading and initializing the FMUs, before the first step
                             "startup_s": self.startup_time, **self.report()})

    def report(self) -> dict:
        """What the run records about its system: warnings, skipped presets, name mappings, stop rule."""
        return {"warnings": list(self.warnings), "presets_skipped": [dict(s) for s in self.skipped],
                "renames": {c: dict(m) for c, m in self.renames.items()}, "stop": self.stop_rule}

    def _initialize(self, instances: list[_Instance], t0: float):
        cfg = self.config
        by_name = {i.name: i for i in instances}
        for inst in instances:
            fmu = inst.fmu
            try:
                fmu.instantiate(callbacks=inst._callbacks, loggingOn=True)
            except Exception:
                raise SimulationError(inst.name, t0, "fmi2Instantiate", 4, inst.last_message()) from None
            inst.instantiated = True
            comp = fmu.component
            _check(inst, t0, "fmi2SetupExperiment",
                   inst.function("fmi2SetupExperiment")(comp, 0, 0.0, t0, 0, 0.0))
            _check(inst, t0, "fmi2EnterInitializationMode", inst.function("fmi2EnterInitializationMode")(comp))
            values = dict(self.parameters.get(inst.name, {}))
            for src, out, dst, param in self.init_links:
                if dst == inst.name and param not in values:
                    source = by_name[src]
                    var = source.info.variable(out)
                    values[param] = _get_one(source, var, t0)
            for name, value in values.items():
                _set_one(inst, inst.info.variable(name), value, t0)
            _check(inst, t0, "fmi2ExitInitializationMode", inst.function("fmi2ExitInitializationMode")(comp))


#: the most steps one run may take (a larger stop time is a typing error, not an experiment)
MAX_STEPS = 10 ** 8


def check_stop_time(stop_time, start_time: float, step_size: float) -> list[str]:
    """Problems of a stop time [s]: it must be a finite number after the start, at most MAX_STEPS steps."""
    if isinstance(stop_time, bool) or not isinstance(stop_time, (int, float)) or not np.isfinite(stop_time):
        return [f"stop_time = {stop_time!r} must be a finite number of seconds in "
                f"({start_time:g}, {start_time + MAX_STEPS * step_size:g}] s"]
    steps = (stop_time - start_time) / step_size
    if not 1 <= round(steps) <= MAX_STEPS:
        return [f"stop_time = {stop_time:g} s is outside its valid range "
                f"[{start_time + step_size:g}, {start_time + MAX_STEPS * step_size:g}] s "
                f"(at least one and at most {MAX_STEPS:.0e} steps of {step_size:g} s)"]
    return []


def _deduplicated(sink):
    """The sink, handed each column once (an output feeding two components is recorded twice)."""
    def forward(first, columns, data):
        keep = _unique_columns(columns)
        sink(first, [columns[i] for i in keep], data[:, keep])
    return forward


def _unique_columns(columns):
    seen, keep = set(), []
    for i, c in enumerate(columns):
        if c not in seen:
            seen.add(c)
            keep.append(i)
    return keep


def _check(inst: _Instance, t: float, function: str, status: int):
    if status > 1:
        raise SimulationError(inst.name, t, function, status, inst.last_message())


def _coerce(var, value, label):
    """``value`` as the FMI type of ``var``; ConfigError unless it has that type already.

    A Real takes integers and floats (never strings or booleans); Integer and Boolean take
    only their own type.  numpy scalars count as the Python type they hold.
    """
    if isinstance(value, np.generic):
        value = value.item()
    if var.type == "Real" and isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    if var.type in ("Integer", "Enumeration") and isinstance(value, int) and not isinstance(value, bool):
        return int(value)
    if var.type == "Boolean" and isinstance(value, bool):
        return value
    kind = "a number" if var.type == "Real" else ("an integer" if var.type == "Integer" else "true or false")
    raise ConfigError(f"{label} is {var.type}: it takes {kind}, not {value!r}")


def _set_one(inst: _Instance, var, value, t):
    value = _coerce(var, value, f"{inst.name}.{var.name}")
    vr = (ctypes.c_uint * 1)(var.valueReference)
    comp = inst.fmu.component
    if var.type == "Real":
        status = inst.function("fmi2SetReal")(comp, vr, 1, (ctypes.c_double * 1)(value))
    elif var.type == "Integer":
        status = inst.function("fmi2SetInteger")(comp, vr, 1, (ctypes.c_int * 1)(value))
    else:
        status = inst.function("fmi2SetBoolean")(comp, vr, 1, (ctypes.c_int * 1)(int(value)))
    if status > 1:
        raise SimulationError(inst.name, t, f"fmi2Set{var.type}({var.name})", status, inst.last_message())


def _get_one(inst: _Instance, var, t):
    vr = (ctypes.c_uint * 1)(var.valueReference)
    comp = inst.fmu.component
    kind = {"Real": ctypes.c_double, "Integer": ctypes.c_int, "Boolean": ctypes.c_int}[var.type]
    buf = (kind * 1)()
    _check(inst, t, f"fmi2Get{var.type}({var.name})", inst.function(f"fmi2Get{var.type}")(comp, vr, 1, buf))
    return bool(buf[0]) if var.type == "Boolean" else buf[0]


# ctypes prototypes of the calls in the step loop, with plain addresses for every array: a
# Python int is the cheapest argument ctypes converts, and it lets the FMUs write their
# outputs straight into the results array (no copy per step).  PYFUNCTYPE keeps the GIL
# across the call: the master is single-threaded, and a pythonfmu FMU would take it back
# at once anyway (measured: 3 us per step less than releasing it).
_GET_SET = ctypes.PYFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p)
_DO_STEP = ctypes.PYFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int)


def _address(array) -> int:
    return ctypes.addressof(array)


class _StepPlan:
    """The per-step call sequence with every value reference and address resolved in advance.

    Real outputs of every step land directly in row k+1 of ``real`` (float64), Integer and
    Boolean outputs in row k+1 of ``discrete`` (int32, fmi2Integer and fmi2Boolean are C int).
    A connection's input reads the slice of its source's outputs in the row the coupling
    prescribes: this step's row for a source that already stepped (Gauss-Seidel), else the
    previous one.
    """

    def __init__(self, instances, connections, cfg: SystemConfig, n_max: int, stop_when=None):
        self.instances = instances
        self.cfg = cfg
        n = len(instances)
        index = {inst.name: i for i, inst in enumerate(instances)}
        feeds = []
        for inst in instances:
            groups: dict[str, list[Connection]] = {}
            for c in connections:
                if c.target.component == inst.name:
                    groups.setdefault(c.source.component, []).append(c)
            feeds.append(groups)
        # Real outputs per component: one contiguous block per consumer, then the rest
        self.out_names, out_vrs, block_start = [], [], []
        for inst in instances:
            names, vrs, starts = [], [], {}
            for j, target in enumerate(instances):
                conns = feeds[j].get(inst.name)
                if conns:
                    starts[j] = len(names)
                    for c in conns:
                        names.append(c.source.key)
                        vrs.append(c.source.value_reference)
            for port in inst.info.ports("output").values():
                if port.type == "Real" and port.key not in names:
                    names.append(port.key)
                    vrs.append(port.value_reference)
            self.out_names.append(names)
            out_vrs.append(vrs)
            block_start.append(starts)
        self.widths = [len(v) for v in out_vrs]
        self.offsets = [int(o) for o in np.cumsum([0] + self.widths[:-1])]
        self.width = int(sum(self.widths))
        self.disc_ports = [[p for p in inst.info.ports("output").values() if p.type in ("Integer", "Boolean")]
                           for inst in instances]
        self.disc_widths = [len(p) for p in self.disc_ports]
        self.disc_offsets = [int(o) for o in np.cumsum([0] + self.disc_widths[:-1])]
        self.disc_width = int(sum(self.disc_widths))
        # value-reference arrays live as long as the plan
        self._keep = []

        def vr_array(vrs):
            arr = (ctypes.c_uint * max(1, len(vrs)))(*vrs)
            self._keep.append(arr)
            return _address(arr)

        self.out_vr = [vr_array(v) for v in out_vrs]
        self.int_vr = [vr_array([p.value_reference for p in ports if p.type == "Integer"])
                       for ports in self.disc_ports]
        self.bool_vr = [vr_array([p.value_reference for p in ports if p.type == "Boolean"])
                        for ports in self.disc_ports]
        self.n_int = [sum(p.type == "Integer" for p in ports) for ports in self.disc_ports]
        self.n_bool = [sum(p.type == "Boolean" for p in ports) for ports in self.disc_ports]
        # inputs: (dst value references, count, source index, byte offset of the block in a row)
        self.inputs = []
        for i in range(n):
            groups = []
            for source, conns in feeds[i].items():
                s = index[source]
                dst = vr_array([c.target.value_reference for c in conns])
                groups.append((dst, len(conns), s, 8 * (self.offsets[s] + block_start[s][i])))
            self.inputs.append(groups)
        # scheduled inputs: a table of one row of values per step
        self.sched = [None] * n
        t = cfg.start_time + cfg.step_size * np.arange(n_max + 1)
        for i, inst in enumerate(instances):
            mine = [s for s in cfg.schedules if s.target.partition(".")[0] == inst.name]
            if not mine:
                continue
            variables = [inst.info.variable(s.target.partition(".")[2]) for s in mine]
            table = np.ascontiguousarray(np.stack(
                [s.sample(t, float(v.start or 0.0)) for s, v in zip(mine, variables)], axis=1))
            self.sched[i] = (vr_array([v.valueReference for v in variables]), len(mine), table)
        # stop condition: a Boolean output
        self.stop = None
        if stop_when is not None:
            comp, name = stop_when
            if comp not in index:
                raise ConfigError(f"stop condition names unknown component {comp!r}")
            i = index[comp]
            bools = [p.key for p in self.disc_ports[i] if p.type == "Boolean"]
            if name not in bools:
                raise ConfigError(f"stop condition: {comp} has no Boolean output {name!r}")
            self.stop = (i, self.disc_offsets[i] + self.n_int[i] + bools.index(name))
        self.columns = []
        for i, inst in enumerate(instances):
            self.columns += [f"{inst.name}.{name}" for name in self.out_names[i]]
        self.disc_columns = []
        for i, inst in enumerate(instances):
            ports = ([p for p in self.disc_ports[i] if p.type == "Integer"]
                     + [p for p in self.disc_ports[i] if p.type == "Boolean"])
            self.disc_columns += [f"{inst.name}.{p.key}" for p in ports]
        self.steps_done = 0
        self.real = self.discrete = None

    def allocate(self, rows):
        # zero pages cost nothing until a step writes them, so a whole horizon can be allocated
        self.real = np.zeros((rows, max(1, self.width)))
        self.discrete = np.zeros((rows, max(1, self.disc_width)), dtype=np.int32)
        return self

    def data(self, rows: int, first: int = 0):
        """(columns, array) of rows ``first`` to ``rows - 1``, discrete outputs as floats."""
        real = self.real[first:rows, : self.width]
        disc = self.discrete[first:rows, : self.disc_width].astype(float)
        return self.columns + self.disc_columns, np.hstack([real, disc])

    def loop(self, t0, h, n_max, progress, sink=None, interrupted=None):
        """Step until n_max or the stop condition; returns the number of steps taken.

        Without a sink the arrays hold the whole run.  With one, they are a window of
        ``len - 1`` steps: each time it is full its rows go to ``sink(first_row, columns,
        data)`` and its last row becomes row 0 of the next window, so memory stays constant.
        """
        insts = self.instances
        n = len(insts)
        dlls = [inst.fmu.dll for inst in insts]
        get_real = [_GET_SET(("fmi2GetReal", d)) for d in dlls]
        get_int = [_GET_SET(("fmi2GetInteger", d)) for d in dlls]
        get_bool = [_GET_SET(("fmi2GetBoolean", d)) for d in dlls]
        set_real = [_GET_SET(("fmi2SetReal", d)) for d in dlls]
        do_step = [_DO_STEP(("fmi2DoStep", d)) for d in dlls]
        comps = [inst.fmu.component for inst in insts]
        real_base, real_row = self.real.ctypes.data, 8 * self.real.shape[1]
        disc_base, disc_row = self.discrete.ctypes.data, 4 * self.discrete.shape[1]
        out_at = [8 * int(o) for o in self.offsets]
        disc_at = [4 * int(o) for o in self.disc_offsets]
        widths, out_vr = self.widths, self.out_vr
        int_vr, bool_vr, n_int, n_bool = self.int_vr, self.bool_vr, self.n_int, self.n_bool
        sched = [None if e is None else (e[0], e[1], e[2].ctypes.data, 8 * e[1]) for e in self.sched]
        jacobi = self.cfg.coupling == "jacobi"
        # for each component: its input groups as (dst, count, source, offset, source stepped earlier)
        inputs = [[(dst, count, s, off, (not jacobi) and s < i) for dst, count, s, off in self.inputs[i]]
                  for i in range(n)]

        def fetch(i, row, t):
            comp = comps[i]
            if widths[i] and get_real[i](comp, out_vr[i], widths[i], real_base + row * real_row + out_at[i]) > 1:
                _check(insts[i], t, "fmi2GetReal", 3)
            at = disc_base + row * disc_row + disc_at[i]
            if n_int[i] and get_int[i](comp, int_vr[i], n_int[i], at) > 1:
                _check(insts[i], t, "fmi2GetInteger", 3)
            if n_bool[i] and get_bool[i](comp, bool_vr[i], n_bool[i], at + 4 * n_int[i]) > 1:
                _check(insts[i], t, "fmi2GetBoolean", 3)

        def feed(i, p, k, t):
            comp = comps[i]
            previous = real_base + p * real_row
            for dst, count, _s, off, this_step in inputs[i]:
                if set_real[i](comp, dst, count, (previous + real_row if this_step else previous) + off) > 1:
                    _check(insts[i], t, "fmi2SetReal", 3)
            entry = sched[i]
            if entry is not None:
                vrs, count, base, stride = entry
                if set_real[i](comp, vrs, count, base + k * stride) > 1:
                    _check(insts[i], t, "fmi2SetReal", 3)

        for i in range(n):
            fetch(i, 0, t0)
        stop = self.stop
        discrete = self.discrete
        report_every = max(1, int(round(1.0 / h)))
        order = range(n)
        window = self.real.shape[0] - 1 if sink is not None else None
        self.base = 0               # step number of row 0
        flushed = 0                 # rows already given to the sink
        k = p = 0                   # step number, and the row holding its state
        try:
            while k < n_max:
                t = t0 + k * h
                if jacobi:
                    for i in order:
                        feed(i, p, k, t)
                    for i in order:
                        if do_step[i](comps[i], t, h, 1) > 1:
                            _check(insts[i], t, "fmi2DoStep", 3)
                    for i in order:
                        fetch(i, p + 1, t)
                else:
                    for i in order:
                        feed(i, p, k, t)
                        if do_step[i](comps[i], t, h, 1) > 1:
                            _check(insts[i], t, "fmi2DoStep", 3)
                        fetch(i, p + 1, t)
                k += 1
                p += 1
                self.steps_done = k
                if progress is not None and k % report_every == 0:
                    progress(t0 + k * h, t0 + n_max * h)
                if stop is not None and discrete[p, stop[1]]:
                    break
                if interrupted is not None and interrupted() is not None:
                    raise interrupts.Interrupted(interrupted())
                if p == window:
                    first = 0 if flushed == 0 else 1
                    sink(self.base + first, *self.data(p + 1, first))
                    flushed += p + 1 - first
                    self.real[0] = self.real[p]
                    self.discrete[0] = self.discrete[p]
                    self.base += p
                    p = 0
        finally:
            self.steps_done = k
            if sink is not None and p >= (0 if flushed == 0 else 1):
                first = 0 if flushed == 0 else 1
                sink(self.base + first, *self.data(p + 1, first))
        return k
