import pytest

from orchestration.scenarios import ROLES


@pytest.fixture(scope="session")
def fmus(build):
    """{role: path} of the freshly built FMUs."""
    return {role: build(role) for role in ROLES}
