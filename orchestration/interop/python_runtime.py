"""The Python that hosts the FMUs, as a C/C++ FMI importer needs it.

pythonfmu's FMUs embed no interpreter: they run in the importing process's Python, or, in a
host with none, in the Python that :mod:`orchestration.build` records inside each FMU.  Both the
build's record and ``crane env`` read this one probe.
"""
from __future__ import annotations

import sys
import sysconfig
from pathlib import Path
from typing import Optional

__all__ = ["shared_libpython", "host_python"]


def shared_libpython() -> Optional[Path]:
    """The shared libpython of this Python, or None when it was built without ``--enable-shared``."""
    libdir = sysconfig.get_config_var("LIBDIR")
    soname = sysconfig.get_config_var("INSTSONAME") or sysconfig.get_config_var("LDLIBRARY")
    libpython = Path(libdir) / soname if libdir and soname else None
    if not sysconfig.get_config_var("Py_ENABLE_SHARED") or libpython is None or not libpython.exists():
        return None
    return libpython


def host_python() -> dict:
    """This Python, as a C/C++ importer needs it to host the FMUs.

    Returns ``{"version", "libpython", "prefix", "exec_prefix", "paths"}``: the shared libpython
    (None without one), the prefixes of its installation and the site-packages folders of this
    environment (a virtual environment's own, not the base installation's).
    """
    libpython = shared_libpython()
    paths = sysconfig.get_paths()
    return {"version": f"{sys.version_info.major}.{sys.version_info.minor}",
            "libpython": str(libpython) if libpython else None,
            "prefix": sys.base_prefix, "exec_prefix": sys.base_exec_prefix,
            "paths": list(dict.fromkeys([paths["purelib"], paths["platlib"]]))}
