import sys

import pytest

from orchestration.crane.scenarios import ROLES
from tests.helpers.repo import ROOT
from tests.sweep.helpers import write_sweep


@pytest.fixture(scope="session", autouse=True)
def checkout_on_path():
    """The Dask workers import the worker functions the tests inject (``tests.sweep.crashing``)
    by their module; local workers start with this process's ``sys.path``, which must hold the
    checkout for that (pytest puts it there; this makes sure)."""
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))


@pytest.fixture(scope="session")
def fmus(build):
    """{role: path} of the freshly built FMUs."""
    return {role: build(role) for role in ROLES}


@pytest.fixture
def sweep_file(tmp_path, fmus):
    """``sweep_file(body, name=...)`` -> path of a sweep file (see ``helpers.write_sweep``)."""
    def write(body: str, **kw):
        return write_sweep(tmp_path, fmus, body, **kw)
    return write
