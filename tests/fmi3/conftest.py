"""The FMI 3.0 builds of the paper's roles (``build3`` itself is the suite-wide fixture of tests/conftest.py)."""
import pytest


@pytest.fixture(scope="session")
def fmus3(build3):
    """{role: path} of the FMI 3.0 builds of the paper's three roles."""
    from orchestration.crane.scenarios import ROLES

    return {role: build3(role) for role in ROLES}
