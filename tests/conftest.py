"""Shared fixtures: the FMUs are built once per test session from the working tree."""
from pathlib import Path

import pytest

from orchestration.build.fmus import build_fmu
from orchestration.crane.fmus import CATALOGUE


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("fmus")


@pytest.fixture(scope="session")
def build(fmu_dir):
    """``build(role)`` -> path of the freshly built FMU of that role (cached per session)."""
    cache = {}

    def _build(role: str) -> Path:
        if role not in cache:
            cache[role] = build_fmu(CATALOGUE[role], fmu_dir)
        return cache[role]

    return _build


@pytest.fixture
def instances(build):
    """``instances(role, name)`` -> a fresh FmuInstance of that role's FMU, closed after the test."""
    from orchestration.cosim.fmu import FmuInstance

    made = []

    def make(role: str, name: str = "instance"):
        inst = FmuInstance(build(role), name)
        made.append(inst)
        return inst

    yield make
    for inst in made:
        inst.close()


@pytest.fixture(scope="session")
def fmus(build):
    """{role: path} of the freshly built FMUs of the three roles."""
    from orchestration.crane.scenarios import ROLES

    return {role: build(role) for role in ROLES}
