"""Build the third-party examples of ``examples/`` into FMUs, the way their authors would.

Each example is one plain pythonfmu script (FMI 2.0) or pythonfmu3 script (FMI 3.0) that
imports nothing from this project.  It is built with that package's own ``FmuBuilder.build_FMU``
and nothing else: no status shim, no model-description extensions, no reproducible-archive
post-processing.  So the FMUs are
what an outsider hands over, and ``crane run`` has to take them as they are.
"""
from __future__ import annotations

import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

# Imported now, while ``pythonfmu`` still resolves to the installed package (see ``build``).
import pythonfmu
import pythonfmu3
from pythonfmu import FmuBuilder
from pythonfmu3.builder import FmuBuilder as Fmu3Builder

from orchestration.build.fmus import BuildError
from orchestration.crane.fmus import fmu_dir
from orchestration.store.files import commit

__all__ = ["EXAMPLES_DIR", "Example", "EXAMPLES", "example_fmu_dir", "build_example", "build_examples"]

#: the examples' folder of the checkout (the examples are built at development time only)
EXAMPLES_DIR = Path(__file__).resolve().parents[2] / "examples"


def example_fmu_dir() -> Path:
    """Where the example FMUs go by default: ``examples/`` of :func:`~orchestration.crane.fmus.fmu_dir`."""
    return fmu_dir() / "examples"


@dataclass(frozen=True)
class Example:
    """One example: its folder under ``examples/``, its script (= model name) and its FMI version
    (``"2.0"``: a pythonfmu script; ``"3.0"``: a pythonfmu3 script)."""

    folder: str
    model_name: str
    fmi_version: str = "2.0"

    @property
    def script(self) -> Path:
        return EXAMPLES_DIR / self.folder / f"{self.model_name}.py"

    def project_files(self) -> list[Path]:
        """Further Python files of the example folder, shipped beside the script (none so far)."""
        return sorted(p for p in self.script.parent.glob("*.py") if p != self.script)


EXAMPLES: tuple[Example, ...] = (
    Example("pd_controller", "PDController"),
    Example("zv_planner", "ZVPlanner"),
    Example("renamed_controller", "RenamedController"),
    Example("pd_controller3", "PDController3", fmi_version="3.0"),
)


def build_example(example: Example, out_dir: Optional[Path] = None) -> Path:
    """Build one example into ``out_dir / <model name>.fmu`` (default :func:`example_fmu_dir`) and
    return its path."""
    builder, package = (Fmu3Builder, pythonfmu3) if example.fmi_version == "3.0" else (FmuBuilder, pythonfmu)
    if not builder.has_binary():
        raise BuildError(f"{package.__name__} at {Path(package.__file__).parent} has no binary for this platform")
    script = example.script
    if not script.is_file():
        raise BuildError(f"example script {script} does not exist")
    out_dir = Path(out_dir) if out_dir is not None else example_fmu_dir()
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / f"{example.model_name}.fmu"
    # pythonfmu imports the script as a top-level module named after it, and leaves its folder
    # on sys.path: undo both, so that building leaves this process as it found it
    path_before = list(sys.path)
    module_before = sys.modules.get(example.model_name)
    try:
        with tempfile.TemporaryDirectory(prefix="crane_example_", dir=out_dir) as tmp:
            # (pythonfmu takes the archive's path, pythonfmu3 the folder it writes the archive into)
            dest = Path(tmp) / target.name if builder is FmuBuilder else Path(tmp)
            built = builder.build_FMU(script, dest=dest, project_files=example.project_files())
            commit(Path(built), target)
    finally:
        sys.path[:] = path_before
        if module_before is None:
            sys.modules.pop(example.model_name, None)
        else:
            sys.modules[example.model_name] = module_before
    return target


def build_examples(out_dir: Optional[Path] = None) -> list[Path]:
    """Build every example into ``out_dir`` (default :func:`example_fmu_dir`); returns the FMU paths."""
    return [build_example(example, out_dir) for example in EXAMPLES]


if __name__ == "__main__":  # pragma: no cover - convenience: python -m orchestration.build.examples
    for path in build_examples(Path(sys.argv[1]) if len(sys.argv) > 1 else None):
        print(path)
