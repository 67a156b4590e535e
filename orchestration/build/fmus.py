"""Build the project's FMUs with pythonfmu.

Each FMU ships its own uniquely named package (``crane_plant_fmu``, ``controller_fmu``, ...,
see :data:`orchestration.crane.fmus.CATALOGUE`) plus ``cranefmi``, whose content is identical
in every FMU: pythonfmu FMUs loaded into one process share one ``sys.modules``.

Nothing here reads the checkout: the packages shipped are the ones Python imports (a checkout
or an installed copy alike), the dependency pins of ``requirements.txt`` come from the
installed distribution's metadata, and the FMUs go to ``./fmus`` of the current folder unless
a folder is named (:func:`orchestration.crane.fmus.fmu_dir`).
"""
from __future__ import annotations

import ast
import importlib.metadata
import os
import re
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path
from typing import Iterable, Optional

# Imported now, while ``pythonfmu`` still resolves to the installed package: once an FMU
# built with it is loaded in this process, its resources folder (which ships pythonfmu's
# Python files without the binaries) comes first on sys.path.
import fmpy
import pythonfmu
from pythonfmu import FmuBuilder

from cranefmi.compat_pythonfmu import entry_margin
from orchestration.crane.fmus import CATALOGUE, FmuEntry, fmu_dir
from orchestration.interop.python_runtime import host_python

SHIM_SOURCE = Path(__file__).resolve().parent / "native" / "fmi2_status_shim.c"
#: file under the FMU's resources/ recording the building Python, read by the shim
PYTHON_RECORD = "python_runtime.txt"
#: zip time stamp of every entry, so the same sources give the same archive
ZIP_DATE = (1980, 1, 1, 0, 0, 0)


class BuildError(RuntimeError):
    """An FMU could not be built."""


SHARED_PACKAGES = ("cranefmi",)


def package_folder(name: str) -> Path:
    """The folder Python would import package ``name`` from (a folder path is taken as it is).

    The import system's finders are asked, not ``sys.modules``: a module imported earlier may
    come from a build's staging folder, deleted since.
    """
    if Path(name).is_absolute():
        return Path(name)
    spec = None
    for finder in sys.meta_path:
        find = getattr(finder, "find_spec", None)
        spec = find(name, None) if find is not None else None
        if spec is not None:
            break
    locations = list(spec.submodule_search_locations or []) if spec is not None else []
    if not locations:
        raise BuildError(f"package {name} cannot be imported here: is the project installed?")
    return Path(locations[0])


def packages(entry: FmuEntry) -> list[Path]:
    """The package folders one FMU ships: its own, its extras, and ``cranefmi``."""
    return [package_folder(p) for p in (entry.package, *entry.extra, *SHARED_PACKAGES)]


def entry_script(entry: FmuEntry) -> str:
    """The pythonfmu entry script of one FMU: it imports the slave class and defines nothing.

    It keeps a margin of references to its own globals while the pythonfmu binary being
    packaged releases them (:func:`cranefmi.compat_pythonfmu.entry_margin`).
    """
    module, cls = entry.slave.split(":")
    return (f'"""pythonfmu entry point of {entry.model_name}."""\n'
            f"from {module} import {cls}  # noqa: F401\n"
            + entry_margin())


def _copy_package(source: Path, dest: Path) -> Path:
    target = dest / source.name
    shutil.copytree(source, target, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    return target


def build_fmu(recipe: FmuEntry, out_dir: Optional[Path] = None) -> Path:
    """Build one FMU into ``out_dir`` and return its path."""
    if not FmuBuilder.has_binary():
        raise BuildError(f"pythonfmu at {Path(pythonfmu.__file__).parent} has no binary for this platform")
    out_dir = fmu_dir(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="crane_build_") as tmp_name:
        tmp = Path(tmp_name)
        stage = tmp / "stage"
        stage.mkdir()
        script = stage / f"{recipe.model_name}.py"
        script.write_text(entry_script(recipe))
        files = [_copy_package(p, tmp) for p in packages(recipe)]
        target = out_dir / f"{recipe.model_name}.fmu"
        partial = out_dir / f".{recipe.model_name}.fmu.part"
        (stage / "requirements.txt").write_text(requirements_text(packages(recipe)))
        files.append(stage / "requirements.txt")
        (stage / PYTHON_RECORD).write_bytes(os.fsencode(python_record_text()))
        files.append(stage / PYTHON_RECORD)
        raw = tmp / f"{recipe.model_name}.raw.fmu"
        # the builder imports the entry script to write the model description: let it find
        # a staged package that is not importable otherwise (last, so that the others are
        # imported from where they live, not from this folder, deleted afterwards)
        sys.path.append(str(tmp))
        try:
            FmuBuilder.build_FMU(script, dest=raw, project_files=files)
        finally:
            sys.path.remove(str(tmp))
        _finish_archive(raw, partial, recipe.model_name, tmp)
        partial.replace(target)
    return target


def imported_distributions(packages: list[Path]) -> dict[str, str]:
    """``{top-level module: distribution}`` of what the shipped code imports from the host.

    Standard-library modules, the shipped packages themselves and pythonfmu (which every
    pythonfmu FMU ships) are left out.
    """
    shipped = {p.name for p in packages} | {"pythonfmu"}
    found: set[str] = set()
    for package in packages:
        for source in sorted(package.rglob("*.py")):
            for node in ast.walk(ast.parse(source.read_text(), str(source))):
                if isinstance(node, ast.Import):
                    found.update(alias.name.split(".")[0] for alias in node.names)
                elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                    found.add(node.module.split(".")[0])
    external = sorted(m for m in found if m not in shipped and m not in sys.stdlib_module_names
                      and m != "__future__")
    dists = importlib.metadata.packages_distributions()
    missing = [m for m in external if m not in dists]
    if missing:
        raise BuildError(f"the FMU's code imports {', '.join(missing)}, which no installed distribution provides")
    return {m: dists[m][0] for m in external}


def _normalized(name: str) -> str:
    """A distribution name as PEP 503 compares them."""
    return re.sub(r"[-_.]+", "-", name).lower()


def declared_requirements() -> dict[str, str]:
    """``{normalized name: requirement}`` of the project's own dependencies (extras left out).

    Read from the metadata of the installed distribution that provides ``orchestration``.
    """
    providers = importlib.metadata.packages_distributions().get("orchestration")
    if not providers:
        raise BuildError("the distribution of this project is not installed: its dependency pins are unknown")
    declared = {}
    for requirement in importlib.metadata.requires(providers[0]) or []:
        if ";" in requirement:          # an extra's, or a marker's
            continue
        name = re.match(r"[A-Za-z0-9][A-Za-z0-9._-]*", requirement)
        if name:
            declared[_normalized(name.group())] = requirement.strip()
    return declared


def requirements_text(packages: list[Path]) -> str:
    """requirements.txt of an FMU: each imported distribution with the project's pins."""
    declared = declared_requirements()
    lines = ["# Python packages the FMU's code imports from the host environment",
             "# (the FMU embeds no interpreter: it runs in the importing process's Python)"]
    for dist in sorted(set(imported_distributions(packages).values()), key=str.lower):
        lines.append(declared.get(_normalized(dist), dist))
    return "\n".join(lines) + "\n"


def python_record_text() -> str:
    """``resources/python_runtime.txt``: what the status shim needs to start Python by itself.

    ``key=value`` lines (read by ``native/fmi2_status_shim.c``): ``libpython``, ``home`` (the
    PYTHONHOME value, ``prefix`` or ``prefix:exec_prefix``) and one ``path`` per site-packages
    folder.  It depends on the machine's Python only, so builds stay reproducible.  When the
    FMU cannot start Python by itself (no shared libpython, or a path that PYTHONHOME and
    PYTHONPATH cannot carry), the record has no ``libpython`` line and a comment saying why.
    """
    py = host_python()
    lines = ["# The Python that built this FMU.  binaries/linux64/*.so loads it when the importing",
             "# process has no Python of its own (a process that has one is left alone): libpython",
             "# with RTLD_GLOBAL, the interpreter started with home as PYTHONHOME and the path",
             "# folders appended to PYTHONPATH.  Another machine needs a Python of this minor",
             "# version with resources/requirements.txt installed, named in LD_PRELOAD and",
             "# PYTHONPATH, or the FMU rebuilt there.",
             f"version={py['version']}"]
    values = [py["libpython"] or "", py["prefix"], py["exec_prefix"], *py["paths"]]
    # PYTHONHOME and PYTHONPATH separate their entries with ':'; a record line ends at a newline
    unrecordable = [v for v in values if any(c in v for c in ":\r\n")]
    if unrecordable:
        lines.append(f"# not self-starting: these paths cannot be passed on: {unrecordable!r}")
        return "\n".join(lines) + "\n"
    if py["libpython"]:
        lines.append(f"libpython={py['libpython']}")
    else:
        lines.append("# not self-starting: this Python has no shared libpython (built without --enable-shared)")
    home = py["prefix"] if py["exec_prefix"] == py["prefix"] else f"{py['prefix']}:{py['exec_prefix']}"
    lines.append(f"home={home}")
    lines += [f"path={p}" for p in py["paths"]]
    return "\n".join(lines) + "\n"


def _compile_shim(model_name: str, inner_name: str, work: Path) -> Path:
    """Compile the fmi2Error status shim for Linux (see ``native/fmi2_status_shim.c``)."""
    headers = Path(fmpy.__file__).parent / "c-code"
    out = work / f"{model_name}.so"
    cc = os.environ.get("CC", "cc")
    cmd = [cc, "-shared", "-fPIC", "-O2", "-std=c99", f"-I{headers}",
           f'-DINNER_LIBRARY="{inner_name}"', f'-DPYTHON_RECORD="{PYTHON_RECORD}"',
           str(SHIM_SOURCE), "-o", str(out), "-ldl", "-lpthread"]
    try:
        subprocess.run(cmd, check=True, capture_output=True, text=True)
    except FileNotFoundError:
        raise BuildError(f"C compiler {cc!r} not found; it is needed for the Linux binary of {model_name}") from None
    except subprocess.CalledProcessError as err:
        raise BuildError(f"compiling the status shim of {model_name} failed: {err.stderr.strip()}") from None
    return out


def _finish_archive(raw: Path, dest: Path, model_name: str, work: Path) -> None:
    """Rewrite pythonfmu's archive: shim in front of the Linux binary, entries sorted, fixed dates."""
    linux_binary = f"binaries/linux64/{model_name}.so"
    inner_name = f"{model_name}_pythonfmu.so"
    with zipfile.ZipFile(raw) as src:
        entries = {info.filename: src.read(info) for info in src.infolist() if not info.is_dir()}
    if linux_binary in entries and sys.platform.startswith("linux"):
        entries[f"binaries/linux64/{inner_name}"] = entries.pop(linux_binary)
        entries[linux_binary] = _compile_shim(model_name, inner_name, work).read_bytes()
    with zipfile.ZipFile(dest, "w", compression=zipfile.ZIP_DEFLATED) as out:
        for name in sorted(entries):
            info = zipfile.ZipInfo(name, date_time=ZIP_DATE)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            out.writestr(info, entries[name])


def build_all(out_dir: Optional[Path] = None, keys: Optional[Iterable[str]] = None) -> list[Path]:
    """Build every FMU of the catalogue (or those of ``keys``) into ``out_dir`` (default ./fmus)."""
    keys = list(CATALOGUE) if keys is None else keys
    return [build_fmu(CATALOGUE[k], out_dir) for k in keys]
