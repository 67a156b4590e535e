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
    """``build(key)`` -> path of the freshly built FMU of that catalogue entry (cached per session).

    The keys are those of :data:`orchestration.crane.fmus.CATALOGUE` (``tests.helpers.catalogue.KEYS``):
    a suite parametrized over them covers every FMU the build makes.
    """
    cache = {}

    def _build(key: str) -> Path:
        if key not in cache:
            cache[key] = build_fmu(CATALOGUE[key], fmu_dir)
        return cache[key]

    return _build


@pytest.fixture
def instances(build):
    """``instances(key, name)`` -> a fresh FmuInstance of that catalogue entry's FMU, closed after the test."""
    from orchestration.cosim.fmu import FmuInstance

    made = []

    def make(key: str, name: str = "instance"):
        inst = FmuInstance(build(key), name)
        made.append(inst)
        return inst

    yield make
    for inst in made:
        inst.close()


@pytest.fixture(scope="session")
def fmus(build):
    """{role: path} of the freshly built FMUs of the paper's three roles (planner, controller, plant)."""
    from orchestration.crane.scenarios import ROLES

    return {role: build(role) for role in ROLES}
