"""The ``crane`` command line: ``orchestration.cli.main.main`` is the entry point, ``python -m orchestration.cli`` runs it."""
from orchestration.cli.main import EXIT_FAILED, EXIT_OK, EXIT_REFUSED, make_parser

__all__ = ["make_parser", "EXIT_OK", "EXIT_FAILED", "EXIT_REFUSED"]
