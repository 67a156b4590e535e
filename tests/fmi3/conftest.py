"""The FMI 3.0 builds, made once per test session beside the FMI 2.0 ones."""
from pathlib import Path

import pytest

from orchestration.build.fmus3 import build_fmu3
from orchestration.crane.fmus import CATALOGUE


@pytest.fixture(scope="session")
def build3(fmu_dir):
    """``build3(key)`` -> path of the freshly built FMI 3.0 FMU of that catalogue entry (cached per session)."""
    cache: dict[str, Path] = {}

    def _build(key: str) -> Path:
        if key not in cache:
            cache[key] = build_fmu3(CATALOGUE[key], fmu_dir)
        return cache[key]

    return _build


@pytest.fixture(scope="session")
def fmus3(build3):
    """{role: path} of the FMI 3.0 builds of the paper's three roles."""
    from orchestration.crane.scenarios import ROLES

    return {role: build3(role) for role in ROLES}
