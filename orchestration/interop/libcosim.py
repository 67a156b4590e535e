"""libcosim (Open Simulation Platform) as an alternative master, through ``libcosimpy``.

:class:`LibcosimMaster` is an :class:`~orchestration.cosim.engine.Engine`, as our
:class:`~orchestration.cosim.master.Master` is: ``LibcosimMaster(config).run(observers)`` returns
:class:`~orchestration.cosim.results.Results` with the same columns, rows and meta data, so
metrics, output files and figures work unchanged.  libcosim cannot hand its rows over as it
steps: the recording observers get them all at the end of the run.

The system is handed to libcosim as a file, the way any other user of libcosim would load
it: an SSP archive written by :func:`orchestration.interop.ssp.export_ssp` (default) or an
``OspSystemStructure.xml`` written by :func:`orchestration.interop.osp.export_osp`.  libcosim's
fixed-step algorithm steps every component on the outputs of the previous step (Jacobi),
whatever ``config.coupling`` says; the results say ``coupling = "jacobi"``.

Recording
    Real and Integer outputs go to libcosim's time-series observer, Boolean outputs (which
    that observer refuses) to its file observer, restricted to them by a LogConfig.  Both
    record step 0, the state after initialization, so row 0 is libcosim's own, and row k+1
    the outputs after the step [t_k, t_k+1], exactly as our master records.

Initialization
    libcosim runs ``N`` iterations in initialization mode that pass every output to the
    inputs it feeds, then exits initialization mode and passes them once more.  So at the
    first step every component reads the others' outputs *after* initialization, as in our
    master; no row shift is needed.  Row 0 differs where a component computes an output at
    initialization from its inputs: our master sets no input before initialization ends,
    libcosim sets the others' initialization-mode outputs (the controller's observer
    estimates start from them).  Components must give valid outputs in initialization mode,
    since libcosim feeds them on, and an input refused there aborts libcosim's whole process
    (the exception escapes its thread pool).  So the same sequence runs first with our own
    instances, and a refusal is a :class:`~orchestration.cosim.errors.SimulationError` instead.

Schedules (inputs no component feeds) are applied with libcosim's override manipulator,
queued before the step that starts at each change, which is when our master sets them.
"""
from __future__ import annotations

import csv
import ctypes
import shutil
import tempfile
import time as _time
from pathlib import Path
from typing import Any, Optional, Sequence

import numpy as np

from orchestration.cosim.config import SystemConfig, coerce
from orchestration.cosim.errors import ConfigError, RunInterrupted, SimulationError
from orchestration.cosim.fmu import open_instance
from orchestration.cosim.master import Master
from orchestration.cosim.observers import Observer, Observers, RunInfo
from orchestration.cosim.results import Results
from orchestration.interop.compat_libcosimpy import file_observer_from_config
from orchestration.interop.osp import export_osp
from orchestration.interop.ssp import export_ssp, resolved_parameters

NANOSECONDS = 1_000_000_000
SOURCES = ("ssp", "osp")


def _import_libcosim():
    try:
        import libcosimpy  # noqa: F401
        from libcosimpy import CosimLogging  # optional: the libcosim extra
    except ImportError as err:  # pragma: no cover - a dependency of the project
        raise ConfigError(f"the libcosim engine needs libcosimpy (pip install libcosimpy): {err}") from None
    # libcosim's default log level prints every step's bookkeeping
    CosimLogging.log_output_level(CosimLogging.CosimLogLevel.WARNING)


def _nanoseconds(seconds: float, what: str) -> int:
    """``seconds`` as whole nanoseconds (libcosim's clock), or a ConfigError."""
    ns = int(round(seconds * NANOSECONDS))
    if abs(ns / NANOSECONDS - seconds) > 1e-15 * max(1.0, abs(seconds)):
        raise ConfigError(f"{what} {seconds!r} s is not a whole number of nanoseconds (libcosim's time unit)")
    return ns


class _Samples:
    """Direct access to libcosim's time-series sample buffers.

    libcosimpy's wrapper drops every sample of step 0 (it trims by counting zero step
    numbers), so the C functions are called here with numpy buffers.
    """

    def __init__(self):
        from libcosimpy._internal import libcosimc  # optional: the libcosim extra

        lib = libcosimc()
        self._real = lib.cosim_observer_slave_get_real_samples
        self._int = lib.cosim_observer_slave_get_integer_samples
        for f in (self._real, self._int):
            f.restype = ctypes.c_int64
            f.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_uint32, ctypes.c_int64, ctypes.c_size_t,
                          ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]

    def read(self, observer, slave: int, vr: int, kind: str, rows: int) -> np.ndarray:
        values = np.zeros(rows, dtype=np.float64 if kind == "Real" else np.int32)
        steps = np.zeros(rows, dtype=np.int64)
        times = np.zeros(rows, dtype=np.int64)
        f = self._real if kind == "Real" else self._int
        got = f(ctypes.cast(observer.ptr(), ctypes.c_void_p), slave, vr, 0, rows,
                values.ctypes.data, steps.ctypes.data, times.ctypes.data)
        if got != rows or np.any(steps != np.arange(rows)):
            raise RuntimeError(f"libcosim returned {got} of {rows} samples of slave {slave}, vr {vr}")
        return values.astype(float)


class LibcosimMaster:
    """Run a :class:`SystemConfig` in libcosim: an :class:`~orchestration.cosim.engine.Engine`.

    Parameters
    ----------
    config : SystemConfig
        The system.  Its initial-state links are resolved once with our master (as the SSP
        and OSP exports do), its stop time is ``config.stop_time`` or the planner's
        estimate (:func:`orchestration.interop.ssp.resolved_parameters`); libcosim runs exactly that
        many steps (it has no "stop when finished").
    source : {"ssp", "osp"}
        The file libcosim loads the system from: an SSP archive or an OspSystemStructure.xml.

    Raises
    ------
    ConfigError
        The system is invalid (checked by our master's start-up validation) or libcosim
        cannot load it.
    """

    def __init__(self, config: SystemConfig, source: str = "ssp"):
        if source not in SOURCES:
            raise ConfigError(f"unknown libcosim source {source!r}; choose one of {', '.join(SOURCES)}")
        _import_libcosim()
        if not config.step_size > 0:
            raise ConfigError(f"step size must be positive, got {config.step_size}")
        self.config = config
        self.source = source
        # our master's start-up validation: unfed inputs, units, contract, parameters, schedules
        self._master = Master(config)
        self.connections = self._master.connections
        self.step_ns = _nanoseconds(config.step_size, "step size")
        _nanoseconds(config.start_time, "start time")

    def report(self) -> dict:
        """What the run records about its system (see :meth:`orchestration.cosim.master.Master.report`)."""
        return self._master.report()

    # -- the system as a file -------------------------------------------------------------
    def _write_system(self, folder: Path) -> tuple[Path, dict, float]:
        """Write the system libcosim loads; returns (path, resolved parameters, stop time)."""
        cfg = self.config
        params, stop = resolved_parameters(cfg, self._master)
        if self.source == "ssp":
            return export_ssp(cfg, folder / "system.ssp", resolved=(params, stop)), params, stop
        return export_osp(cfg, folder / "OspSystemStructure.xml", resolved=(params, stop)), params, stop

    def _preflight(self, params: dict):
        """Initialize the system the way libcosim will, with our own instances, and free them.

        libcosim passes outputs to inputs while its components are in initialization mode; an
        input refused there escapes libcosim's thread pool and aborts the whole process.  So
        the same sequence runs here first (parameters, enter initialization mode, as many
        output-to-input passes as there are components, exit initialization mode), and a
        refusal becomes a :class:`SimulationError` naming the component and the variable.
        """
        t0 = self.config.start_time
        instances = {}
        try:
            for info in self._master.infos:
                inst = instances[info.name] = open_instance(info.path, info.name, info.model_description, t0)
                for name, value in params.get(info.name, {}).items():
                    var = info.variable(name)
                    inst.write(var, coerce(var, value, f"{info.name}.{name}"), t0)
                inst.call("fmi2SetupExperiment", t0, 0, 0.0, t0, 0, 0.0)
                inst.call("fmi2EnterInitializationMode", t0)
            infos = {info.name: info for info in self._master.infos}
            links = [(instances[c.source.component], infos[c.source.component].variable(c.source.key),
                      instances[c.target.component], infos[c.target.component].variable(c.target.key))
                     for c in self.connections]
            try:
                for _ in range(len(instances)):
                    values = [src.read(out, t0) for src, out, _, _ in links]
                    for (_, _, dst, inp), value in zip(links, values):
                        dst.write(inp, value, t0)
                for inst in instances.values():
                    inst.call("fmi2ExitInitializationMode", t0)
            except SimulationError as err:
                raise SimulationError(err.component, err.time, f"{err.function} in initialization mode", err.status,
                                      f"{err.log} (libcosim passes outputs on in initialization mode; an FMU "
                                      "must give valid outputs there)") from None
        finally:
            for inst in instances.values():
                inst.close()

    def _execution(self, path: Path):
        from libcosimpy._internal import get_last_error_message  # optional: the libcosim extra
        from libcosimpy.CosimExecution import CosimExecution  # optional: the libcosim extra

        try:
            if self.source == "ssp":
                return CosimExecution.from_ssp_file(str(path))
            return CosimExecution.from_osp_config_file(str(path))
        except AssertionError:
            # libcosimpy reports a failed load with an assert; libcosim keeps the reason
            message = " ".join(get_last_error_message().split())
            raise ConfigError(f"libcosim cannot load {path.name}: {message or 'no reason given'}") from None

    # -- run --------------------------------------------------------------------------------
    def columns(self) -> list[str]:
        """The columns a run records, known before it runs (our master's, the same outputs)."""
        return self._master.columns()

    def run(self, observers: Sequence[Observer] = ()) -> Results:
        """Run to the stop time; returns :class:`Results` like our master's.

        libcosim cannot hand rows over as it steps: the recording ``observers`` get every row at
        the end of the run (then the Results hold none), the others hear of its progress about
        once per simulated second.  libcosim's steps cannot be paced: an observer with
        ``per_step`` is a ConfigError.

        Raises
        ------
        SimulationError
            A component failed during a step; ``err.results`` holds the rows up to the last
            complete step (marked incomplete).
        RunInterrupted
            Ctrl-C; ``err.results`` holds the partial results.
        """
        watch = Observers(observers)
        if watch.before is not None or watch.after is not None:
            raise ConfigError("the libcosim engine cannot call an observer around every step (pacing)")
        started = _time.perf_counter()
        folder = Path(tempfile.mkdtemp(prefix="crane_libcosim_"))
        try:
            return self._run(folder, watch, started)
        except (SimulationError, RunInterrupted) as err:
            if err.results is not None:
                raise
            # it failed before libcosim stepped (the preflight): nothing was recorded
            partial = self._results([], np.zeros((0, 0)), 0, str(err), started)
            watch.finished(partial)
            raise err.carrying(partial) from None
        finally:
            shutil.rmtree(folder, ignore_errors=True)

    def _run(self, folder: Path, watch: Observers, started: float) -> Results:
        from libcosimpy.CosimManipulator import CosimManipulator  # optional: the libcosim extra

        cfg = self.config
        h, t0 = cfg.step_size, cfg.start_time
        path, params, stop = self._write_system(folder)
        n = int(round((stop - t0) / h))
        if n < 1:
            raise ConfigError(f"stop time {stop} must be at least one step after the start {t0}")
        self._preflight(params)
        execution = self._execution(path)
        try:
            index, outputs = self._outputs(execution, path)
            series = self._series(execution, index, outputs)
            log_dir = folder / "booleans"
            booleans = self._boolean_observer(outputs, folder, log_dir)
            if booleans is not None:
                execution.add_observer(booleans)
            changes = self._schedule_changes(execution, index, n)
            manipulator = CosimManipulator.create_override() if changes else None
            if manipulator is not None:
                execution.add_manipulator(manipulator)
            names = [f"{comp}.{name}" for kind in ("Real", "Integer", "Boolean")
                     for comp, outs in outputs.items() for name, k, _ in outs if k == kind]
            watch.started(RunInfo(tuple(names), t0, h, n))
            done, error = self._loop(execution, manipulator, changes, n, watch)
            columns, data = self._read_series(series, outputs, index, done + 1)
        finally:
            # freeing the execution frees the FMU instances (the error path first); freeing the
            # file observer closes its CSV
            execution = booleans = series = manipulator = None
        bool_columns, bool_data = _read_booleans(outputs, log_dir, done + 1)
        columns, data = columns + bool_columns, np.column_stack([data] + bool_data)
        if watch.recording:            # the rows it could not stream, at the end
            watch.rows(0, columns, data)
            data = np.zeros((0, len(columns)))
        results = self._results(columns, data, done, None if error is None else str(error), started)
        watch.finished(results)
        if error is not None:
            raise error.carrying(results)
        return results

    def _results(self, columns: list[str], data: np.ndarray, steps: int, error: Optional[str],
                 started: float) -> Results:
        cfg = self.config
        # like our master's: everything from loading to the recorded results
        return Results(time=cfg.start_time + cfg.step_size * np.arange(data.shape[0]), columns=columns, data=data,
                       complete=error is None, wall_time=_time.perf_counter() - started, steps=steps, error=error,
                       meta={"coupling": "jacobi", "step_size": cfg.step_size, "engine": "libcosim",
                             "source": self.source,
                             "components": {name: str(p) for name, p in cfg.components.items()}})

    def _outputs(self, execution: Any, path: Path) -> tuple[dict[str, int], dict[str, list[tuple[str, str, int]]]]:
        """{component: slave index} and {component: [(system name, type, value reference)]} of
        every output libcosim loaded, Real first, then Integer and Boolean (our master's order)."""
        from libcosimpy.CosimEnums import CosimVariableCausality, CosimVariableType  # optional: the libcosim extra

        cfg = self.config
        index = {info.name.decode(): info.index for info in execution.slave_infos()}
        missing = [c for c in cfg.components if c not in index]
        if missing:
            raise ConfigError(f"libcosim did not load component(s) {', '.join(missing)} from {path.name}")
        kinds = {CosimVariableType.REAL.value: "Real", CosimVariableType.INTEGER.value: "Integer",
                 CosimVariableType.BOOLEAN.value: "Boolean"}
        outputs: dict[str, list[tuple[str, str, int]]] = {}
        for comp in cfg.components:
            # recorded under their system names (renames applied), as in our master
            keys = self._master.renames.get(comp, {})
            outputs[comp] = [(keys.get(v.name.decode(), v.name.decode()), kinds[v.type], v.reference)
                             for v in execution.slave_variables(index[comp])
                             if v.causality == CosimVariableCausality.OUTPUT.value and v.type in kinds]
        return index, outputs

    @staticmethod
    def _series(execution: Any, index: dict[str, int], outputs: dict[str, list[tuple[str, str, int]]]) -> Any:
        """libcosim's time-series observer of the Real and Integer outputs (it refuses Booleans)."""
        from libcosimpy.CosimEnums import CosimVariableType  # optional: the libcosim extra
        from libcosimpy.CosimObserver import CosimObserver  # optional: the libcosim extra

        series = CosimObserver.create_time_series()
        execution.add_observer(series)
        for comp, outs in outputs.items():
            for name, kind, vr in outs:
                if kind != "Boolean":
                    typ = CosimVariableType.REAL if kind == "Real" else CosimVariableType.INTEGER
                    if not series.start_time_series(index[comp], vr, typ):
                        raise ConfigError(f"libcosim cannot observe {comp}.{name}")
        return series

    def _boolean_observer(self, outputs, folder: Path, log_dir: Path):
        """A file observer of the Boolean outputs only (the time-series observer refuses them)."""
        wanted = {comp: [name for name, kind, _ in outs if kind == "Boolean"] for comp, outs in outputs.items()}
        wanted = {comp: names for comp, names in wanted.items() if names}
        if not wanted:
            return None
        ns = "http://opensimulationplatform.com/LogConfig"
        lines = ['<?xml version="1.0" encoding="UTF-8"?>', '<configuration timestampedFilenames="false"/>',
                 f'<simulators xmlns="{ns}">']
        for comp, names in wanted.items():
            lines.append(f'  <simulator name="{comp}">')
            lines += [f'    <variable name="{name}"/>' for name in names]
            lines.append("  </simulator>")
        lines.append("</simulators>")
        config = folder / "LogConfig.xml"
        config.write_text("\n".join(lines) + "\n")
        observer = file_observer_from_config(log_dir, config)
        if observer is None:
            raise ConfigError("libcosim cannot create its file observer for the Boolean outputs")
        return observer

    def _schedule_changes(self, execution, index, n) -> dict[int, list[tuple[int, int, float]]]:
        """{step k: [(slave, vr, value)]}: the schedule values to set before the step from t_k."""
        cfg = self.config
        if not cfg.schedules:
            return {}
        from libcosimpy.CosimEnums import CosimVariableType  # optional: the libcosim extra

        t = cfg.start_time + cfg.step_size * np.arange(n)
        changes: dict[int, list[tuple[int, int, float]]] = {}
        for s in cfg.schedules:
            comp, _, name = s.target.partition(".")
            refs = {v.name.decode(): v.reference for v in execution.slave_variables(index[comp])
                    if v.type == CosimVariableType.REAL.value}
            values = s.sample(t)
            previous = np.nan
            for k in np.flatnonzero(~np.isnan(values)):
                # NaN before the first time: the input keeps its start value, as in our master
                if values[k] != previous:
                    own = {i.name: i for i in self._master.infos}[comp].variable(name).name
                    changes.setdefault(int(k), []).append((index[comp], refs[own], float(values[k])))
                    previous = values[k]
        return changes

    def _loop(self, execution: Any, manipulator: Any, changes: dict[int, list[tuple[int, int, float]]], n: int,
              watch: Observers) -> tuple[int, Optional[SimulationError | RunInterrupted]]:
        """Step n times; returns (steps done, SimulationError or RunInterrupted or None)."""
        cfg = self.config
        h, t0 = cfg.step_size, cfg.start_time
        chunk = max(1, int(round(1.0 / h)))     # report progress about once per simulated second
        stops = sorted(set(range(0, n, chunk)) | set(changes) | {n})
        k = 0
        try:
            for target in stops[1:]:
                for slave, vr, value in changes.get(k, ()):
                    manipulator.slave_real_values(slave, [vr], [value])
                if not execution.step(target - k):
                    return self._steps_done(execution), self._failure(execution)
                k = target
                if watch.all:
                    watch.stepped(k, t0 + k * h)
        except KeyboardInterrupt:
            done = self._steps_done(execution)
            return done, RunInterrupted(t0 + done * h)
        return k, None

    def _steps_done(self, execution) -> int:
        return int(round((execution.status().current_time - _nanoseconds(self.config.start_time, "start time"))
                         / self.step_ns))

    def _failure(self, execution) -> SimulationError:
        """The SimulationError of a failed step, from libcosim's last error message."""
        from libcosimpy._internal import get_last_error_message  # optional: the libcosim extra

        message = " ".join(get_last_error_message().split())
        t = self.config.start_time + self._steps_done(execution) * self.config.step_size
        # libcosim prefixes the failing simulator's name: "...: plant: Model error: <log message>"
        component, detail = "libcosim", message
        for name in self.config.components:
            marker = f"{name}: "
            at = message.find(marker)
            if at >= 0 and (component == "libcosim" or at < message.find(f"{component}: ")):
                component, detail = name, message[at + len(marker):]
        for prefix in ("Model error: ", "Step not complete"):
            if detail.startswith(prefix) and len(detail) > len(prefix):
                detail = detail[len(prefix):]
        return SimulationError(component, t, "fmi2DoStep", 3, detail or "libcosim gave no reason")

    def _read_series(self, series, outputs, index, rows: int):
        """(columns, data) of the Real and Integer outputs, steps 0..rows-1."""
        samples = _Samples()
        real_cols, real_data, int_cols, int_data = [], [], [], []
        for comp, outs in outputs.items():
            for name, kind, vr in outs:
                if kind == "Real":
                    real_cols.append(f"{comp}.{name}")
                    real_data.append(samples.read(series, index[comp], vr, kind, rows))
            for name, kind, vr in outs:
                if kind == "Integer":
                    int_cols.append(f"{comp}.{name}")
                    int_data.append(samples.read(series, index[comp], vr, kind, rows))
        columns = real_cols + int_cols
        data = np.column_stack(real_data + int_data) if columns else np.zeros((rows, 0))
        return columns, data


def _read_booleans(outputs, log_dir: Path, rows: int) -> tuple[list[str], list[np.ndarray]]:
    """Columns and values of the Boolean outputs, from the file observer's CSVs."""
    columns, data = [], []
    for comp, outs in outputs.items():
        names = [name for name, kind, _ in outs if kind == "Boolean"]
        if names:
            table = _read_boolean_log(log_dir / f"{comp}.csv", rows)
            columns += [f"{comp}.{name}" for name in names]
            data += [table[name] for name in names]
    return columns, data


def _read_boolean_log(path: Path, rows: int) -> dict[str, np.ndarray]:
    """{variable: values of steps 0..rows-1} from a libcosim file-observer CSV."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        table = [r for r in reader if r]
    steps = [int(r[1]) for r in table[:rows]]
    if steps != list(range(rows)):
        raise RuntimeError(f"libcosim's log {path.name} holds steps {steps[:3]}... not 0..{rows - 1}")
    return {name: np.array([float(r[j] in ("1", "true")) for r in table[:rows]])
            for j, name in enumerate(header) if j >= 2}
