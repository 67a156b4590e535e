"""Where the repository is, for tests that read its files or run commands in it."""
from pathlib import Path

#: the checkout holding ``tests/`` (the package under test may be installed elsewhere)
ROOT = Path(__file__).resolve().parents[2]
