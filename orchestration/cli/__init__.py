"""The ``crane`` command line (``orchestration.cli.main``)."""
from orchestration.cli.main import main

__all__ = ["main"]
