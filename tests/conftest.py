"""Shared fixtures: the FMUs are built once per test session from the working tree."""
from pathlib import Path

import pytest

from orchestration.build.fmus import build_fmu
from orchestration.build.fmus3 import build_fmu3
from orchestration.crane.fmus import CATALOGUE

#: the FMI versions every FMU is built for, as the ids of the suites run over both catalogues
VERSIONS = ("fmi2", "fmi3")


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


@pytest.fixture(scope="session")
def build3(fmu_dir):
    """``build3(key)`` -> path of the freshly built FMI 3.0 FMU of that catalogue entry (cached per session).

    The FMI 3.0 builds go to ``fmi3/`` beside the FMI 2.0 ones, under the same file names.
    """
    cache: dict[str, Path] = {}

    def _build(key: str) -> Path:
        if key not in cache:
            cache[key] = build_fmu3(CATALOGUE[key], fmu_dir)
        return cache[key]

    return _build


@pytest.fixture(scope="session", params=VERSIONS)
def build_each(request, build, build3):
    """``build`` for the FMI 2.0 catalogue, then ``build3`` for the FMI 3.0 one: a suite that takes
    this fixture (or :func:`instances_each`) runs over every FMU the build makes, in both versions."""
    return build if request.param == "fmi2" else build3


@pytest.fixture
def instances_each(build_each):
    """:func:`instances` of the catalogue of :func:`build_each` (FMI 2.0, then FMI 3.0)."""
    from orchestration.cosim.fmu import FmuInstance

    made = []

    def make(key: str, name: str = "instance"):
        inst = FmuInstance(build_each(key), name)
        made.append(inst)
        return inst

    yield make
    for inst in made:
        inst.close()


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
