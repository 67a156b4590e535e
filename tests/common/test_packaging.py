"""Rules for what every built FMU ships (pythonfmu FMUs share one sys.modules per process)."""
import zipfile
from collections import defaultdict

import pytest

from orchestration.build import RECIPES, ROOT, SHARED_PACKAGES

ROLES = list(RECIPES)


@pytest.fixture(scope="module")
def archives(build):
    out = {}
    for role in ROLES:
        with zipfile.ZipFile(build(role)) as z:
            out[role] = {n: z.read(n) for n in z.namelist() if n.startswith("resources/") and n.endswith(".py")}
    return out


def test_every_module_is_unique_to_its_fmu_or_shared_and_identical(archives):
    owners = defaultdict(dict)
    for role, files in archives.items():
        for name, content in files.items():
            owners[name][role] = content
    for name, by_role in owners.items():
        top = name.split("/")[1].removesuffix(".py")
        if len(by_role) > 1:
            assert top in SHARED_PACKAGES or top == "pythonfmu", f"{name} shipped by {sorted(by_role)}"
            assert len(set(by_role.values())) == 1, f"{name} differs between {sorted(by_role)}"


def test_each_fmu_ships_its_package_whole(archives):
    for role, files in archives.items():
        package = RECIPES[role].package
        for source in (ROOT / package).glob("*.py"):
            shipped = files.get(f"resources/{package}/{source.name}")
            assert shipped == source.read_bytes(), f"{role}: {source.name}"
