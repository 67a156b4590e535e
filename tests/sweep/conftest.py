import pytest

from orchestration.scenarios import ROLES
from tests.sweep.helpers import write_sweep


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
