"""Rules for what every built FMU ships (pythonfmu FMUs share one sys.modules per process)."""
import re
import zipfile
from collections import defaultdict

import pytest

from orchestration.build.fmus import SHARED_PACKAGES, package_folder
from orchestration.crane.fmus import CATALOGUE
from tests.helpers.catalogue import KEYS

ROLES = KEYS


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
    # a package that several FMUs ship is shared: cranefmi and pythonfmu by all, and an FMU's own
    # package by the FMUs that build on it (the shaper planner ships the planner's profiles);
    # whatever is shared must be identical, or one process would run whichever came first
    own = {CATALOGUE[role].package for role in ROLES}
    extras = {str(e) for role in ROLES for e in CATALOGUE[role].extra}
    for name, by_role in owners.items():
        top = name.split("/")[1].removesuffix(".py")
        if len(by_role) > 1:
            assert top in SHARED_PACKAGES or top == "pythonfmu" or (top in own and top in extras), \
                f"{name} shipped by {sorted(by_role)}"
            assert len(set(by_role.values())) == 1, f"{name} differs between {sorted(by_role)}"


def test_each_fmu_ships_its_package_whole(archives):
    for role, files in archives.items():
        package = CATALOGUE[role].package
        for source in package_folder(package).glob("*.py"):
            shipped = files.get(f"resources/{package}/{source.name}")
            assert shipped == source.read_bytes(), f"{role}: {source.name}"


@pytest.mark.parametrize("role", ROLES)
def test_model_description_hygiene(build, role):
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    path = build(role)
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    assert md.author and md.version and md.description and md.generationTool.startswith("crane-cosim")
    units = {u.name for u in md.unitDefinitions}
    for v in md.modelVariables:
        assert v.description, v.name
        if v.unit is not None:
            assert v.unit in units, (v.name, v.unit)
    # every input and output of a physical quantity carries a unit
    for v in md.modelVariables:
        if v.causality in ("input", "output") and v.type == "Real":
            assert v.unit, v.name


@pytest.mark.parametrize("role", ROLES)
def test_requirements_list_what_the_code_imports(build, role):
    import ast
    import sys

    with zipfile.ZipFile(build(role)) as z:
        listed = {re.match(r"[A-Za-z0-9][A-Za-z0-9._-]*", line).group()
                  for line in z.read("resources/requirements.txt").decode().splitlines()
                  if line and not line.startswith("#")}
        sources = {n: z.read(n).decode() for n in z.namelist() if n.startswith("resources/") and n.endswith(".py")}
    shipped = {n.split("/")[1].removesuffix(".py") for n in sources}
    imported = set()
    for text in sources.values():
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.Import):
                imported |= {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                imported.add(node.module.split(".")[0])
    external = {m for m in imported - shipped if m not in sys.stdlib_module_names and m != "__future__"}
    assert external == listed
    if role == "controller":
        assert "numpy" in listed       # its start-up checks compute eigenvalues


def test_build_is_reproducible(tmp_path):
    from orchestration.build.fmus import build_fmu

    for role in ROLES:
        first = build_fmu(CATALOGUE[role], tmp_path / "a")
        second = build_fmu(CATALOGUE[role], tmp_path / "b")
        assert first.read_bytes() == second.read_bytes(), role
