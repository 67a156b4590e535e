"""The project's tools on the FMI 3.0 builds: an SSP of them, a sweep whose [fmus] names them, and
the strategy benchmark on a folder of them give the FMI 2.0 builds' numbers, bit for bit."""
import zipfile

from fmpy import read_model_description

from orchestration.crane.fmus import CATALOGUE
from orchestration.studies import benchmark
from orchestration.studies.sweep import execute, load_sweep_file, make_tasks
from tests.helpers.cli import crane
from tests.sweep.helpers import write_sweep


def _export_and_run(tmp_path, name, *system):
    """(SSP path, results.csv text of ``crane run --ssp``) of the system ``crane export-ssp`` exports."""
    ssp = tmp_path / f"{name}.ssp"
    code, _out, err = crane("export-ssp", "--stop-time", "3", "--out", ssp, *system)
    assert code == 0, err
    code, _out, err = crane("run", "--ssp", ssp, "--no-figures", "--out", tmp_path / name)
    assert code == 0, err
    return ssp, (tmp_path / name / "results.csv").read_text()


def test_an_ssp_of_fmi3_fmus_runs_as_the_fmi2_one(fmus, fmus3, tmp_path):
    ssp3, rows3 = _export_and_run(tmp_path, "fmi3", "--fmu-dir", fmus3["plant"].parent)
    ssp2, rows2 = _export_and_run(tmp_path, "fmi2", "--fmu-dir", fmus["plant"].parent)
    mixed, rows_mixed = _export_and_run(tmp_path, "mixed", "--fmu-dir", fmus["plant"].parent,
                                        "--controller", fmus3["controller"])
    with zipfile.ZipFile(ssp3) as z:
        inside = sorted(n for n in z.namelist() if n.endswith(".fmu"))
        assert inside == sorted(f"resources/{p.name}" for p in fmus3.values())
        for role, path in fmus3.items():
            assert z.read(f"resources/{path.name}") == path.read_bytes(), role   # the FMI 3.0 build itself
    direct = tmp_path / "direct"
    code, _out, err = crane("run", "--stop-time", "3", "--no-figures", "--out", direct,
                            "--fmu-dir", fmus3["plant"].parent)
    assert code == 0, err
    assert rows3 == (direct / "results.csv").read_text()
    assert rows3 == rows2 == rows_mixed
    assert len(rows3.splitlines()) == 302                                # header, row 0 and 300 steps
    with zipfile.ZipFile(mixed) as z:
        assert z.read(f"resources/{fmus3['controller'].name}") == fmus3["controller"].read_bytes()


BODY = """
name = "versions"
runs = 4
seed = 5
[distributions]
"plant.m" = { uniform = [0.4, 1.6] }
"plant.alpha*" = { scale = [0.5, 1.5] }
"plant.encoder_noise" = { uniform = [0, 2] }
"""


def test_a_sweep_of_fmi3_fmus_gives_the_fmi2_runs(fmus, fmus3, tmp_path):
    rows = {}
    for version, chosen in (("fmi2", fmus), ("fmi3", fmus3)):
        folder = tmp_path / version
        folder.mkdir()
        spec = load_sweep_file(write_sweep(folder, chosen, BODY))
        assert spec.base.components == {role: path.resolve() for role, path in chosen.items()}
        result = execute(make_tasks(spec), workers=1)
        rows[version] = [r.without_timing() for r in result.rows]
    assert [r.status for r in rows["fmi3"]] == ["complete"] * 4
    assert rows["fmi3"] == rows["fmi2"]


def test_the_benchmark_on_a_folder_of_fmi3_builds_gives_the_fmi2_table(build, build3, tmp_path):
    for key in benchmark.FMU_KEYS:
        build(key), build3(key)
    fmi3 = build3(benchmark.FMU_KEYS[0]).parent
    assert all(read_model_description(str(fmi3 / CATALOGUE[k].file_name)).fmiVersion == "3.0"
               for k in benchmark.FMU_KEYS)
    tables = {}
    for version, folder in (("fmi2", fmi3.parent), ("fmi3", fmi3)):
        out = tmp_path / version
        code, _out, err = crane("benchmark", "--fmu-dir", folder, "--strategies", "paper-III,ZV-fixed,LQR",
                                "--points", "2", "--workers", "1", "--no-figures", "--out", out, timeout=600)
        assert code == 0, err
        tables[version] = ((out / "benchmark.csv").read_text(), (out / "robustness.csv").read_text())
    assert tables["fmi3"] == tables["fmi2"]
    assert len(tables["fmi3"][0].splitlines()) == 4
