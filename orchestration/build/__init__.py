"""Development time only: the project's FMUs and the third-party examples built, the docs' tables.

* :mod:`.fmus`: every FMU of the catalogue built from its package (:func:`build_all`);
* :mod:`.examples`: the plain pythonfmu scripts of ``examples/`` built as their authors would;
* :mod:`.docs`: the generated tables of the Markdown files.

Nothing a run needs imports this package (an import-linter contract says so).
"""
from orchestration.build.examples import EXAMPLES, build_example, build_examples
from orchestration.build.fmus import BuildError, build_all, build_fmu

__all__ = ["build_all", "build_fmu", "BuildError", "EXAMPLES", "build_example", "build_examples"]
