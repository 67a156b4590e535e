"""Build the FMI 3.0 co-simulation FMUs of the catalogue with pythonfmu3.

Every entry of :data:`orchestration.crane.fmus.CATALOGUE` is built a second time, from the
same package, the same variable table and the same slave: the entry script defines the FMI 3.0
slave as the FMI 2.0 slave class with :class:`cranefmi3.Fmi3Table` in front and
pythonfmu3's ``Fmi3Slave`` behind (pythonfmu3's binary finds the class by that base), so no
law, name or check is written again.  The FMUs go to ``<fmu dir>/fmi3/``, under the same file
names as the FMI 2.0 builds (:func:`orchestration.crane.fmus.fmi3_dir`).

What differs from an FMI 2.0 FMU, and why:

* the entry module is ``<model>_fmi3``: pythonfmu FMUs of both versions loaded into one
  process share one ``sys.modules``, where the FMI 2.0 entry module ``<model>`` may already be;
* the modelIdentifier stays the model's name (the binary is ``binaries/x86_64-linux/<model>.so``):
  the status shim (:mod:`orchestration.build.shim3`), with pythonfmu3's binary behind it;
* it ships :mod:`cranefmi3` (the adaptor, identical in every FMI 3.0 FMU) besides the FMI 2.0
  build's packages, and pythonfmu3's Python files (its builder's doing);
* requirements.txt names pythonfmu, which the shared slave imports and this FMU does not ship
  (pythonfmu3 ships its own Python files inside the FMU);
* like the FMI 2.0 build, it records the Python it was built with (``resources/python_runtime.txt``),
  which the status shim starts in a host that has no Python.
"""
from __future__ import annotations

import importlib
import os
import sys
import tempfile
import zipfile
from pathlib import Path
from typing import Iterable, Optional
from xml.etree import ElementTree

import pythonfmu3
from pythonfmu3.builder import FmuBuilder as Fmu3Builder

from orchestration.build.fmus import (
    PYTHON_RECORD,
    ZIP_DATE,
    BuildError,
    _copy_package,
    _normalized,
    declared_requirements,
    imported_distributions,
    package_folder,
    packages,
    python_record_text,
)
from orchestration.build.shim3 import ShimError, compile_shim3
from orchestration.crane.fmus import CATALOGUE, FmuEntry, fmi3_dir

__all__ = ["ENTRY_SUFFIX", "FMI3_PACKAGES", "entry_script3", "packages3", "requirements_text3", "build_fmu3",
           "build_all3"]

#: the entry module of an FMI 3.0 build is ``<model name><ENTRY_SUFFIX>``
ENTRY_SUFFIX = "_fmi3"
_PLATFORM = "x86_64-linux"
#: shipped in every FMI 3.0 build besides what the FMI 2.0 build ships (identical in each)
FMI3_PACKAGES = ("cranefmi3",)


def packages3(entry: FmuEntry) -> list[Path]:
    """The package folders one FMI 3.0 FMU ships: the FMI 2.0 build's and :data:`FMI3_PACKAGES`."""
    return packages(entry) + [package_folder(p) for p in FMI3_PACKAGES]


def entry_script3(entry: FmuEntry) -> str:
    """The pythonfmu3 entry script of one FMU: the FMI 3.0 class made of its FMI 2.0 slave.

    pythonfmu3 0.3.4's binary dereferences a missing module when the entry script fails to
    import (a host without numpy, another version of the shared packages already imported):
    the host crashes.  So the script imports nothing of the FMU unguarded; where an import fails,
    the class is still defined and refuses to be instantiated, which the binary reports as a
    failed instantiation with the import's message.
    """
    module, cls = entry.slave.split(":")
    return (f'"""pythonfmu3 entry point of {entry.model_name} (FMI 3.0)."""\n'
            "from pythonfmu3 import Fmi3Slave\n\n"
            "try:\n"
            "    from cranefmi3 import Fmi3Table\n"
            f"    from {module} import {cls} as _Fmi2Slave\n"
            "except Exception as _error:  # (see orchestration.build.fmus3.entry_script3)\n"
            f'    _REASON = f"{entry.model_name} cannot start: {{type(_error).__name__}}: {{_error}}"\n\n'
            "    class Fmi3Table:\n"
            "        def __init__(self, **kwargs):\n"
            "            raise ImportError(_REASON)\n\n"
            "    class _Fmi2Slave:\n"
            "        pass\n\n\n"
            f"class {entry.model_name}(Fmi3Table, _Fmi2Slave, Fmi3Slave):\n"
            f'    """{entry.model_name} as an FMI 3.0 co-simulation FMU: the FMI 2.0 slave behind '
            'cranefmi3.Fmi3Table."""\n')


def requirements_text3(shipped: list[Path]) -> str:
    """requirements.txt of an FMI 3.0 FMU: what its code imports from the host, with the project's pins."""
    declared = declared_requirements()
    dists = set(imported_distributions(shipped).values()) | {"pythonfmu"}
    dists = {d for d in dists if _normalized(d) != "pythonfmu3"}     # shipped inside the FMU
    lines = ["# Python packages the FMU's code imports from the host environment",
             "# (the FMU embeds no interpreter: it runs in the importing process's Python)"]
    lines += [declared.get(_normalized(d), d) for d in sorted(dists, key=str.lower)]
    return "\n".join(lines) + "\n"


def build_fmu3(recipe: FmuEntry, out_dir: Optional[Path] = None) -> Path:
    """Build the FMI 3.0 FMU of one catalogue entry into ``fmi3_dir(out_dir)``; returns its path."""
    if not Fmu3Builder.has_binary():
        raise BuildError(f"pythonfmu3 at {Path(pythonfmu3.__file__).parent} has no binary for this platform")
    # imported now from where they live: pythonfmu3's builder puts its staging folder first on sys.path
    importlib.import_module("cranefmi3")
    importlib.import_module(recipe.slave.split(":")[0])
    target_dir = fmi3_dir(out_dir)
    target_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="crane_build3_") as tmp_name:
        tmp = Path(tmp_name)
        stage = tmp / "stage"
        stage.mkdir()
        script = stage / f"{recipe.model_name}{ENTRY_SUFFIX}.py"
        script.write_text(entry_script3(recipe))
        shipped = packages3(recipe)
        files = [_copy_package(p, tmp) for p in shipped]
        (stage / "requirements.txt").write_text(requirements_text3(shipped))
        files.append(stage / "requirements.txt")
        # the Python this build ran in, which the status shim starts in a host without one
        (stage / PYTHON_RECORD).write_bytes(os.fsencode(python_record_text()))
        files.append(stage / PYTHON_RECORD)
        raw = Fmu3Builder.build_FMU(script, dest=tmp / "raw", project_files=files)
        if raw.name != recipe.file_name:
            raise BuildError(f"pythonfmu3 built {raw.name}, not {recipe.file_name}: the slave's model name differs")
        partial = target_dir / f".{recipe.file_name}.part"
        _finish_archive3(raw, partial, recipe.model_name, tmp)
        target = target_dir / recipe.file_name
        partial.replace(target)
    return target


def _finish_archive3(raw: Path, dest: Path, model_name: str, work: Path) -> None:
    """Rewrite pythonfmu3's archive: the shim in front of the Linux binary, entries sorted, fixed dates."""
    linux_binary = f"binaries/{_PLATFORM}/{model_name}.so"
    inner_name = f"{model_name}_pythonfmu3.so"
    with zipfile.ZipFile(raw) as src:
        entries = {info.filename: src.read(info) for info in src.infolist() if not info.is_dir()}
    if linux_binary in entries and sys.platform.startswith("linux"):
        entries[f"binaries/{_PLATFORM}/{inner_name}"] = entries.pop(linux_binary)
        try:
            time_vr = _independent_vr(entries["modelDescription.xml"])
            entries[linux_binary] = compile_shim3(model_name, inner_name, time_vr, work, PYTHON_RECORD).read_bytes()
        except ShimError as err:
            raise BuildError(str(err)) from None
    with zipfile.ZipFile(dest, "w", compression=zipfile.ZIP_DEFLATED) as out:
        for name in sorted(entries):
            info = zipfile.ZipInfo(name, date_time=ZIP_DATE)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            out.writestr(info, entries[name])


def _independent_vr(model_description: bytes) -> int:
    """The value reference of the independent variable of a model description."""
    found = [v.get("valueReference") for v in ElementTree.fromstring(model_description).iterfind("ModelVariables/*")
             if v.get("causality") == "independent"]
    if len(found) != 1 or found[0] is None:
        raise BuildError("the model description does not declare exactly one independent variable")
    return int(found[0])


def build_all3(out_dir: Optional[Path] = None, keys: Optional[Iterable[str]] = None) -> list[Path]:
    """Build the FMI 3.0 FMU of every catalogue entry (or those of ``keys``) into ``fmi3_dir(out_dir)``."""
    keys = list(CATALOGUE) if keys is None else keys
    return [build_fmu3(CATALOGUE[k], out_dir) for k in keys]
