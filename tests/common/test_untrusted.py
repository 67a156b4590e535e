"""User files are data: nothing in them is executed, and nothing they name escapes --out."""
import re
import zipfile

import pytest

from orchestration.cosim.errors import ConfigError
from orchestration.cosim.master import Master
from orchestration.cosim.system import safe_name
from orchestration.crane.fmus import CATALOGUE
from orchestration.crane.scenarios import load_scenario_file, paper_case
from tests.helpers.repo import ROOT

#: every package of the project: each FMU's, what the FMUs share, and the orchestration
PACKAGES = sorted({e.package for e in CATALOGUE.values()} | {"cranefmi", "cranefmi3", "orchestration"})
FORBIDDEN = re.compile(r"\beval\(|\bexec\(|\bimport pickle|\bpickle\.|yaml\.load\(|shell=True|\bmarshal\.")


def test_no_code_path_executes_or_unpickles_content():
    offenders = []
    for package in PACKAGES:
        for source in (ROOT / package).rglob("*.py"):
            for n, line in enumerate(source.read_text().splitlines(), 1):
                if FORBIDDEN.search(line):
                    offenders.append(f"{source.relative_to(ROOT)}:{n}: {line.strip()}")
    assert offenders == []


@pytest.mark.parametrize("name", ["../escape", "a/b", "..", ".hidden", "x" * 65, "", "a\\b", "/abs"])
def test_names_that_would_leave_the_output_folder_are_refused(name, tmp_path):
    with pytest.raises(ConfigError):
        safe_name(name)
    path = tmp_path / "s.toml"
    path.write_text(f"name = {name!r}\n".replace("'", '"') if '"' not in name else "name = 'x/y'\n")
    with pytest.raises(ConfigError, match="scenario name"):
        load_scenario_file(path)


def test_ordinary_names_pass():
    for name in ("fast-III", "gust_2", "run.1"):
        assert safe_name(name) == name


def test_an_fmu_with_a_climbing_entry_is_refused_before_anything_is_written(fmus, tmp_path):
    evil = tmp_path / "EvilPlant.fmu"
    with zipfile.ZipFile(fmus["plant"]) as src, zipfile.ZipFile(evil, "w") as dst:
        for item in src.infolist():
            dst.writestr(item, src.read(item))
        dst.writestr("resources/../../escaped.txt", "outside")
    master = Master(paper_case("fast", "III", fmus={**fmus, "plant": evil}))
    with pytest.raises(ConfigError, match="refusing archive entry"):
        master.run()
    assert not list(tmp_path.parent.rglob("escaped.txt"))
