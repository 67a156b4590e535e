"""Load one FMU through fmpy's low-level API, capture its log, report statuses.

Used by the FMU-level tests of every package: set by name, step, read by name, and
call a function expecting a failure without losing the test process.
"""
from __future__ import annotations

import shutil
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
from fmpy import calloc, free

OK, WARNING, DISCARD, ERROR, FATAL = range(5)


class FmuInstance:
    """One instance of a co-simulation FMU, addressed by variable name."""

    def __init__(self, path, instance_name="instance", unzip_dir=None):
        self.path = Path(path)
        self.md = read_model_description(str(path))
        self.variables = {v.name: v for v in self.md.modelVariables}
        self.unzip_dir = unzip_dir or extract(str(path))
        self._own_dir = unzip_dir is None
        self.messages: list[tuple[int, str]] = []

        def logger(_env, _name, status, _category, message):
            self.messages.append((status, message.decode("utf-8", "replace")))

        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = fmi2CallbackLoggerTYPE(logger)
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzip_dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier,
                             instanceName=instance_name)
        self.fmu.instantiate(callbacks=self._callbacks, loggingOn=True)

    # -- access by name -------------------------------------------------------------
    def vr(self, name: str) -> int:
        return self.variables[name].valueReference

    def set(self, **values):
        for name, value in values.items():
            kind = self.variables[name].type
            if kind == "Real":
                self.fmu.setReal([self.vr(name)], [float(value)])
            elif kind == "Integer":
                self.fmu.setInteger([self.vr(name)], [int(value)])
            else:
                self.fmu.setBoolean([self.vr(name)], [bool(value)])

    def get(self, name: str):
        kind = self.variables[name].type
        getter = {"Real": self.fmu.getReal, "Integer": self.fmu.getInteger, "Boolean": self.fmu.getBoolean}[kind]
        return getter([self.vr(name)])[0]

    def get_many(self, names):
        return self.fmu.getReal([self.vr(n) for n in names])

    # -- life cycle -------------------------------------------------------------------
    def initialize(self, start_time=0.0, **params):
        self.fmu.setupExperiment(startTime=start_time)
        self.fmu.enterInitializationMode()
        self.set(**params)
        self.fmu.exitInitializationMode()

    def status_of(self, function: str, *args) -> int:
        """Call a method of the fmpy FMU object and return its FMI status (no raise)."""
        try:
            result = getattr(self.fmu, function)(*args)
        except FMICallException as err:
            return err.status
        return OK if result is None or isinstance(result, (list, bytes)) else int(result)

    def errors(self) -> list[str]:
        return [m for s, m in self.messages if s >= ERROR]

    def close(self):
        try:
            self.fmu.terminate()
        except FMICallException:
            pass
        self.fmu.freeInstance()
        if self._own_dir:
            shutil.rmtree(self.unzip_dir, ignore_errors=True)
