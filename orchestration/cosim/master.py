"""The fmpy-based co-simulation master.

:class:`Master` validates a :class:`~orchestration.cosim.config.SystemConfig` at construction
(:mod:`orchestration.cosim.validation`: nothing is loaded before every problem has been found),
then loads, initializes and steps its components (:mod:`orchestration.cosim.stepper`) and returns
:class:`~orchestration.cosim.results.Results`.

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

Observers
    ``Master(config).run([recorder, progress, ...])``: what records, shows or paces the run is
    an :class:`~orchestration.cosim.observers.Observer` of it; ``Master(config).run()`` has none
    and returns every row.

Kept instances
    ``Master(config).run(session=s)`` runs on the instances a :class:`Session` keeps from one
    run to the next (``fmi2Reset`` in between, then the run's own parameters) instead of
    instantiating the FMUs anew: what a sweep worker does, run after run.
"""
from __future__ import annotations

import signal
import threading
import time as _time
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from orchestration.cosim import interrupts
from orchestration.cosim.config import SystemConfig, coerce
from orchestration.cosim.errors import ConfigError, Interrupted, RunInterrupted, SimulationError
from orchestration.cosim.fmu import FATAL, FmuInstance, open_instance
from orchestration.cosim.observers import Observer, Observers, RunInfo
from orchestration.cosim.results import Results
from orchestration.cosim.stepper import Component, Hooks, Stepper
from orchestration.cosim.system import ComponentInfo
from orchestration.cosim.validation import System, validate

__all__ = ["Master", "Session"]


class Master:
    """Validate, load, connect, initialize and step the components of a :class:`SystemConfig`."""

    def __init__(self, config: SystemConfig):
        self.config = config
        self.system: System = validate(config)
        self.startup_time: Optional[float] = None

    # the validated system, as the run and its reports see it
    infos = property(lambda self: self.system.infos)
    connections = property(lambda self: self.system.connections)
    parameters = property(lambda self: self.system.parameters)
    init_links = property(lambda self: self.system.init_links)
    skipped = property(lambda self: self.system.skipped)
    warnings = property(lambda self: self.system.warnings)
    renames = property(lambda self: self.system.renames)
    stop_time = property(lambda self: self.system.stop_time)
    stop_when = property(lambda self: self.system.stop_when)
    stop_estimate = property(lambda self: self.system.stop_estimate)
    stop_rule = property(lambda self: self.system.stop_rule)

    def initial_values(self) -> tuple[dict[str, dict[str, object]], Optional[float]]:
        """Initialize every component once and report what a fixed description needs.

        Returns the parameter values the initial-state links resolve to (``{component:
        {parameter: value}}``, e.g. the plant's start where the planner's reference starts)
        and the value of ``stop_estimate`` (None without one).  Every instance is freed.
        """
        t0 = self.config.start_time
        components: list[Component] = []
        try:
            self._initialize(components, t0)
            by_name = {c.name: c for c in components}
            linked: dict[str, dict[str, object]] = {}
            for src, out, dst, param in self.init_links:
                linked.setdefault(dst, {})[param] = by_name[src].instance.read(by_name[src].info.variable(out), t0)
            stop = None
            if self.stop_estimate is not None:
                comp, name = self.stop_estimate
                stop = float(by_name[comp].instance.read(by_name[comp].info.variable(name), t0))
            return linked, stop
        finally:
            for c in components:
                c.instance.close()

    def columns(self) -> list[str]:
        """The columns a run records, known before it runs: every Real, Integer and Boolean output
        of every component, ``<component>.<variable>`` (the rows' order may differ)."""
        out = []
        for kinds in (("Real",), ("Integer",), ("Boolean",)):
            for info in self.infos:
                out += [f"{info.name}.{port.key}" for port in info.ports("output").values() if port.type in kinds]
        return list(dict.fromkeys(out))

    # -- run ------------------------------------------------------------------------------
    def run(self, observers: Sequence[Observer] = (), *, session: Optional["Session"] = None) -> Results:
        """Run to the stop time (or until ``stop_when``), telling ``observers`` as it goes.

        With an observer that ``records`` (:mod:`orchestration.cosim.observers`), the rows are
        handed over in windows as the run goes (memory stays constant) and the returned Results
        hold none once a window was handed over (a run shorter than a window keeps them); without
        one they hold every row.  Every instance is freed whatever happens
        (with ``session``: given back to it, see :class:`Session`).  A component failure raises
        :class:`SimulationError`, an interrupt (SIGINT, SIGTERM) :class:`RunInterrupted`; both
        carry the partial results (``err.results``, marked incomplete) and ``err.during_startup``
        (True if it came before the first step).  The observers see the end first, partial or not.
        """
        cfg = self.config
        h, t0 = cfg.step_size, cfg.start_time
        horizon = self.stop_time if self.stop_time is not None else cfg.max_time
        n_max = int(round((horizon - t0) / h))
        if n_max < 1:
            raise ConfigError(f"stop time {horizon} must be at least one step after the start {t0}")
        watch = Observers(observers)
        components: list[Component] = []
        started = _time.perf_counter()
        self.startup_time = None
        stepper: Optional[Stepper] = None
        failure: Optional[BaseException] = None
        # SIGINT/SIGTERM are recorded, never raised inside an FMU's code; the loop stops
        # between steps (see orchestration.cosim.interrupts)
        with interrupts.deferred():
            try:
                stepper = self._start(components, session, watch, n_max, started)
                k = stepper.loop(t0, h, n_max, self._hooks(stepper, watch))
            except (SimulationError, KeyboardInterrupt, Interrupted) as caught:
                failure = caught
                raise self._failed(caught, stepper, watch, started) from None
            except BaseException as err:
                failure = err
                raise
            finally:
                if session is None:
                    for c in components:
                        c.instance.close()
                else:
                    session.give_back(components, failure)
        results = self._results(stepper, k, True, _time.perf_counter() - started, None)
        watch.finished(results)
        return results

    def _start(self, components: list[Component], session: Optional["Session"], watch: Observers, n_max: int,
               started: float) -> Stepper:
        """Initialize the components, lay out the rows (a window, or the whole run) and tell the observers."""
        cfg = self.config
        self._initialize(components, cfg.start_time, session)
        interrupts.check()
        stepper = Stepper(components, self.connections, cfg.coupling, cfg.schedules, cfg.start_time,
                          cfg.step_size, self.stop_when)
        stepper.buffer.allocate((watch.window if watch.window is not None else n_max) + 1)
        self.startup_time = _time.perf_counter() - started
        columns = stepper.buffer.columns + stepper.buffer.disc_columns
        watch.started(RunInfo(tuple(dict.fromkeys(columns)), cfg.start_time, cfg.step_size, n_max, stepper.reader))
        return stepper

    def _hooks(self, stepper: Stepper, watch: Observers) -> Hooks:
        """What the loop calls for ``watch`` (nothing at all for no observers)."""
        rows = None
        if watch.recording:
            columns = stepper.buffer.columns + stepper.buffer.disc_columns
            keep = _unique_columns(columns)
            unique = [columns[i] for i in keep]

            def rows(first: int, _columns: list[str], data: np.ndarray) -> None:
                # an output feeding two components is in the rows twice: each column goes once
                watch.rows(first, unique, data[:, keep] if len(keep) < data.shape[1] else data)

        return Hooks(before=watch.before, after=watch.after, stepped=watch.stepped if watch.all else None,
                     every=int(round(1.0 / self.config.step_size)), rows=rows, interrupted=interrupts.pending)

    def _failed(self, caught: BaseException, stepper: Optional[Stepper], watch: Observers,
                started: float) -> SimulationError | RunInterrupted:
        """The error a failed run raises, carrying what was recorded; the observers see the end."""
        cfg = self.config
        k = stepper.steps_done if stepper is not None else 0
        err: SimulationError | RunInterrupted = (
            caught if isinstance(caught, SimulationError)
            else RunInterrupted(cfg.start_time + k * cfg.step_size, getattr(caught, "signum", signal.SIGINT)))
        # a refusal before the first step is the configuration's (a parameter out of range);
        # both kinds carry what was recorded (the CLI keeps it as results.partial.csv)
        partial = self._results(stepper, k, False, _time.perf_counter() - started, str(err))
        watch.finished(partial)
        return err.carrying(partial, during_startup=stepper is None)

    def _results(self, stepper: Optional[Stepper], k: int, complete: bool, wall: float,
                 error: Optional[str]) -> Results:
        cfg = self.config
        h, t0 = cfg.step_size, cfg.start_time
        rec = stepper.buffer if stepper is not None else None
        if rec is not None and rec.base == 0 and k < rec.real.shape[0]:
            columns, data = rec.data(k + 1)
        elif rec is not None:
            columns = rec.columns + rec.disc_columns
            data = np.zeros((0, len(columns)))
        else:
            columns, data = [], np.zeros((0, 0))
        keep = _unique_columns(columns)
        if len(keep) < len(columns):     # else the rows as they are: the metrics read them without a copy
            data = data[:, keep]
        return Results(time=t0 + h * np.arange(data.shape[0]), columns=[columns[i] for i in keep],
                       data=data, complete=complete, wall_time=wall, steps=k, error=error,
                       meta={"coupling": cfg.coupling, "step_size": h,
                             "components": {i.name: str(i.path) for i in self.infos},
                             # unpacking, loading and initializing the FMUs, before the first step
                             "startup_s": self.startup_time, **self.report()})

    def report(self) -> dict:
        """What the run records about its system: warnings, skipped presets, name mappings, stop rule."""
        return {"warnings": list(self.warnings), "presets_skipped": [dict(s) for s in self.skipped],
                "renames": {c: dict(m) for c, m in self.renames.items()}, "stop": self.stop_rule}

    def _initialize(self, components: list[Component], t0: float, session: Optional["Session"] = None) -> None:
        """Open and initialize every component in order, appending each to ``components`` (so
        that the caller frees whatever was opened, whatever fails).  With ``session`` the
        instances come from it, reset."""
        for info in self.infos:
            if session is None:
                inst = open_instance(info.path, info.name, info.model_description, t0)
            else:
                inst = session.take(info, t0)
            components.append(Component(info, inst))
        by_name = {c.name: c for c in components}
        for c in components:
            inst = c.instance
            inst.enter_initialization(t0)
            values = dict(self.parameters.get(c.name, {}))
            for src, out, dst, param in self.init_links:
                if dst == c.name and param not in values:
                    source = by_name[src]
                    values[param] = source.instance.read(source.info.variable(out), t0)
            for name, value in values.items():
                var = c.info.variable(name)
                inst.write(var, coerce(var, value, f"{c.name}.{name}"), t0)
            inst.exit_initialization(t0)


class Session:
    """FMU instances kept open from one run to the next: ``Master(config).run(session=s)``.

    A run takes each component's instance from the session: one that an earlier run gave back,
    with the same instance name and the same FMU (path and GUID), after ``fmi2Reset``; else a
    new one.  The run then initializes it exactly as a new instance (setup, initialization
    mode, its own parameters), so it makes the same calls with the same values: fmi2Reset puts
    an FMU back in the state fmi2Instantiate left it in.  An FMU that refuses the reset gets a
    new instance instead.

    After the run the instances go back to the session instead of being freed, unless the run
    may have left one unusable: an ``fmi2Fatal`` from it, or an exception that is neither a
    :class:`SimulationError` nor an interrupt recorded between two steps.  Such an instance is
    freed.  :meth:`close` (or the end of a ``with`` block) frees them all.

    An instance is lent to one run at a time (thread-safe); ``opened`` and ``reused`` count the
    instances instantiated and reset.
    """

    def __init__(self):
        self._idle: dict[tuple[str, str, str], list[FmuInstance]] = {}
        self._lock = threading.Lock()
        self.opened = 0
        self.reused = 0

    @staticmethod
    def _key(name: str, path, model_description) -> tuple[str, str, str]:
        return name, str(Path(path).resolve()), str(model_description.guid)

    def take(self, info: ComponentInfo, t: float) -> FmuInstance:
        """A reset instance of component ``info`` (a :class:`~orchestration.cosim.system.ComponentInfo`),
        or a new one; SimulationError naming it at time ``t`` if it cannot be instantiated."""
        key = self._key(info.name, info.path, info.model_description)
        with self._lock:
            idle = self._idle.get(key)
            inst = idle.pop() if idle else None
        if inst is not None:
            try:
                inst.reset(t)
            except SimulationError:
                inst.close()
            else:
                with self._lock:
                    self.reused += 1
                return inst
        inst = open_instance(info.path, info.name, info.model_description, t)
        with self._lock:
            self.opened += 1
        return inst

    def give_back(self, components: list[Component], failure: Optional[BaseException] = None) -> None:
        """The instances of a run that ended with ``failure`` (None: it completed)."""
        for c in components:
            inst = c.instance
            usable = (failure is None or isinstance(failure, Interrupted)
                      or (isinstance(failure, SimulationError)
                          and (failure.component != c.name or failure.status < FATAL)))
            if not usable:
                inst.close()
                continue
            with self._lock:
                self._idle.setdefault(self._key(inst.name, inst.path, inst.md), []).append(inst)

    def close(self) -> None:
        """Free every instance the session keeps."""
        with self._lock:
            kept = [inst for idle in self._idle.values() for inst in idle]
            self._idle.clear()
        for inst in kept:
            inst.close()

    def __enter__(self) -> "Session":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _unique_columns(columns: list[str]) -> list[int]:
    """The index of each column's first occurrence."""
    seen, keep = set(), []
    for i, c in enumerate(columns):
        if c not in seen:
            seen.add(c)
            keep.append(i)
    return keep


