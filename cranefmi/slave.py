"""``TableSlave``: an ``Fmi2Slave`` that registers itself from a variable table.

Each FMU of the project subclasses it, names its table and its model, and implements
:meth:`TableSlave.initialize` and :meth:`TableSlave.step`.  Everything FMI-specific is here
(the model description in :mod:`cranefmi.description`): range-checked setters, and turning a
model error into ``fmi2Error`` with a log line that says what went wrong.

No exception may leave a callback: pythonfmu answers one with fmi2Fatal and releases
the Python instance, after which any call on it (even fmi2FreeInstance) crashes the
host.  A refusal is therefore *logged* with status fmi2Error and the callback returns
normally; the status shim in front of pythonfmu's binary (``orchestration/build/native``)
turns "an error was logged during this call" into the return value fmi2Error.

When a value is checked:

* **Parameters** at fmi2Set*: a value outside the valid range is refused there (fmi2Error,
  a log line naming the variable and the range) and not stored.  Joint constraints between
  parameters are checked at fmi2ExitInitializationMode.
* **Inputs** when the FMU uses them.  fmi2Set* stores any value of the right type, in any
  state: hosts set inputs (often to 0) before the FMU that feeds them has initialized.  A
  doStep whose inputs hold a value outside its valid range, or a non-finite Real, is refused
  with a log line naming each such input and its range, before the model is touched: the
  instance is not put in error, and a doStep at the same time with valid inputs goes on.
  An FMU that computes outputs from its inputs at fmi2ExitInitializationMode (a preview: the
  first doStep reads the inputs again) uses the start value in place of an invalid input and
  logs a warning naming it (:meth:`TableSlave.initialization_inputs`).
* **Outputs** when they are stored (:meth:`TableSlave.store_outputs`): a non-finite value is
  never handed on.

The calls a master makes every step (fmi2SetReal, fmi2DoStep, fmi2Get*) each have a fast path
that costs a few operations per call, with every check above kept:

* fmi2SetReal/fmi2Get* remember each list of value references they have validated (the
  master passes the same lists every step): a known list is stored or read as a slice of
  ``self.values``.  fmi2SetReal of a known list of inputs checks its values at once: one
  ``sum`` proves them all finite, and only the few inputs with a bound are compared with it;
* fmi2DoStep tests one flag (initialized, not in error, no invalid input) and the
  communication point and step size with two comparisons each.

Whatever fails a fast test takes the slow path, which works out exactly what is wrong (a sum
can overflow with finite terms: then nothing is) and refuses or goes on.
"""
from __future__ import annotations

import math
import sys
import uuid
from functools import partial
from operator import getitem, itemgetter
from typing import Any, Callable, ClassVar, Optional, Sequence
from xml.etree.ElementTree import Element

from pythonfmu import Fmi2Slave
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.enums import Fmi2Status
from pythonfmu.variables import Boolean, Integer

from . import __version__
from .compat_pythonfmu import own_do_step, settle_entry_globals
from .description import complete_model_description, pythonfmu_variable
from .errors import ModelError
from .sampling import step_size_problem
from .variables import Variable, closed_bounds, validate_table

#: namespace of the deterministic GUIDs: same model, same version -> same GUID
_GUID_NAMESPACE = uuid.UUID("5b1c3a8e-2f4d-4f6b-9a57-0c2e8d7f1a11")


#: the largest finite float: a finite x satisfies -_BIG <= x <= _BIG, NaN and +-inf do not
_BIG = sys.float_info.max
_NEG_BIG = -_BIG


def _reader(indices: Sequence[int]):
    """How to read ``indices`` of a list as a new list, as ``(where, pick)``.

    ``values[where]`` when the indices are consecutive and ascending (``pick`` is None), else
    ``list(pick(values))``.
    """
    indices = list(indices)
    if not indices or indices == list(range(indices[0], indices[0] + len(indices))):
        first = indices[0] if indices else 0
        return slice(first, first + len(indices)), None
    return None, itemgetter(*indices)       # >= 2 indices here: itemgetter gives a tuple


def _guarded(default=None):
    """Turn any exception of an FMI callback into a logged fmi2Error (see module docstring)."""
    def decorate(method):
        def wrapper(self, *args):
            try:
                return method(self, *args)
            except ModelError as err:
                self._error(str(err))
            except Exception as err:  # a bug must not take the importer down with it
                self._error(f"{method.__name__}: internal error {type(err).__name__}: {err}")
            return default(args) if callable(default) else default
        wrapper.__name__ = method.__name__
        wrapper.__doc__ = method.__doc__
        return wrapper
    return decorate


class _SlaveState:
    """The slots of :class:`TableSlave`'s own state.

    In slots, they leave the instance dict with pythonfmu's and the subclass's few attributes:
    few enough for CPython to share the dict's keys, which keeps every attribute and method
    lookup of a step on its fast path (a dict of more than 30 keys is not shared).
    """

    __slots__ = ("values", "vr", "_initialized", "_failed", "_ready", "_start_time", "_real_vrs", "_int_vrs",
                 "_bool_vrs", "_input_bounds", "_bad_inputs", "_known_set_real", "_known_get_real",
                 "_known_get_integer", "_known_get_boolean")


class TableSlave(Fmi2Slave, _SlaveState):
    """Base of the project's slaves.

    Subclasses set ``VARIABLES`` (a tuple of :class:`cranefmi.variables.Variable`),
    ``MODEL_NAME``, ``DESCRIPTION``, ``OUTPUT_VARIABILITY`` (``"continuous"`` for a
    physical model, ``"discrete"`` for a sampled one) and implement
    ``initialize(params)`` and ``step(t, h)``.  Variable values live in the list
    ``self.values`` indexed by value reference; ``self.vr[name]`` gives the index.
    """

    VARIABLES: ClassVar[tuple[Variable, ...]] = ()
    MODEL_NAME: ClassVar[str] = ""
    DESCRIPTION: ClassVar[str] = ""
    OUTPUT_VARIABILITY: ClassVar[str] = "discrete"
    #: the FMI standard's name of each table type, as a refusal names the call and the type
    #: (FMI 2.0's are the table's; the FMI 3.0 adaptor gives its own)
    FMI_TYPE_NAMES: ClassVar[dict[str, str]] = {"Real": "Real", "Integer": "Integer", "Boolean": "Boolean"}
    author = "crane-cosim project"
    license = "MIT"
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=10.0, step_size=0.01)

    def __init__(self, **kwargs):
        # first: what pythonfmu's binary released of the entry module is given back even if
        # the rest of the construction fails
        settle_entry_globals(self.MODEL_NAME)
        super().__init__(**kwargs)
        table = self.VARIABLES
        validate_table(table)
        self.modelName = self.MODEL_NAME
        self.description = self.DESCRIPTION
        self.version = __version__
        self.guid = uuid.uuid5(_GUID_NAMESPACE, f"{self.MODEL_NAME}-{__version__}-{len(table)}")
        self.values: list[Any] = [v.start for v in table]
        self.vr: dict[str, int] = {}
        self._initialized = False
        self._failed = None
        #: initialized, not in error and no input invalid: a doStep may run (``_update_ready``)
        self._ready = False
        self._start_time = 0.0
        self._real_vrs: set[int] = set()
        self._int_vrs: set[int] = set()
        self._bool_vrs: set[int] = set()
        by_type = {"Real": self._real_vrs, "Integer": self._int_vrs, "Boolean": self._bool_vrs}
        for index, spec in enumerate(table):
            self.vr[spec.name] = index
            by_type[spec.type].add(index)
            self.register_variable(self._make_variable(index, spec))
        #: Real input -> its closed, finite bounds (see ``closed_bounds``)
        self._input_bounds = {i: closed_bounds(spec) for i, spec in enumerate(table)
                              if spec.type == "Real" and spec.causality == "input"}
        #: inputs whose value is invalid (value reference -> the reason): a doStep refuses them
        self._bad_inputs: dict[int, str] = {}
        #: value-reference lists validated by the slow paths, for the fast paths: first value
        #: reference -> (the list, where, pick) (see ``_reader``); for fmi2SetReal (the list,
        #: where, the (position, lo, hi) of each input with a bound)
        self._known_set_real: dict[int, tuple] = {}
        self._known_get_real: dict[int, tuple] = {}
        self._known_get_integer: dict[int, tuple] = {}
        self._known_get_boolean: dict[int, tuple] = {}

    def block(self, names: Sequence[str]) -> slice:
        """The slice of ``self.values`` holding ``names`` (consecutive rows of the table, in order).

        Reading and writing a whole block of inputs or outputs as one slice is the cheapest
        per-step access.
        """
        indices = [self.vr[n] for n in names]
        if indices != list(range(indices[0], indices[0] + len(indices))):
            raise ValueError(f"variables {names[0]} .. {names[-1]} are not consecutive rows of the table")
        return slice(indices[0], indices[0] + len(indices))

    # -- registration -------------------------------------------------------
    def _make_variable(self, index: int, spec: Variable):
        return pythonfmu_variable(spec, partial(getitem, self.values, index), partial(self._set_checked, index, spec),
                                  self.OUTPUT_VARIABILITY)

    def _set_checked(self, index: int, spec: Variable, value):
        """Store ``value`` of a parameter if it is valid (else log why and keep the old one);
        store any value of an input, and remember whether a doStep may use it."""
        if spec.causality == "output":
            raise ModelError(f"{spec.name} is an output and cannot be set")
        if spec.causality == "parameter" and self._initialized:
            raise ModelError(f"parameter {spec.name} is fixed once initialization has ended")
        value = {"Real": float, "Integer": int, "Boolean": bool}[spec.type](value)
        problem = spec.check(value)
        if spec.causality == "input":
            if problem is None:
                self._bad_inputs.pop(index, None)
            else:
                self._bad_inputs[index] = problem
            self._update_ready()
        elif problem is not None:
            raise ModelError(problem)
        self.values[index] = value

    # -- bulk access (the master calls these every communication step) ------------
    # Each has a fast path for a list of value references it has validated before (a master
    # passes the same lists every step): no check per variable, a slice where they are
    # consecutive.  pythonfmu hands over lists of ints and of floats (ints, bools); the fast
    # paths cannot raise.
    def get_real(self, vrs: Sequence[int]) -> list[float]:
        try:
            known, where, pick = self._known_get_real[vrs[0]]
        except (KeyError, IndexError, TypeError):
            return self._get_new(vrs, "Real", self._known_get_real)
        if known != vrs:
            return self._get_new(vrs, "Real", self._known_get_real)
        return self.values[where] if pick is None else list(pick(self.values))

    def get_integer(self, vrs: Sequence[int]) -> list[int]:
        return self._get_remembered(vrs, self._known_get_integer, "Integer")

    def get_boolean(self, vrs: Sequence[int]) -> list[bool]:
        return self._get_remembered(vrs, self._known_get_boolean, "Boolean")

    def _get_remembered(self, vrs: Sequence[int], known_lists: dict, kind: str) -> list:
        """:meth:`get_real`'s fast path for the other types (fewer values, one call more)."""
        try:
            known, where, pick = known_lists[vrs[0]]
        except (KeyError, IndexError, TypeError):
            return self._get_new(vrs, kind, known_lists)
        if known != vrs:
            return self._get_new(vrs, kind, known_lists)
        return self.values[where] if pick is None else list(pick(self.values))

    @_guarded(default=lambda args: [{"Real": 0.0, "Integer": 0, "Boolean": False}[args[1]]] * len(args[0]))
    def _get_new(self, vrs, kind, known_lists):
        """fmi2Get* of a list of value references not validated yet: check it, remember it in
        ``known_lists`` (the getter's), read it."""
        vrs = list(vrs)
        wanted = {"Real": self._real_vrs, "Integer": self._int_vrs, "Boolean": self._bool_vrs}[kind]
        wrong = [vr for vr in vrs if vr not in wanted]
        if wrong:
            word = self.FMI_TYPE_NAMES[kind]
            raise ModelError(f"get{word} of value references that are not {word}: {self._names(wrong)}")
        if vrs:
            known_lists[vrs[0]] = (vrs, *_reader(vrs))
        return [self.values[vr] for vr in vrs]

    def set_real(self, vrs: Sequence[int], values: Sequence[float]) -> Any:
        # the fast path: a list of Real inputs validated before, as many values as references,
        # every value finite (their sum is) and inside its bounds (closed and finite; NaN fails
        # every comparison).  Anything else takes the validating path: a parameter is checked,
        # an input out of range is stored and noted for the next doStep.
        try:
            known, where, bounded = self._known_set_real[vrs[0]]
            total = sum(values, 0.0)
        except Exception:
            return self._set_real_new(vrs, values)
        if known != vrs or len(values) != len(known) or total - total != 0.0:
            return self._set_real_new(vrs, values)
        for position, lo, hi in bounded:
            if not lo <= values[position] <= hi:
                return self._set_real_new(vrs, values)
        if where is not None:
            self.values[where] = values
        else:
            store = self.values
            for vr, value in zip(known, values):
                store[vr] = value
        if self._bad_inputs:
            for vr in known:
                self._bad_inputs.pop(vr, None)
            self._update_ready()

    def _set_real_new(self, vrs, values):
        """fmi2SetReal of anything else: every value checked, converted and stored (or refused);
        a list of Real inputs is remembered for the fast path."""
        self._set_real_checked(vrs, values)
        bounds = self._input_bounds
        vrs = list(vrs)
        if vrs and len(values) == len(vrs) and all(vr in bounds for vr in vrs):
            bounded = tuple((position, *bounds[vr]) for position, vr in enumerate(vrs)
                            if bounds[vr] != (-_BIG, _BIG))
            self._known_set_real[vrs[0]] = (vrs, _reader(vrs)[0], bounded)

    @_guarded()
    def _set_real_checked(self, vrs, values):
        wrong = [vr for vr in vrs if vr not in self._real_vrs]
        if wrong:
            word = self.FMI_TYPE_NAMES["Real"]
            raise ModelError(f"set{word} of value references that are not {word}: {self._names(wrong)}")
        self._set_all(vrs, values)

    @_guarded()
    def set_integer(self, vrs: Sequence[int], values: Sequence[int]) -> Any:
        self._check_type(vrs, Integer)
        self._set_all(vrs, values)

    @_guarded()
    def set_boolean(self, vrs: Sequence[int], values: Sequence[bool]) -> Any:
        self._check_type(vrs, Boolean)
        self._set_all(vrs, values)

    def _set_all(self, vrs, values):
        # every valid value is stored; each invalid one is logged (and makes the call fail)
        errors = []
        variables = self.vars
        for vr, value in zip(vrs, values):
            if vr not in variables:
                errors.append(f"no variable has value reference {vr}")
                continue
            try:
                variables[vr].setter(value)
            except ModelError as err:
                errors.append(str(err))
        if errors:
            raise ModelError("; ".join(errors))

    def _check_type(self, vrs, kind):
        wrong = [vr for vr in vrs if not isinstance(self.vars.get(vr), kind)]
        if wrong:
            raise ModelError(f"set{kind.__name__} of value references that are not {kind.__name__}: "
                             f"{self._names(wrong)}")

    def _names(self, vrs) -> list:
        return [self.VARIABLES[vr].name if 0 <= vr < len(self.VARIABLES) else vr for vr in vrs]

    def store_outputs(self, where: slice, values: Sequence[float]) -> None:
        """Write ``values`` into the outputs ``self.values[where]``, unless one is NaN or inf.

        A model pushed past the range of floats (absurd but valid parameters or inputs) must
        not hand on NaN or inf as a valid output: the step is refused (ModelError naming the
        outputs) and the outputs keep their last valid values.  A finite sum proves every
        value finite, so the per-step cost is one ``sum``.
        """
        total = sum(values, 0.0)
        if total - total != 0.0:
            bad = [f"{spec.name} = {value!r}" for spec, value in zip(self.VARIABLES[where], values)
                   if not math.isfinite(value)]
            if bad:
                raise ModelError(f"output{'s' if len(bad) > 1 else ''} {', '.join(bad)} not finite: "
                                 "the parameters or inputs drive the model beyond the range of floats")
        self.values[where] = values

    # -- errors ---------------------------------------------------------------
    def _error(self, message: str):
        """Log ``message`` with status fmi2Error: the status shim makes the call return fmi2Error."""
        self.log(message, Fmi2Status.error)

    def note(self, message: str) -> None:
        """Log ``message`` with status fmi2Warning: worth knowing, not a refusal."""
        self.log(message, Fmi2Status.warning)

    # -- life cycle -------------------------------------------------------------
    def parameters(self) -> dict[str, Any]:
        """Current values of every parameter, by name."""
        return {v.name: self.values[i] for i, v in enumerate(self.VARIABLES) if v.causality == "parameter"}

    def initialization_inputs(self, where: slice) -> list:
        """The inputs ``self.values[where]`` for outputs computed at exitInitializationMode.

        Hosts may still hold an input at a placeholder (0, say) there, before the FMU that
        feeds it has initialized: an invalid input is not refused here.  Its start value
        stands in, with a warning naming it; the first doStep reads the inputs again and
        refuses any that is still invalid.
        """
        values = self.values[where]
        bad = self._bad_inputs
        if bad:
            for offset, index in enumerate(range(*where.indices(len(self.values)))):
                if index in bad:
                    spec = self.VARIABLES[index]
                    values[offset] = spec.start
                    unit = f" {spec.unit}" if spec.unit else ""
                    self.log(f"{bad[index]}: the outputs of initialization use its start value "
                             f"{spec.start!r}{unit} instead; a doStep refuses it unless a valid value is set",
                             Fmi2Status.warning)
        return values

    @_guarded()
    def setup_experiment(self, start_time: float, stop_time: Optional[float] = None,
                         tolerance: Optional[float] = None) -> Any:
        """Keep the experiment's start time in ``self._start_time``; refuse a non-finite one."""
        start = float(start_time or 0.0)
        if not math.isfinite(start):
            raise ModelError(f"start time {start!r} s refused: not a finite time")
        self._start_time = start

    @_guarded()
    def exit_initialization_mode(self) -> Any:
        self._failed = None
        self._ready = False
        try:
            self.initialize(self.parameters())
        except ModelError:
            raise
        except (ValueError, ArithmeticError, KeyError) as err:
            raise ModelError(f"initialization refused: {err}") from None
        self._initialized = True
        self._update_ready()

    def do_step(self, current_time: float, step_size: float) -> bool:
        """Advance one communication step; False (and a logged error) when the model refuses.

        A doStep refused for its inputs (outside their valid range, or not finite) changes
        nothing: the instance stays at ``current_time`` and can repeat the step with valid
        inputs.  After any other refusal the instance stays in error: every later doStep
        fails with the same message until the importer resets or frees it.
        """
        # the fast path: initialized, not in error, no invalid input, t finite, h finite and > 0
        if self._ready and _NEG_BIG <= current_time <= _BIG and 0.0 < step_size <= _BIG:
            try:
                self.step(current_time, step_size)
            except Exception as err:
                return self._step_failed(current_time, err)
            return True
        return self._do_step_checked(current_time, step_size)

    def use_kernel(self, kernel: Callable, inputs: slice, outputs: slice) -> None:
        """Let this instance's doStep run ``values[outputs] = kernel(t, h, values[inputs], True)`` itself.

        For a model whose whole step maps the block of inputs to the block of outputs, and that
        refuses (raises) rather than return a non-finite output: ``kernel(t, h, inputs, checked)``,
        where ``checked`` tells it that the inputs have passed their checks here.  The fast path
        of :meth:`do_step` then calls the kernel without going through :meth:`step` (two Python
        calls fewer per step); anything that leaves the fast path is :meth:`do_step`'s, whose
        :meth:`step` must do the same as the kernel.  The function is bound as the instance's own
        ``do_step`` (:func:`cranefmi.compat_pythonfmu.own_do_step`): pythonfmu looks it up by name
        at every doStep; where it could not be bound, :meth:`do_step` runs, with the same results.
        """
        values = self.values
        step_failed, checked_path = self._step_failed, self._do_step_checked

        def do_step(current_time: float, step_size: float) -> bool:
            # TableSlave.do_step, with the step of the kernel written in
            if self._ready and _NEG_BIG <= current_time <= _BIG and 0.0 < step_size <= _BIG:
                try:
                    values[outputs] = kernel(current_time, step_size, values[inputs], True)
                except Exception as err:
                    return step_failed(current_time, err)
                return True
            return checked_path(current_time, step_size)

        do_step.__doc__ = TableSlave.do_step.__doc__
        own_do_step(self, do_step)

    def _do_step_checked(self, current_time: float, step_size: float) -> bool:
        """:meth:`do_step` with every check spelled out, in order, with its message."""
        if self._failed is not None:
            self._error(f"instance is in error since: {self._failed}")
            return False
        if not self._initialized:
            self._error("doStep called before a successful exitInitializationMode")
            return False
        if self._bad_inputs:
            self._error(f"t = {current_time:.6g} s: doStep refused, nothing changed: "
                        + "; ".join(self._bad_inputs[i] for i in sorted(self._bad_inputs))
                        + " (set a valid value and repeat the step)")
            return False
        problem = step_size_problem(step_size)
        if problem is not None:     # FMI 2.0: h > 0; nothing changed, so the instance is not in error
            self._error(f"t = {current_time:.6g} s: {problem}; nothing changed")
            return False
        try:
            if not math.isfinite(current_time):
                raise ModelError(f"communication point t = {current_time!r} s refused: not a finite time")
            self.step(current_time, step_size)
        except Exception as err:
            return self._step_failed(current_time, err)
        return True

    def _update_ready(self) -> None:
        """``_ready``: initialized, not in error, every input valid (the doStep's one test)."""
        self._ready = self._initialized and self._failed is None and not self._bad_inputs

    def _step_failed(self, current_time: float, err: Exception) -> bool:
        """The model refused the step (or failed): the instance stays in error."""
        detail = str(err) if isinstance(err, ModelError) else f"internal error {type(err).__name__}: {err}"
        self._failed = f"t = {current_time:.6g} s: {detail}"
        self._ready = False
        self._error(self._failed)
        return False

    def initialize(self, params: dict[str, Any]) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def step(self, t: float, h: float) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    # -- model description ------------------------------------------------------
    def to_xml(self, model_options: Optional[dict[str, str]] = None) -> Element:
        root = super().to_xml(model_options if model_options is not None else {})
        return complete_model_description(root, self.VARIABLES, f"crane-cosim {__version__} (pythonfmu)")
