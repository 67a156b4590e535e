"""What the project does about libcosimpy 0.0.6, each workaround applied where its cause is found.

A file observer restricted by a LogConfig (a gap)
    libcosim's C API creates a file observer that logs only the variables a ``LogConfig.xml``
    names (``cosim_file_observer_create_from_cfg``), but libcosimpy has the classmethod that
    wraps it (``CosimObserver.from_cfg``) commented out, and its constructor refuses any
    caller without the class's private key.  :func:`file_observer_from_config` uses
    ``from_cfg`` where libcosimpy has it; otherwise it calls the C function through
    libcosimpy's own library loader and wraps the pointer as libcosimpy's classmethods do,
    with that key (``CosimObserver._CosimObserver__create_key``, its name-mangled form).

``tests/interop/test_compat_libcosimpy.py`` fails the day libcosimpy has the classmethod.
"""
from __future__ import annotations

import ctypes
from pathlib import Path
from typing import Any, Optional

__all__ = ["file_observer_from_config", "has_file_observer_from_config"]

#: the C function libcosimpy does not wrap
_CREATE_FROM_CONFIG = "cosim_file_observer_create_from_cfg"


def has_file_observer_from_config() -> bool:
    """Whether libcosimpy itself creates a file observer from a LogConfig (``CosimObserver.from_cfg``)."""
    from libcosimpy.CosimObserver import CosimObserver  # optional: the libcosim extra

    return callable(getattr(CosimObserver, "from_cfg", None))


def file_observer_from_config(log_dir: Path, config: Path) -> Optional[Any]:
    """A libcosim file observer writing the variables ``config`` names to CSV files in ``log_dir``.

    Parameters
    ----------
    log_dir : Path
        Folder of the CSV files (one per simulator).
    config : Path
        The ``LogConfig.xml`` naming the simulators and variables to log.

    Returns
    -------
    libcosimpy.CosimObserver.CosimObserver or None
        The observer, or None when libcosim returns none.

    Raises
    ------
    FileNotFoundError
        If ``config`` is not a file: libcosim would abort the whole process.
    """
    from libcosimpy.CosimObserver import CosimObserver  # optional: the libcosim extra

    if not Path(config).is_file():
        raise FileNotFoundError(f"no LogConfig file {config}")

    if has_file_observer_from_config():
        observer = CosimObserver.from_cfg(str(config), str(log_dir))
        return observer if observer.ptr() else None
    from libcosimpy._internal import libcosimc, wrap_function  # optional: the libcosim extra

    create = wrap_function(lib=libcosimc(), funcname=_CREATE_FROM_CONFIG,
                           argtypes=[ctypes.c_char_p, ctypes.c_char_p], restype=ctypes.POINTER(CosimObserver))
    pointer = create(str(log_dir).encode(), str(config).encode())
    if not pointer:
        return None
    key = CosimObserver._CosimObserver__create_key
    return CosimObserver(key, pointer)
