"""``crane run`` on the FMI 3.0 builds: a folder of them (``--fmu-dir``), or one in place of an FMI 2.0 FMU."""
import json

from tests.helpers.cli import crane


def _run(tmp_path, name, *args) -> tuple[dict, str]:
    code, _out, err = crane("run", "--stop-time", "2", "--no-figures", "--out", tmp_path / name, *args)
    assert code == 0, err
    folder = tmp_path / name
    return json.loads((folder / "metrics.json").read_text()), (folder / "results.csv").read_text()


def test_fmi3_fmus_run_alone_or_mixed_with_the_fmi2_results(fmus, fmus3, tmp_path):
    fmi2_dir, fmi3_dir = fmus["plant"].parent, fmus3["plant"].parent
    metrics2, rows2 = _run(tmp_path, "fmi2", "--fmu-dir", fmi2_dir)
    metrics3, rows3 = _run(tmp_path, "fmi3", "--fmu-dir", fmi3_dir)
    mixed, rows_mixed = _run(tmp_path, "mixed", "--fmu-dir", fmi2_dir, "--plant", fmus3["plant"])
    assert set(metrics3["components"].values()) == {str(p) for p in fmus3.values()}
    assert mixed["components"]["plant"] == str(fmus3["plant"])
    assert mixed["components"]["controller"] == str(fmus["controller"])
    assert metrics2["steps"] == metrics3["steps"] == mixed["steps"] == 200
    assert rows3 == rows2 and rows_mixed == rows2
    assert metrics3["warnings"] == metrics2["warnings"] == []
