"""The fuzz driver: run one drawn case on an FMU instance and check every FMI call it makes.

What is checked, call by call (``Checker.call``):

* the call returns a status, and that status is fmi2OK or fmi2Error: never fmi2Fatal (pythonfmu
  has then released the Python instance, and the next call on it crashes the host) and never
  fmi2Warning/fmi2Discard (none of our refusals is meant to be one);
* fmi2Error comes with at least one message logged with status >= fmi2Error during that call,
  and no message says "internal error" (an exception the model did not anticipate: the
  message would name a Python exception instead of the offending value);
* fmi2OK comes with no error message (otherwise the status shim lost a refusal).

And per case (``run_case``):

* a parameter set is refused exactly when the variable table says the value is invalid (or
  initialization has ended); a refusal names the variable and leaves the old value in place;
* an input set is never refused, whatever the value and the state: the value is stored;
* a non-finite start time is refused;
* a refused initialization names a variable (or the controller's axis and matrix), and every
  doStep after it is refused;
* a doStep of an initialized instance that is not in error, while some input holds a value the
  table calls invalid, is refused naming such an input; it changes nothing and leaves the
  instance usable, at the same communication point;
* any other doStep with a step size that is not a positive finite number is refused ("step
  size must be > 0"); it changes nothing and leaves the instance usable, at the same
  communication point;
* any other doStep at a non-finite time is refused; a refused doStep says when ("t = ");
* after initialization and after every doStep the Real outputs are finite;
* an instance in error (any other refused doStep) stays in error until it is reset.
"""
from __future__ import annotations

import math
import re
from typing import Optional

from orchestration.cosim.fmu import DISCARD, ERROR, FATAL, OK, WARNING

LABEL = {OK: "ok", WARNING: "warning", DISCARD: "discard", ERROR: "error", FATAL: "fatal"}


class FuzzFailure(AssertionError):
    pass


class Checker:
    """Calls fmpy functions on one FmuInstance and checks status and log of each call."""

    def __init__(self, inst):
        self.inst = inst

    def call(self, label: str, function: str, *args, names=()):
        inst = self.inst
        before = len(inst.messages)
        status = inst.status_of(function, *args)
        new = inst.messages[before:]
        errors = [m for s, m in new if s >= ERROR]
        if not isinstance(status, int):
            raise FuzzFailure(f"{label}: no status returned ({status!r})")
        if status == FATAL:
            raise FuzzFailure(f"{label}: fmi2Fatal (pythonfmu lost the instance); log: {new}")
        if status not in (OK, ERROR):
            raise FuzzFailure(f"{label}: unexpected status {LABEL.get(status, status)}; log: {new}")
        if status == ERROR:
            if not errors:
                raise FuzzFailure(f"{label}: fmi2Error without a logged message; log: {new}")
            internal = [m for m in errors if "internal error" in m]
            if internal:
                raise FuzzFailure(f"{label}: unanticipated exception: {internal}")
            if names and not any(n in m for m in errors for n in names):
                raise FuzzFailure(f"{label}: the message does not name any of {list(names)}: {errors}")
        elif errors:
            raise FuzzFailure(f"{label}: returned fmi2OK but logged errors {errors}")
        return status, errors


class FmuFuzzer:
    """One reusable instance of an FMU, its variables and its variable table (the oracle)."""

    def __init__(self, inst, table):
        self.inst = inst
        self.check = Checker(inst)
        self.spec = {v.name: v for v in table}
        #: the table's range of every variable, excluded bounds included (the model description
        #: declares only the inclusive ones): the strategies probe both edges
        self.bounds = {v.name: (v.min, v.max) for v in table}
        #: what each input holds now (a doStep must refuse an invalid one)
        self.input_values = {}
        md_vars = list(inst.md.modelVariables)
        self.parameters = [v for v in md_vars if v.causality == "parameter"]
        self.inputs = [v for v in md_vars if v.causality == "input"]
        self.real_outputs = [v for v in md_vars if v.causality == "output" and v.type == "Real"]
        self.discrete_outputs = [v for v in md_vars if v.causality == "output" and v.type != "Real"]
        self.real_output_vrs = [v.valueReference for v in self.real_outputs]
        self.variables = {v.name: v for v in md_vars}
        # a refused initialization names a variable (a parameter, or an output that would not be
        # finite) or, for the controller's stability check, the axis and matrix; a one-letter
        # name (m, g, x) counts only as "m = ...", not as the unit in "0.3 m/s"
        long_names = sorted((re.escape(n) for n in self.variables if len(n) > 1), key=len, reverse=True)
        short_names = [re.escape(n) for n in self.variables if len(n) == 1]
        self._names_something = re.compile(
            r"\b(" + "|".join(long_names) + r")\b"
            + (r"|\b(" + "|".join(short_names) + r") = " if short_names else "")
            + r"|\baxis [xyl]: A-|swing observer theta_[xy]")
        self.stats = {"cases": 0, "initialized": 0, "steps_ok": 0, "steps_error": 0, "steps_refused_inputs": 0,
                      "sets_refused": 0, "init_refused": 0, "messages": {}}

    # -- oracle ---------------------------------------------------------------------------------
    def valid(self, name, value) -> bool:
        """Whether the table calls ``value`` valid for ``name``."""
        return self.spec[name].check(value) is None

    def settable(self, name, value) -> bool:
        """Whether fmi2Set* must accept ``value``: any value of an input, a valid one of a parameter."""
        return self.spec[name].causality == "input" or self.valid(name, value)

    def invalid_inputs(self) -> list:
        return [n for n, v in self.input_values.items() if not self.valid(n, v)]

    def _get(self, var):
        fmu = self.inst.fmu
        getter = {"Real": fmu.getReal, "Integer": fmu.getInteger, "Boolean": fmu.getBoolean}[var.type]
        return getter([var.valueReference])[0]

    def _set(self, name, value, where: str, fixed: bool = False):
        """Set one variable and check the outcome against the table (``fixed``: a parameter
        after a successful initialization, which every value must be refused for)."""
        var = self.variables[name]
        setter = {"Real": "setReal", "Integer": "setInteger", "Boolean": "setBoolean"}[var.type]
        value = float(value) if var.type == "Real" else (int(value) if var.type == "Integer" else bool(value))
        before = self._get(var)
        status, errors = self.check.call(f"{where}: set{var.type} {var.name} = {value!r}", setter,
                                         [var.valueReference], [value], names=(var.name,))
        settable = self.settable(var.name, value) and not fixed
        if settable and status != OK:
            raise FuzzFailure(f"{where}: {var.causality} {var.name} = {value!r} refused: {errors}")
        if not settable and status != ERROR:
            raise FuzzFailure(f"{where}: invalid {var.name} = {value!r} accepted")
        if status == ERROR:
            self.stats["sets_refused"] += 1
            after = self._get(var)
            if not _same(after, before):
                raise FuzzFailure(f"{where}: refused {var.name} = {value!r} changed it from {before!r} to {after!r}")
        elif var.causality == "input":
            after = self._get(var)
            if not _same(after, value):
                raise FuzzFailure(f"{where}: input {var.name} = {value!r} was stored as {after!r}")
            self.input_values[var.name] = value
        return status

    def _outputs_finite(self, where: str):
        values = self.inst.fmu.getReal(self.real_output_vrs)
        bad = {v.name: x for v, x in zip(self.real_outputs, values) if not math.isfinite(x)}
        if bad:
            raise FuzzFailure(f"{where}: non-finite outputs {bad}")
        for v in self.discrete_outputs:
            self._get(v)

    def _note(self, errors):
        for m in errors:
            key = m.split(":")[0][:60] if not m.startswith("t = ") else m.split(": ", 1)[-1][:60]
            self.stats["messages"][key] = self.stats["messages"].get(key, 0) + 1

    # -- one case -----------------------------------------------------------------------------------
    def run_case(self, params, init_inputs, start_time, steps):
        """Reset, configure, initialize and step; raise FuzzFailure at the first broken rule.

        ``params``, ``init_inputs``: lists of (name, value); ``steps``: list of
        (inputs, parameters, h, t): values set before the step (a parameter is fixed once
        initialized), step size, and ``t`` (None: the next communication point).
        """
        self.inst.messages.clear()
        self.stats["cases"] += 1
        initialized = self._initialize(params, init_inputs, start_time)
        t = start_time
        failed = not initialized
        for k, (inputs, late_params, h, t_given) in enumerate(steps):
            where = f"step {k}"
            for name, value in inputs:
                self._set(name, value, where)
            for name, value in late_params:
                self._set(name, value, where, fixed=initialized)
            t_k = t if t_given is None else t_given
            status = self._step(where, t_k, h, initialized, failed)
            if status is None:
                continue      # refused for its inputs: the instance is still at t_k, not in error
            failed = failed or status != OK
            t = t_k + h
        return self.stats

    def _initialize(self, params, init_inputs, start_time) -> bool:
        """Reset, set up, set ``params`` and ``init_inputs`` in initialization mode, leave it: whether it succeeded."""
        call = self.check.call
        if call("reset", "reset")[0] != OK:
            raise FuzzFailure("fmi2Reset refused")
        self.input_values = {v.name: self._get(v) for v in self.inputs}
        starts = {name: self.spec[name].start for name in self.input_values}
        if not all(_same(float(self.input_values[n]), float(starts[n])) for n in starts):
            raise FuzzFailure(f"after fmi2Reset the inputs {self.input_values} are not their start values {starts}")
        status, _ = call(f"setupExperiment(startTime={start_time!r})", "setupExperiment", None, start_time,
                         names=("start time",))
        if not math.isfinite(start_time) and status != ERROR:
            raise FuzzFailure(f"setupExperiment with a start time {start_time!r} accepted")
        if call("enterInitializationMode", "enterInitializationMode")[0] != OK:
            raise FuzzFailure(f"enterInitializationMode refused: {self.inst.errors()}")
        for name, value in params + init_inputs:
            self._set(name, value, "initialization mode")
        status, errors = call("exitInitializationMode", "exitInitializationMode")
        self._note(errors)
        if status != OK:
            if not any(self._names_something.search(m) for m in errors):
                raise FuzzFailure(f"exitInitializationMode refused without naming a variable: {errors}")
            self.stats["init_refused"] += 1
            return False
        self.stats["initialized"] += 1
        self._outputs_finite("after exitInitializationMode")
        return True

    def _step(self, where: str, t_k: float, h: float, initialized: bool, failed: bool) -> Optional[int]:
        """One doStep at ``t_k`` checked against the rules: its status, or None when it was
        refused for its inputs (which leaves the instance at t_k and not in error)."""
        bad_inputs = self.invalid_inputs()
        status, errors = self.check.call(f"{where}: doStep(t = {t_k!r}, h = {h!r})", "doStep", t_k, h)
        self._note(errors)
        if failed and status != ERROR:
            raise FuzzFailure(f"{where}: doStep accepted on an instance in error "
                              f"({'initialization refused' if not initialized else 'an earlier step failed'})")
        if not failed and bad_inputs:
            self._check_refused_for_inputs(where, status, errors, bad_inputs)
            return None
        if not (math.isfinite(h) and h > 0.0) and status != ERROR:
            raise FuzzFailure(f"{where}: doStep with step size h = {h!r} accepted")
        if not (math.isfinite(h) and h > 0.0) and not failed:
            if not any("step size must be > 0" in m for m in errors):
                raise FuzzFailure(f"{where}: doStep with step size h = {h!r} refused for another reason: {errors}")
            self.stats["steps_error"] += 1
            self._outputs_finite(f"{where} (refused for its step size)")
            return None       # nothing changed: the instance is still at t_k, not in error
        if not math.isfinite(t_k) and status != ERROR:
            raise FuzzFailure(f"{where}: doStep at t = {t_k!r} accepted")
        if status == ERROR and initialized and not any("t = " in m for m in errors):
            raise FuzzFailure(f"{where}: a refused doStep does not say when: {errors}")
        self.stats["steps_ok" if status == OK else "steps_error"] += 1
        if initialized:
            self._outputs_finite(f"{where} (status {LABEL[status]})")
        return status

    def _check_refused_for_inputs(self, where: str, status: int, errors: list, bad_inputs: list) -> None:
        """A doStep while inputs are invalid: refused before anything else, naming one, nothing changed."""
        if status != ERROR:
            raise FuzzFailure(f"{where}: doStep accepted with invalid inputs "
                              f"{ {n: self.input_values[n] for n in bad_inputs} }")
        if not any(re.search(rf"\b{n} = ", m) for m in errors for n in bad_inputs):
            raise FuzzFailure(f"{where}: doStep refused without naming an invalid input of {bad_inputs}: "
                              f"{errors}")
        self.stats["steps_error"] += 1
        self.stats["steps_refused_inputs"] += 1
        self._outputs_finite(f"{where} (refused for its inputs)")


def _same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b
