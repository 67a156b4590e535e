"""``crane --version``: the installed distribution's version, from its metadata."""
from __future__ import annotations

from importlib import metadata

__all__ = ["DISTRIBUTION", "package_version", "version_text"]

#: the distribution that installs the ``crane`` command
DISTRIBUTION = "crane-cosim"


def package_version() -> str:
    """The installed version of :data:`DISTRIBUTION` (``"unknown"`` when it is not installed)."""
    try:
        return metadata.version(DISTRIBUTION)
    except metadata.PackageNotFoundError:
        return "unknown"


def version_text() -> str:
    """``crane 0.1.0 (crane-cosim)``: what ``crane --version`` prints."""
    version = package_version()
    if version == "unknown":
        return f"crane: version unknown ({DISTRIBUTION} is not installed; pip install -e . installs it)"
    return f"crane {version} ({DISTRIBUTION})"
