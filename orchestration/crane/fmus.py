"""The project's own FMUs: one catalogue, read by the runtime and by the builder.

Each entry names the FMU file (its modelIdentifier), the package that holds its pure core and
slave, the slave class, and any further packages it ships.  The runtime uses it to find the
FMUs of a default system; :mod:`orchestration.build` builds exactly these.

Where the FMUs are
    ``./fmus`` of the current folder, unless a caller names another folder (the command line's
    ``--fmu-dir``) or the environment variable ``CRANE_FMU_DIR`` is set.  The FMI 3.0 builds of
    the same entries are in its subfolder ``fmi3/``, under the same file names
    (:func:`fmi3_dir`): ``--fmu-dir fmus/fmi3`` runs a system of FMI 3.0 FMUs only.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Optional

__all__ = ["FmuEntry", "CATALOGUE", "ROLE_KEYS", "FMI3_FOLDER", "fmu_dir", "fmi3_dir", "fmu_path", "fmu_paths"]


@dataclass(frozen=True)
class FmuEntry:
    """One FMU of the project.

    ``model_name`` is its modelIdentifier and file name (``<model_name>.fmu``); ``package`` the
    Python package of its core and slave; ``slave`` the ``"module:Class"`` of the slave;
    ``extra`` further packages shipped inside it (``cranefmi`` is always shipped).
    """

    model_name: str
    package: str
    slave: str
    extra: tuple[str, ...] = ()

    @property
    def file_name(self) -> str:
        return f"{self.model_name}.fmu"


#: every FMU the build makes, by key; the three roles of the paper's loop come first
CATALOGUE: dict[str, FmuEntry] = {
    "plant": FmuEntry("CranePlant", "crane_plant_fmu", "crane_plant_fmu.slave:CranePlant"),
    "controller": FmuEntry("CraneController", "controller_fmu", "controller_fmu.slave:CraneController"),
    "planner": FmuEntry("CranePlanner", "planner_fmu", "planner_fmu.slave:CranePlanner"),
    # the benchmark's alternative planner and controller; the shaping planner reuses the paper
    # planner's pure core, so it ships planner_fmu too
    "shaper_planner": FmuEntry("CraneShaperPlanner", "shaper_planner_fmu",
                               "shaper_planner_fmu.slave:CraneShaperPlanner", extra=("planner_fmu",)),
    "lqr_controller": FmuEntry("CraneLqrController", "lqr_controller_fmu",
                               "lqr_controller_fmu.slave:CraneLqrController"),
}

#: the catalogue key of the project's own FMU for each role of the contract
ROLE_KEYS = {"planner": "planner", "controller": "controller", "plant": "plant"}


def fmu_dir(folder: Optional[str | Path] = None) -> Path:
    """The folder of the built FMUs: ``folder``, else ``$CRANE_FMU_DIR``, else ``./fmus``."""
    if folder is not None:
        return Path(folder)
    return Path(os.environ.get("CRANE_FMU_DIR") or "fmus")


#: the subfolder of :func:`fmu_dir` holding the FMI 3.0 builds
FMI3_FOLDER = "fmi3"


def fmi3_dir(folder: Optional[str | Path] = None) -> Path:
    """The folder of the FMI 3.0 builds: ``fmi3/`` in :func:`fmu_dir` (``folder``)."""
    return fmu_dir(folder) / FMI3_FOLDER


def fmu_path(key: str, folder: Optional[str | Path] = None) -> Path:
    """The path of catalogue entry ``key``'s FMU in :func:`fmu_dir` (``folder``)."""
    return fmu_dir(folder) / CATALOGUE[key].file_name


def fmu_paths(keys: Iterable[str], folder: Optional[str | Path] = None) -> dict[str, Path]:
    """``{key: path}`` of catalogue entries ``keys`` in :func:`fmu_dir` (``folder``)."""
    return {key: fmu_path(key, folder) for key in keys}
