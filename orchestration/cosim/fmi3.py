"""What the master does differently for an FMI 3.0 co-simulation FMU.

The rest of the core speaks FMI 2.0's types and calls; an FMI 3.0 FMU is fitted to them here,
so that FMUs of both versions mix in one system:

* **types**: its model description is read with fmpy and its ``Float64``/``Int32``/``Boolean``
  variables are given the FMI 2.0 names ``Real``/``Integer``/``Boolean``
  (:func:`normalized`); the C types are the same (double, int32), except fmi3Boolean, one byte;
* **calls**: the step loop calls every FMU through functions of the FMI 2.0 shape
  ``set(c, vrs, n, values)``, ``get(c, vrs, n, values)``, ``do_step(c, t, h, 1)``
  (:func:`loop_functions`): for an FMI 2.0 FMU its own ctypes functions, for an FMI 3.0 FMU
  small wrappers that add the value counts, read Booleans through a byte buffer into the int32
  row, and turn fmi3DoStep's ``terminateSimulation`` into an error naming the component.

fmpy and the standard library only, as the whole core.
"""
from __future__ import annotations

import ctypes
from typing import Any, Callable

from fmpy.model_description import ModelDescription

__all__ = ["TYPES", "is_fmi3", "normalized", "unsupported", "loop_functions", "C_TYPES3"]

#: FMI 3.0 variable type -> the FMI 2.0 type the core reads (the only types it supports)
TYPES = {"Float64": "Real", "Int32": "Integer", "Boolean": "Boolean"}
#: the ctypes type of one value, by the core's type name, for an FMI 3.0 FMU
C_TYPES3: dict[str, Any] = {"Real": ctypes.c_double, "Integer": ctypes.c_int32, "Boolean": ctypes.c_bool}
#: FMI 3.0's name of each function, by the core's type name
SETTERS = {"Real": "fmi3SetFloat64", "Integer": "fmi3SetInt32", "Boolean": "fmi3SetBoolean"}
GETTERS = {"Real": "fmi3GetFloat64", "Integer": "fmi3GetInt32", "Boolean": "fmi3GetBoolean"}

# ctypes prototypes of the calls in the step loop, with plain addresses for every array: a
# Python int is the cheapest argument ctypes converts, and it lets the FMUs write their
# outputs straight into the results array (no copy per step).  PYFUNCTYPE keeps the GIL
# across the call: the master is single-threaded, and a pythonfmu FMU would take it back
# at once anyway (measured: 3 us per step less than releasing it).
_GET_SET2 = ctypes.PYFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p)
_DO_STEP2 = ctypes.PYFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int)
_GET_SET3 = ctypes.PYFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p,
                              ctypes.c_size_t)
_DO_STEP3 = ctypes.PYFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_bool,
                              ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p)
_ERROR = 3


def is_fmi3(md: Any) -> bool:
    """Whether fmpy's model description ``md`` is an FMI 3.0 one."""
    return str(getattr(md, "fmiVersion", "")).startswith("3.")


def normalized(md: ModelDescription) -> ModelDescription:
    """``md`` with its FMI 3.0 variable types renamed as the core reads them (in place; FMI 2.0 as it is)."""
    if is_fmi3(md):
        for variable in md.modelVariables:
            variable.type = TYPES.get(variable.type, variable.type)
    return md


def unsupported(md: ModelDescription) -> list[str]:
    """What of an FMI 3.0 model description the core cannot run: its array variables (none for FMI 2.0)."""
    if not is_fmi3(md):
        return []
    return [f"{v.name} is an array ({v.type}), which the master does not support"
            for v in md.modelVariables if getattr(v, "dimensions", None)]


#: (set Real, get Real, get Integer, get Boolean, doStep) of one instance
LoopFunctions = tuple[Callable[..., int], Callable[..., int], Callable[..., int], Callable[..., int], Callable[..., int]]


def loop_functions(dll: Any, fmi3: bool, terminated: Callable[[float], None]) -> LoopFunctions:
    """The step loop's five calls on the binary ``dll``, all of the FMI 2.0 shape.

    For FMI 2.0, the binary's own functions.  For FMI 3.0, wrappers; ``terminated(t)`` is
    called when fmi3DoStep asks to end the simulation at ``t``, and the step then answers
    fmi3Error (the caller's log says why).
    """
    if not fmi3:
        return (_GET_SET2(("fmi2SetReal", dll)), _GET_SET2(("fmi2GetReal", dll)),
                _GET_SET2(("fmi2GetInteger", dll)), _GET_SET2(("fmi2GetBoolean", dll)),
                _DO_STEP2(("fmi2DoStep", dll)))
    set_f64, get_f64 = _GET_SET3(("fmi3SetFloat64", dll)), _GET_SET3(("fmi3GetFloat64", dll))
    get_i32, get_bool = _GET_SET3(("fmi3GetInt32", dll)), _GET_SET3(("fmi3GetBoolean", dll))
    step3 = _DO_STEP3(("fmi3DoStep", dll))
    # fmi3DoStep's four outputs, written through their addresses: the buffers live as long as
    # do_step, which holds them
    flags = (ctypes.c_bool * 3)()
    last = ctypes.c_double()
    outputs = (flags, last)
    event, terminate, early = (ctypes.addressof(flags) + i for i in range(3))
    last_at = ctypes.addressof(last)
    bytes_: dict[int, Any] = {}

    def set_real(c: int, vrs: int, n: int, values: int) -> int:
        return set_f64(c, vrs, n, values, n)

    def get_real(c: int, vrs: int, n: int, values: int) -> int:
        return get_f64(c, vrs, n, values, n)

    def get_integer(c: int, vrs: int, n: int, values: int) -> int:
        return get_i32(c, vrs, n, values, n)

    def get_boolean(c: int, vrs: int, n: int, values: int) -> int:
        buffer = bytes_.get(n)
        if buffer is None:
            buffer = bytes_[n] = (ctypes.c_bool * n)()
        status = get_bool(c, vrs, n, ctypes.addressof(buffer), n)
        (ctypes.c_int32 * n).from_address(values)[:] = [int(b) for b in buffer]
        return status

    def do_step(c: int, t: float, h: float, _no_prior: int) -> int:
        status = step3(c, t, h, True, event, terminate, early, last_at)
        if outputs[0][1] and status <= 1:
            terminated(t)
            return _ERROR
        return status

    return set_real, get_real, get_integer, get_boolean, do_step
