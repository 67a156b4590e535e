"""One loaded co-simulation FMU: its binary, its log, and typed access to its variables.

The public wrapper every part of the project uses to hold an FMU instance: the master and
its stepper, the libcosim engine's initialization preflight, the FMU tests and the
benchmarks.  It is a thin layer over fmpy's ``FMU2Slave`` (the ctypes functions of the
binary), as FMPy's own simulate functions are, or over ``FMU3Slave`` for an FMI 3.0
co-simulation FMU: the same methods then make the FMI 3.0 calls
(:mod:`orchestration.cosim.fmi3`).

Two ways in:

* by name, raising fmpy's exception on a failing call (``set(m=1.2)``, ``get("x")``,
  ``initialize(start_time, **params)``, ``status_of("doStep", t, h)``): what tests want;
* by ScalarVariable, raising :class:`SimulationError` that names the component, the time and
  the FMU's own log message (``write(var, value, t)``, ``read(var, t)``, ``call(name, t, ...)``):
  what a master wants.
"""
from __future__ import annotations

import ctypes
import shutil
from pathlib import Path
from typing import Any, Iterable

from fmpy import calloc, free, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.fmi3 import FMU3Slave

from orchestration.cosim.archive import safe_extract
from orchestration.cosim.errors import SimulationError
from orchestration.cosim.fmi3 import C_TYPES3, GETTERS, SETTERS, LoopFunctions, is_fmi3, loop_functions, normalized

#: FMI 2.0 status codes
OK, WARNING, DISCARD, ERROR, FATAL = range(5)
_C_TYPES: dict[str, Any] = {"Real": ctypes.c_double, "Integer": ctypes.c_int, "Boolean": ctypes.c_int, "Enumeration": ctypes.c_int}


class FmuInstance:
    """One instance of a co-simulation FMU.

    Parameters
    ----------
    path : str or Path
        The ``.fmu`` file; it is unpacked (refusing unsafe archive entries) into a temporary
        folder that :meth:`close` removes.
    name : str
        Instance name, also the component name in messages.
    model_description : optional
        fmpy's ModelDescription of ``path``, if the caller has read it already.
    instantiate : bool
        Call fmi2Instantiate now (fmpy's exception if it fails).
    """

    def __init__(self, path, name: str = "instance", model_description=None, instantiate: bool = True):
        self.path = Path(path)
        self.name = name
        self.md = normalized(model_description if model_description is not None
                             else read_model_description(str(path)))
        #: an FMI 3.0 FMU (else FMI 2.0)
        self.fmi3 = is_fmi3(self.md)
        self.variables = {v.name: v for v in self.md.modelVariables}
        self.messages: list[tuple[int, str]] = []
        self.unzip_dir = safe_extract(self.path)

        def logger(_env, _instance, status, _category, message):
            self.messages.append((status, message.decode("utf-8", "replace")))

        def logger3(_env, status, _category, message):
            self.messages.append((status, message.decode("utf-8", "replace")))

        self._logger3 = logger3
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = fmi2CallbackLoggerTYPE(logger)
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        slave = FMU3Slave if self.fmi3 else FMU2Slave
        self.fmu = slave(guid=self.md.guid, unzipDirectory=str(self.unzip_dir),
                         modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.instantiated = False
        if instantiate:
            self.instantiate()

    # -- the binary ---------------------------------------------------------------------------
    def instantiate(self) -> None:
        """fmi2Instantiate (fmi3InstantiateCoSimulation) with logging on (fmpy's exception if the FMU refuses)."""
        if self.fmi3:
            self.fmu.instantiate(loggingOn=True, logMessage=self._logger3)
        else:
            self.fmu.instantiate(callbacks=self._callbacks, loggingOn=True)
        self.instantiated = True

    @property
    def component(self) -> Any:
        """The fmi2Component handle of the instance."""
        return self.fmu.component

    @property
    def dll(self) -> Any:
        """The loaded shared library (for callers that declare their own ctypes prototypes)."""
        return self.fmu.dll

    def function(self, name: str) -> Any:
        """The ctypes function ``name`` ("fmi2DoStep", ...) of the FMU's binary.

        fmpy keeps these in ``FMU2Slave._functions`` and has no public accessor; this is the
        one place the project reads it.  Calling the ctypes function directly returns the raw
        status instead of raising, which a master needs to name the failing component.
        """
        return self.fmu._functions[name]

    # -- the log ------------------------------------------------------------------------------
    def last_message(self) -> str:
        """First line of the last message logged with status error or worse."""
        for status, msg in reversed(self.messages):
            if status >= DISCARD:
                return msg.strip().splitlines()[0] if msg.strip() else msg
        return "no message logged"

    def errors(self) -> list[str]:
        """Every message logged with status error or worse."""
        return [m for s, m in self.messages if s >= ERROR]

    # -- a master's access: SimulationError naming component, time and message -----------------
    def check(self, status: int, function: str, t: float) -> None:
        """Raise SimulationError if ``status`` is worse than warning."""
        if status > WARNING:
            raise SimulationError(self.name, t, function, status, self.last_message())

    def call(self, function: str, t: float, *args: Any) -> None:
        """Call an FMI function on this instance (component handle first), status-checked."""
        self.check(self.function(function)(self.component, *args), function, t)

    def write(self, var: Any, value: float | int | bool, t: float) -> None:
        """Set one variable (an fmpy ScalarVariable) to an already typed value."""
        vr = (ctypes.c_uint * 1)(var.valueReference)
        if self.fmi3:
            name = SETTERS[var.type]
            buf3 = (C_TYPES3[var.type] * 1)(value)
            self.check(self.function(name)(self.component, vr, 1, buf3, 1), f"{name}({var.name})", t)
            return
        kind = "Integer" if var.type == "Enumeration" else var.type
        buf = (_C_TYPES[var.type] * 1)(int(value) if kind in ("Integer", "Boolean") else value)
        self.check(self.function(f"fmi2Set{kind}")(self.component, vr, 1, buf), f"fmi2Set{kind}({var.name})", t)

    def read(self, var: Any, t: float) -> float | int | bool:
        """The value of one variable (an fmpy ScalarVariable)."""
        vr = (ctypes.c_uint * 1)(var.valueReference)
        if self.fmi3:
            name = GETTERS[var.type]
            buf3 = (C_TYPES3[var.type] * 1)()
            self.check(self.function(name)(self.component, vr, 1, buf3, 1), f"{name}({var.name})", t)
            return buf3[0]
        kind = "Integer" if var.type == "Enumeration" else var.type
        buf = (_C_TYPES[var.type] * 1)()
        self.check(self.function(f"fmi2Get{kind}")(self.component, vr, 1, buf), f"fmi2Get{kind}({var.name})", t)
        return bool(buf[0]) if kind == "Boolean" else buf[0]

    # -- a test's access: by name, fmpy's exception on failure ---------------------------------
    def vr(self, name: str) -> int:
        return self.variables[name].valueReference

    def set(self, **values: float | int | bool) -> None:
        """Set variables by name (fmpy's exception if the FMU refuses)."""
        for name, value in values.items():
            kind = self.variables[name].type
            if self.fmi3:
                setter = {"Real": self.fmu.setFloat64, "Integer": self.fmu.setInt32, "Boolean": self.fmu.setBoolean}
                setter[kind]([self.vr(name)], [value])
            elif kind == "Real":
                self.fmu.setReal([self.vr(name)], [float(value)])
            elif kind in ("Integer", "Enumeration"):
                self.fmu.setInteger([self.vr(name)], [int(value)])
            else:
                self.fmu.setBoolean([self.vr(name)], [bool(value)])

    def get(self, name: str) -> float | int | bool:
        """The value of a variable by name."""
        kind = self.variables[name].type
        if self.fmi3:
            return {"Real": self.fmu.getFloat64, "Integer": self.fmu.getInt32,
                    "Boolean": self.fmu.getBoolean}[kind]([self.vr(name)])[0]
        getter = {"Real": self.fmu.getReal, "Integer": self.fmu.getInteger, "Enumeration": self.fmu.getInteger,
                  "Boolean": self.fmu.getBoolean}[kind]
        return getter([self.vr(name)])[0]

    def get_many(self, names: Iterable[str]) -> list[float]:
        """The values of several Real variables by name."""
        get = self.fmu.getFloat64 if self.fmi3 else self.fmu.getReal
        return get([self.vr(n) for n in names])

    def initialize(self, start_time: float = 0.0, **params: float | int | bool) -> None:
        """Set up the experiment, set ``params`` in initialization mode, and leave it."""
        if self.fmi3:
            self.fmu.enterInitializationMode(startTime=start_time)
        else:
            self.fmu.setupExperiment(startTime=start_time)
            self.fmu.enterInitializationMode()
        self.set(**params)
        self.fmu.exitInitializationMode()

    # -- a master's life cycle: SimulationError naming component, time and message -------------
    def enter_initialization(self, t0: float) -> None:
        """Set up an experiment starting at ``t0`` (no stop time, no tolerance) and enter initialization mode."""
        if self.fmi3:
            self.call("fmi3EnterInitializationMode", t0, 0, 0.0, t0, 0, 0.0)
        else:
            self.call("fmi2SetupExperiment", t0, 0, 0.0, t0, 0, 0.0)
            self.call("fmi2EnterInitializationMode", t0)

    def exit_initialization(self, t0: float) -> None:
        """Leave initialization mode (into step mode, for FMI 3.0)."""
        self.call("fmi3ExitInitializationMode" if self.fmi3 else "fmi2ExitInitializationMode", t0)

    def loop_functions(self) -> LoopFunctions:
        """(set Real, get Real, get Integer, get Boolean, doStep) for the step loop, of the FMI 2.0 shape
        (:func:`orchestration.cosim.fmi3.loop_functions`)."""
        return loop_functions(self.dll, self.fmi3, self._terminated)

    def _terminated(self, t: float) -> None:
        self.messages.append((ERROR, f"t = {t:.6g} s: fmi3DoStep asked to terminate the simulation"))

    def status_of(self, function: str, *args: Any) -> int:
        """Call a method of the fmpy FMU object and return its FMI status (no raise)."""
        try:
            result = getattr(self.fmu, function)(*args)
        except FMICallException as err:
            return err.status
        # (fmpy returns the values of a get, and FMI 3.0 doStep's outputs, on success)
        return OK if result is None or isinstance(result, (list, tuple, bytes)) else int(result)

    # -- reuse -----------------------------------------------------------------------------------
    def reset(self, t: float = 0.0) -> None:
        """fmi2Reset: back to the state fmi2Instantiate left it in, every variable at its start
        value, with the binary still loaded and the files still unpacked (what a run on kept
        instances needs, see :class:`orchestration.cosim.master.Session`).

        The log is cleared first, so that every message in it belongs to the next run.
        :class:`SimulationError` at time ``t`` if the FMU refuses.
        """
        self.messages.clear()
        self.call("fmi3Reset" if self.fmi3 else "fmi2Reset", t)

    # -- the end ---------------------------------------------------------------------------------
    def close(self) -> None:
        """Terminate and free the instance (if instantiated), unload it, remove its files."""
        try:
            if self.instantiated:
                try:
                    version = "fmi3" if self.fmi3 else "fmi2"
                    self.function(f"{version}Terminate")(self.component)
                    self.function(f"{version}FreeInstance")(self.component)
                finally:
                    self.instantiated = False
                    self.fmu.freeLibrary()
        finally:
            shutil.rmtree(self.unzip_dir, ignore_errors=True)


def open_instance(path: str | Path, name: str, model_description: Any = None, t: float = 0.0) -> FmuInstance:
    """An instantiated FmuInstance, or SimulationError naming it at time ``t`` (its log says why)."""
    inst = FmuInstance(path, name, model_description, instantiate=False)
    try:
        inst.instantiate()
    except Exception:
        message = inst.last_message()
        inst.close()
        raise SimulationError(name, t, "fmi2Instantiate", FATAL, message) from None
    return inst


__all__ = ["FmuInstance", "SimulationError", "open_instance", "OK", "WARNING", "DISCARD", "ERROR", "FATAL"]

