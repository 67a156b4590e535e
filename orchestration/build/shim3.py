"""The fmi3Error status shim of the FMI 3.0 builds: its C source and its compilation.

``native/fmi3_status_shim.c`` holds the hand-written part (loading pythonfmu3's binary, the
logger that notes an fmi3Error, instantiating and freeing an instance).  Every other FMI 3.0
function that takes an instance and returns a status is forwarded the same way, so those
forwarding functions are generated here from the declarations of ``fmi3FunctionTypes.h``
(fmpy's copy of the standard's header): the shim then exports exactly the standard's functions.
"""
from __future__ import annotations

import os
import re
import subprocess
from pathlib import Path

import fmpy

__all__ = ["HEADERS", "SHIM3_SOURCE", "forwarding_source", "compile_shim3", "ShimError"]

HEADERS = Path(fmpy.__file__).parent / "c-code"
SHIM3_SOURCE = Path(__file__).resolve().parent / "native" / "fmi3_status_shim.c"
#: the functions the hand-written part defines
_HAND_WRITTEN = {"fmi3GetVersion", "fmi3InstantiateModelExchange", "fmi3InstantiateCoSimulation",
                 "fmi3InstantiateScheduledExecution", "fmi3FreeInstance", "fmi3EnterInitializationMode",
                 "fmi3GetFloat64", "fmi3DoStep"}
#: the shims' shared C code (starting Python in a host that has none), included by the shim
_NATIVE = SHIM3_SOURCE.parent
_TYPEDEF = re.compile(r"typedef\s+(\w+)\s+(fmi3\w+)TYPE\s*\((.*?)\);", re.S)


class ShimError(RuntimeError):
    """The FMI 3.0 status shim could not be made."""


def _parameters(text: str) -> list[tuple[str, str]]:
    """``[(declaration, name)]`` of a C parameter list (``fmi3Float64 values[]`` -> its name ``values``)."""
    params = []
    for declaration in (" ".join(p.split()) for p in text.split(",")):
        name = re.findall(r"(\w+)\s*(?:\[\s*\])?$", declaration)
        if not name:
            raise ShimError(f"cannot read the parameter {declaration!r} of fmi3FunctionTypes.h")
        params.append((declaration, name[0]))
    return params


def forwarding_source(header: Path = HEADERS / "fmi3FunctionTypes.h") -> str:
    """The C forwarding functions of every FMI 3.0 function not written by hand in the shim.

    Each takes ``fmi3Instance instance`` first and returns ``fmi3Status`` (ShimError if a
    function of the header does not: the shim would not know how to forward it).
    """
    functions = []
    for returns, name, params_text in _TYPEDEF.findall(header.read_text()):
        if name in _HAND_WRITTEN:
            continue
        params = _parameters(params_text)
        if returns != "fmi3Status" or not params or params[0] != ("fmi3Instance instance", "instance"):
            raise ShimError(f"{name} of {header.name} is not 'fmi3Status {name}(fmi3Instance instance, ...)'")
        declaration = ", ".join(d for d, _ in params)
        arguments = ", ".join(["w->inner", *(n for _, n in params[1:])])
        functions.append(f"fmi3Status {name}({declaration}) {{\n"
                         f"    FORWARD_PROLOGUE({name});\n"
                         f"    return end_call(w, inner({arguments}));\n}}\n")
    if len(functions) < 50:
        raise ShimError(f"only {len(functions)} FMI 3.0 functions found in {header}")
    return "\n".join(functions)


def compile_shim3(model_name: str, inner_name: str, time_vr: int, work: Path,
                  python_record: str = "python_runtime.txt") -> Path:
    """Compile the FMI 3.0 status shim of ``model_name`` for Linux into ``work``; returns the library.

    ``time_vr`` is the value reference of the FMU's independent variable, through which the shim
    hands the start time of fmi3EnterInitializationMode to the slave; ``python_record`` the file,
    under the FMU's resources/, that names the Python to start in a host without one.
    """
    source = work / f"{model_name}_fmi3_shim.c"
    source.write_text(SHIM3_SOURCE.read_text() + "\n/* generated from fmi3FunctionTypes.h */\n"
                      + forwarding_source())
    out = work / f"{model_name}.so"
    cc = os.environ.get("CC", "cc")
    cmd = [cc, "-shared", "-fPIC", "-O2", "-std=c99", f"-I{HEADERS}", f"-I{_NATIVE}",
           f'-DINNER_LIBRARY="{inner_name}"', f'-DPYTHON_RECORD="{python_record}"',
           f"-DSTART_TIME_VR={int(time_vr)}u", str(source), "-o", str(out), "-ldl", "-lpthread"]
    try:
        subprocess.run(cmd, check=True, capture_output=True, text=True)
    except FileNotFoundError:
        raise ShimError(f"C compiler {cc!r} not found; it is needed for the Linux binary of {model_name}") from None
    except subprocess.CalledProcessError as err:
        raise ShimError(f"compiling the FMI 3.0 status shim of {model_name} failed: {err.stderr.strip()}") from None
    return out
