"""FMI plumbing shared by the project's three FMUs.

This package is shipped, with identical content, inside every FMU the project
builds.  pythonfmu FMUs share one interpreter (and one ``sys.modules``) per host
process, so a shared module must be byte-identical in every FMU; everything that
differs between FMUs lives in the FMU's own uniquely named package.

``cranefmi.variables`` and ``cranefmi.units`` are pure Python; only
``cranefmi.slave`` imports pythonfmu.
"""

__version__ = "0.1.0"
