import pytest

from tests.sweep.helpers import write_sweep


@pytest.fixture
def sweep_file(tmp_path, fmus):
    """``sweep_file(body, name=...)`` -> path of a sweep file (see ``helpers.write_sweep``)."""
    def write(body: str, **kw):
        return write_sweep(tmp_path, fmus, body, **kw)
    return write
