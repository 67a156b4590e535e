"""The FMI 3.0 adaptor of the project's slaves, shipped inside every FMI 3.0 build.

Its content is identical in every FMI 3.0 FMU (pythonfmu FMUs share one ``sys.modules`` per
process, as :mod:`cranefmi` explains); the FMI 2.0 FMUs do not ship it, so they do not need
pythonfmu3.
"""
from cranefmi3.table import Fmi3Table, complete_fmi3_description, instantiation_token, pythonfmu3_variable

__all__ = ["Fmi3Table", "instantiation_token", "pythonfmu3_variable", "complete_fmi3_description"]
