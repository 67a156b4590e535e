"""Build the project's FMUs with pythonfmu.

Each FMU ships its own uniquely named package (``crane_plant_fmu``, ``controller_fmu``,
``planner_fmu``) plus ``cranefmi``, whose content is identical in every FMU: pythonfmu FMUs
loaded into one process share one ``sys.modules``.
"""
from __future__ import annotations

import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FMU_DIR = ROOT / "fmus"


@dataclass(frozen=True)
class FmuRecipe:
    """What goes into one FMU: the slave class and the package that holds it."""

    model_name: str   # modelIdentifier and .fmu file name
    package: str      # the FMU's own package (shipped whole)
    slave: str        # "module:Class" of the Fmi2Slave subclass

    def script(self) -> str:
        module, cls = self.slave.split(":")
        return f'"""pythonfmu entry point of {self.model_name}."""\nfrom {module} import {cls}  # noqa: F401\n'


RECIPES: dict[str, FmuRecipe] = {
    "plant": FmuRecipe("CranePlant", "crane_plant_fmu", "crane_plant_fmu.slave:CranePlant"),
    "controller": FmuRecipe("CraneController", "controller_fmu", "controller_fmu.slave:CraneController"),
    "planner": FmuRecipe("CranePlanner", "planner_fmu", "planner_fmu.slave:CranePlanner"),
}

SHARED_PACKAGES = ("cranefmi",)


def _copy_package(name: str, dest: Path) -> Path:
    target = dest / name
    shutil.copytree(ROOT / name, target, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    return target


def build_fmu(recipe: FmuRecipe, out_dir: Path = FMU_DIR) -> Path:
    """Build one FMU into ``out_dir`` and return its path."""
    from pythonfmu import FmuBuilder

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="crane_build_") as tmp:
        tmp = Path(tmp)
        stage = tmp / "stage"
        stage.mkdir()
        script = stage / f"{recipe.model_name}.py"
        script.write_text(recipe.script())
        files = [_copy_package(recipe.package, tmp)] + [_copy_package(p, tmp) for p in SHARED_PACKAGES]
        target = out_dir / f"{recipe.model_name}.fmu"
        partial = out_dir / f".{recipe.model_name}.fmu.part"
        FmuBuilder.build_FMU(script, dest=partial.with_suffix(".fmu"), project_files=files)
        built = partial.with_suffix(".fmu")
        built.replace(target)
    return target


def build_all(out_dir: Path = FMU_DIR, roles=None) -> list[Path]:
    """Build every FMU of the project (or those of ``roles``)."""
    if roles is None:
        roles = [r for r, rec in RECIPES.items() if (ROOT / rec.package / "slave.py").exists()]
    return [build_fmu(RECIPES[r], out_dir) for r in roles]
