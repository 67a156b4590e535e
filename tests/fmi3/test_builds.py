"""Every FMI 3.0 build: valid for fmpy, where the catalogue says, and declaring what its FMI 2.0 build declares."""
import re
import zipfile

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from cranefmi3 import instantiation_token
from orchestration.crane.fmus import CATALOGUE, fmi3_dir
from tests.helpers.catalogue import KEYS, table

#: the FMI 3.0 name of each FMI 2.0 type
FMI3_TYPE = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}


@pytest.mark.parametrize("key", KEYS)
def test_fmpy_finds_no_problem(build3, key):
    assert validate_fmu(str(build3(key))) == []


@pytest.mark.parametrize("key", KEYS)
def test_it_is_in_the_fmi3_folder_under_the_fmi2_file_name(build3, fmu_dir, key):
    path = build3(key)
    assert path == fmi3_dir(fmu_dir) / CATALOGUE[key].file_name
    md = read_model_description(str(path))
    assert md.fmiVersion == "3.0"
    assert md.coSimulation.modelIdentifier == CATALOGUE[key].model_name
    with zipfile.ZipFile(path) as archive:
        names = set(archive.namelist())
    model = CATALOGUE[key].model_name
    # the status shim in front of pythonfmu3's binary, and an entry module no FMI 2.0 build has
    assert {f"binaries/x86_64-linux/{model}.so", f"binaries/x86_64-linux/{model}_pythonfmu3.so",
            f"resources/{model}_fmi3.py"} <= names


@pytest.mark.parametrize("key", KEYS)
def test_variables_units_bounds_and_descriptions_are_the_fmi2_builds(build, build3, key):
    two = {v.name: v for v in read_model_description(str(build(key))).modelVariables}
    three = {v.name: v for v in read_model_description(str(build3(key))).modelVariables}
    assert three.pop("time").causality == "independent"
    assert list(three) == list(two)
    for name, v2 in two.items():
        v3 = three[name]
        assert v3.type == FMI3_TYPE[v2.type], name
        same = ("valueReference", "causality", "variability", "initial", "description", "unit", "min", "max")
        assert [getattr(v3, a) for a in same] == [getattr(v2, a) for a in same], name
        if v2.type == "Real":
            # the FMI 3.0 build writes every digit (repr); pythonfmu's FMI 2.0 build rounds some last bits
            assert float(v3.start) == pytest.approx(float(v2.start), rel=1e-15, abs=0.0), name
        else:
            assert str(v3.start).lower() == str(v2.start).lower(), name


@pytest.mark.parametrize("key", KEYS)
def test_the_instantiation_token_comes_from_the_table(build, build3, key):
    md = read_model_description(str(build3(key)))
    assert md.instantiationToken == instantiation_token(CATALOGUE[key].model_name, table(key))
    assert md.instantiationToken.strip("{}") != read_model_description(str(build(key))).guid.strip("{}")


def test_a_changed_table_changes_the_token():
    rows = table("controller")
    assert instantiation_token("CraneController", rows) != instantiation_token("CraneController", rows[:-1])
    assert instantiation_token("CraneController", rows) == instantiation_token("CraneController", tuple(rows))


@pytest.mark.parametrize("key", KEYS)
def test_the_default_experiment_is_the_fmi2_builds(build, build3, key):
    two = read_model_description(str(build(key))).defaultExperiment
    three = read_model_description(str(build3(key))).defaultExperiment
    attributes = ("startTime", "stopTime", "stepSize", "tolerance")
    assert [getattr(three, a) for a in attributes] == [getattr(two, a) for a in attributes]


def _python_files(path) -> dict[str, bytes]:
    with zipfile.ZipFile(path) as archive:
        return {n.removeprefix("resources/"): archive.read(n) for n in archive.namelist()
                if n.startswith("resources/") and n.endswith(".py")}


def test_the_shared_packages_are_identical_in_every_build(build, build3):
    shared = ("cranefmi/", "cranefmi3/", "pythonfmu3/")
    contents = [{n: b for n, b in _python_files(build3(key)).items() if n.startswith(shared)} for key in KEYS]
    assert all(c == contents[0] for c in contents)
    assert {n.split("/")[0] for n in contents[0]} == {"cranefmi", "cranefmi3", "pythonfmu3"}
    fmi2 = {n: b for n, b in _python_files(build("plant")).items() if n.startswith("cranefmi/")}
    assert fmi2 == {n: b for n, b in contents[0].items() if n.startswith("cranefmi/")}
    assert not any(n.startswith("cranefmi3/") for n in _python_files(build("plant")))


@pytest.mark.parametrize("key", KEYS)
def test_it_ships_its_own_packages_and_the_shared_ones_only(build3, key):
    entry = CATALOGUE[key]
    tops = {n.split("/")[0].removesuffix(".py") for n in _python_files(build3(key))}
    assert tops == {entry.package, *entry.extra, "cranefmi", "cranefmi3", "pythonfmu3", f"{entry.model_name}_fmi3"}


@pytest.mark.parametrize("key", KEYS)
def test_requirements_list_what_the_code_imports_from_the_host(build3, key):
    import ast
    import sys

    sources = _python_files(build3(key))
    shipped = {n.split("/")[0].removesuffix(".py") for n in sources}
    imported = set()
    for name, text in sources.items():
        if name.startswith("pythonfmu3/"):      # pythonfmu3's builder and deploy tools are never run in the FMU
            continue
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.Import):
                imported |= {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                imported.add(node.module.split(".")[0])
    external = {m for m in imported - shipped if m not in sys.stdlib_module_names and m != "__future__"}
    with zipfile.ZipFile(build3(key)) as archive:
        listed = {re.match(r"[A-Za-z0-9][A-Za-z0-9._-]*", line).group()
                  for line in archive.read("resources/requirements.txt").decode().splitlines()
                  if line and not line.startswith("#")}
    assert "pythonfmu" in external
    assert external == listed


def test_the_build_is_reproducible(tmp_path):
    from orchestration.build.fmus3 import build_fmu3

    first = build_fmu3(CATALOGUE["planner"], tmp_path / "a")
    second = build_fmu3(CATALOGUE["planner"], tmp_path / "b")
    assert first.read_bytes() == second.read_bytes()
