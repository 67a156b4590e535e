"""What the project does about pythonfmu 0.7's binary, each workaround applied where its cause is found.

cranefmi ships inside every FMU, so this module imports the standard library and pythonfmu only.

The entry module's globals (a defect)
    On every fmi2Instantiate, the binary's ``findClass`` imports the FMU's entry script, runs
    it again in the module's globals and then releases one reference to that globals
    dictionary which it only borrowed (``PyModule_GetDict``).  Left alone, the second
    instantiation in a process finds the dictionary freed, later ones crash the host.

    * :func:`settle_entry_globals` (each slave's ``__init__``): gives back the references the
      dictionary has lost since the previous instantiation of the same model, measured, so it
      gives back nothing where nothing was lost (a fixed binary, fmi2Reset, the builder's
      dummy instance).
    * :func:`entry_margin`: the line of the entry script that keeps a few references to its
      own globals, so that the loss of the first instantiation (which nothing measured) and
      the one between findClass and ``__init__`` leave the dictionary alive.  The builder
      writes it when :func:`probe_binary` finds the binary it packages releasing references.

doStep by name (a cost, relied on)
    The binary reaches the slave only through ``PyObject_CallMethod(instance, "do_step",
    "(dd)", ...)``: the name is looked up on the instance at every step.
    :func:`own_do_step` binds a step function as the instance's own ``do_step``, which that
    lookup finds before the class's method.  A binary that called the class's method instead
    would run :meth:`cranefmi.slave.TableSlave.do_step`, which computes the same.

``tests/common/test_compat_pythonfmu.py`` runs :func:`probe_binary` on the installed binary
and fails the day either behaviour changes.
"""
from __future__ import annotations

import ctypes
import functools
import inspect
import sys
import tempfile
import textwrap
import types
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Optional

import pythonfmu
from pythonfmu.osutil import get_lib_extension, get_platform

__all__ = ["ENTRY_MARGIN", "BinaryFindings", "entry_margin", "own_do_step", "probe_binary", "returned_references",
           "settle_entry_globals"]

#: references to its own globals that an entry script keeps while the binary over-releases them
ENTRY_MARGIN = 4

#: model name -> (id of its entry module's globals, their reference count after the last settling)
_SETTLED: dict[str, tuple[int, int]] = {}
#: model name -> references given back so far in this process
_RETURNED: dict[str, int] = {}


def settle_entry_globals(model_name: str) -> int:
    """Give back the references to entry module ``model_name``'s globals lost since the last call.

    Called once per instantiation, before anything else of the slave.  The reference count of
    the module's dictionary is compared with the one the previous call left; a drop is what
    ``findClass`` released in between (the entry module defines nothing that could let go of
    its globals), and exactly that many references are given back.  Where nothing dropped
    (a binary without the defect, fmi2Reset, an instance made in Python) nothing is done.

    Returns
    -------
    int
        The number of references given back (0 on the first call for a model, or when
        ``model_name`` is not an imported module).
    """
    module = sys.modules.get(model_name)
    if module is None:
        return 0
    namespace = vars(module)
    count = sys.getrefcount(namespace)
    key = id(namespace)
    previous = _SETTLED.get(model_name)
    owed = 0
    if previous is not None and previous[0] == key and count < previous[1]:
        owed = previous[1] - count
        for _ in range(owed):
            ctypes.pythonapi.Py_IncRef(ctypes.py_object(namespace))
        _RETURNED[model_name] = _RETURNED.get(model_name, 0) + owed
    # a reference held since (none is expected) raises the level to keep: giving it back too,
    # should it go, only keeps alive a dictionary that lives as long as the process anyway
    level = count + owed
    if previous is not None and previous[0] == key:
        level = max(level, previous[1])
    _SETTLED[model_name] = (key, level)
    return owed


def returned_references(model_name: Optional[str] = None) -> int:
    """References :func:`settle_entry_globals` has given back in this process (for one model, or all)."""
    if model_name is not None:
        return _RETURNED.get(model_name, 0)
    return sum(_RETURNED.values())


def entry_margin(findings: Optional["BinaryFindings"] = None) -> str:
    """The lines of an entry script that keep :data:`ENTRY_MARGIN` references to its own globals.

    Empty when ``findings`` (default: :func:`probe_binary` of the installed pythonfmu) show a
    binary that releases no reference it did not take; kept when the binary cannot be probed.
    """
    if findings is None:
        findings = _installed_binary()
    if findings is not None and findings.released_per_instantiation == 0:
        return ""
    return ("# references to this module's globals that pythonfmu's findClass may release\n"
            "# (see cranefmi.compat_pythonfmu)\n"
            f"_REFERENCE_MARGIN = (globals(),) * {ENTRY_MARGIN}\n")


def own_do_step(instance: Any, do_step: Callable[[float, float], bool]) -> bool:
    """Make ``do_step(current_time, step_size)`` the instance's own doStep, where a lookup by name finds it.

    That is where the class's ``do_step`` is a plain function (an attribute of the instance
    comes first) and the instance has a ``__dict__``.  Returns whether it was bound; where it
    was not, the class's method stays the doStep.
    """
    if not isinstance(inspect.getattr_static(type(instance), "do_step", None), types.FunctionType):
        return False
    attributes = getattr(instance, "__dict__", None)
    if attributes is None:
        return False
    attributes["do_step"] = do_step
    return True


# -- probing the binary ---------------------------------------------------------------------------
@dataclass(frozen=True)
class BinaryFindings:
    """What pythonfmu's binary does with a slave, found by :func:`probe_binary`.

    Attributes
    ----------
    library : Path
        The binary probed.
    released_per_instantiation : int
        References to the entry module's globals that one fmi2Instantiate releases without
        having taken them (0 for a binary without the defect).
    calls_instance_do_step : bool
        Whether fmi2DoStep calls the ``do_step`` the instance holds itself.
    """

    library: Path
    released_per_instantiation: int
    calls_instance_do_step: bool


#: the probe's entry script: like the builder's, it defines nothing (a function or class defined
#: there would hold its globals, and findClass's second run of it leaves such a class to the gc)
_PROBE_ENTRY = """from {name}_slave import Probe  # noqa: F401
_REFERENCE_MARGIN = (globals(),) * {margin}
"""

_PROBE_SLAVE = '''
"""A slave that only records how the binary calls it."""
from functools import partial

from pythonfmu import Fmi2Slave

CALLS = []


def note(who, current_time, step_size):
    CALLS.append(who)
    return True


class Probe(Fmi2Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.__dict__["do_step"] = partial(note, "instance")

    def do_step(self, current_time, step_size):
        return note("class", current_time, step_size)
'''

_LOGGER = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p)


class _Callbacks(ctypes.Structure):
    _fields_ = [("logger", _LOGGER), ("allocateMemory", ctypes.c_void_p), ("freeMemory", ctypes.c_void_p),
                ("stepFinished", ctypes.c_void_p), ("componentEnvironment", ctypes.c_void_p)]


#: probe modules, kept alive: their globals may have lost references before they were given back
_PROBES: list[types.ModuleType] = []


def installed_library() -> Optional[Path]:
    """pythonfmu's binary for this platform in the installed package, or None (an FMU ships none there)."""
    folder = Path(pythonfmu.__file__).parent / "resources" / "binaries" / get_platform()
    found = sorted(folder.glob(f"*.{get_lib_extension()}")) if folder.is_dir() else []
    return found[0] if found else None


def probe_binary(library: Optional[Path] = None) -> Optional[BinaryFindings]:
    """Instantiate a throw-away slave twice through pythonfmu's binary, in this process, and watch.

    ``library`` defaults to :func:`installed_library`.  The reference count of the probe's
    globals is read after each instantiation (and a doStep); the difference is what one
    fmi2Instantiate releases.  What was released is given back before returning, and the
    probe module is kept alive.  Returns None when there is no binary or it cannot
    instantiate (the messages it logged are lost with it).
    """
    library = library or installed_library()
    if library is None:
        return None
    lib = ctypes.CDLL(str(library))
    lib.fmi2Instantiate.restype = ctypes.c_void_p
    lib.fmi2Instantiate.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p,
                                    ctypes.POINTER(_Callbacks), ctypes.c_int, ctypes.c_int]
    lib.fmi2DoStep.restype = ctypes.c_int
    lib.fmi2DoStep.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
    lib.fmi2FreeInstance.restype = None
    lib.fmi2FreeInstance.argtypes = [ctypes.c_void_p]
    callbacks = _Callbacks(_LOGGER(lambda *args: None), None, None, None, None)
    name = f"_cranefmi_probe_{id(callbacks):x}"
    path_before = list(sys.path)
    counts = []
    with tempfile.TemporaryDirectory(prefix="cranefmi_probe_") as tmp:
        resources = Path(tmp)
        (resources / f"{name}.py").write_text(_PROBE_ENTRY.format(name=name, margin=ENTRY_MARGIN))
        (resources / f"{name}_slave.py").write_text(textwrap.dedent(_PROBE_SLAVE))
        (resources / "slavemodule.txt").write_text(name)
        try:
            for _ in range(2):
                component = lib.fmi2Instantiate(b"probe", 1, b"", resources.as_uri().encode(),
                                                ctypes.byref(callbacks), 0, 0)
                if not component:
                    return None
                lib.fmi2DoStep(component, 0.0, 0.01, 1)
                lib.fmi2FreeInstance(component)
                counts.append(_globals_count(name))
        finally:
            _unload(lib)
            sys.path[:] = path_before
            module = sys.modules.pop(name, None)
            if module is not None:
                _PROBES.append(module)
            slave = sys.modules.pop(f"{name}_slave", None)
    released = counts[0] - counts[1]
    if released > 0:
        for _ in range(2 * released):       # both instantiations released as much
            ctypes.pythonapi.Py_IncRef(ctypes.py_object(vars(_PROBES[-1])))
    calls = slave.CALLS if slave is not None else []
    return BinaryFindings(Path(library), released, bool(calls) and set(calls) == {"instance"})


def _unload(lib: ctypes.CDLL) -> None:
    """Release the binary's interpreter state now, while it is whole.

    The binary cannot be unloaded (it defines STB_GNU_UNIQUE symbols).  Left as it is until
    the process exits, its C++ globals (the state) are destroyed first and its destructor
    function releases the state again, in freed memory: a corrupted heap at exit (the status
    shim in front of every FMU's binary does the same for the FMUs).  Releasing it here, as
    that destructor would, leaves nothing for either to free; another instantiation would
    make a new state.
    """
    finalize = getattr(lib, "finalizePythonInterpreter", None)
    if finalize is not None:
        finalize.restype = None
        finalize.argtypes = []
        finalize()


def _globals_count(module_name: str) -> int:
    namespace = vars(sys.modules[module_name])
    return sys.getrefcount(namespace)


@functools.cache
def _installed_binary() -> Optional[BinaryFindings]:
    return probe_binary()
