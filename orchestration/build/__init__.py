"""Development time only: the project's FMUs and the third-party examples built, the docs' tables.

* :mod:`.fmus`: every FMU of the catalogue built from its package (:func:`build_all`);
* :mod:`.fmus3`: the FMI 3.0 builds of the same FMUs with pythonfmu3 (:func:`build_all3`),
  with their status shim (:mod:`.shim3`);
* :mod:`.examples`: the plain pythonfmu scripts of ``examples/`` built as their authors would;
* :mod:`.docs`: the generated tables of the Markdown files.

Nothing a run needs imports this package (an import-linter contract says so).
"""
from orchestration.build.examples import EXAMPLES, build_example, build_examples
from orchestration.build.fmus import BuildError, build_all, build_fmu
from orchestration.build.fmus3 import build_all3, build_fmu3

__all__ = ["build_all", "build_fmu", "build_all3", "build_fmu3", "BuildError", "EXAMPLES", "build_example", "build_examples"]
