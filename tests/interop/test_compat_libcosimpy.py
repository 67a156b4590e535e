"""The libcosimpy workaround of ``orchestration.interop.compat_libcosimpy``: its cause is still there.

The first test fails the day libcosimpy wraps the file observer from a LogConfig itself: then
the workaround can go.  The second runs the workaround on a libcosim execution: the observer
it makes logs exactly the variables the LogConfig names.
"""
import csv

import pytest

from orchestration.interop import compat_libcosimpy as compat

pytestmark = pytest.mark.interop

libcosimpy = pytest.importorskip("libcosimpy", reason="the libcosim extra is not installed")


@pytest.fixture(autouse=True, scope="module")
def quiet():
    """libcosim's default log level prints every step's bookkeeping."""
    from libcosimpy import CosimLogging

    CosimLogging.log_output_level(CosimLogging.CosimLogLevel.WARNING)


def test_libcosimpy_still_has_no_file_observer_from_a_log_config():
    from libcosimpy.CosimObserver import CosimObserver

    assert not compat.has_file_observer_from_config(), (
        "libcosimpy now has CosimObserver.from_cfg: file_observer_from_config can call it and drop the private key")
    # what the workaround relies on instead
    assert hasattr(CosimObserver, "_CosimObserver__create_key")
    from libcosimpy._internal import libcosimc

    assert hasattr(libcosimc(), compat._CREATE_FROM_CONFIG)


def test_the_observer_logs_what_the_log_config_names(fmus, tmp_path):
    from fmpy import read_model_description
    from libcosimpy.CosimExecution import CosimExecution

    from orchestration.crane.scenarios import paper_case
    from orchestration.interop.osp import export_osp

    structure = export_osp(paper_case("fast", "III", fmus=fmus, coupling="jacobi"), tmp_path / "osp.xml")
    planner = {v.name: v for v in read_model_description(str(fmus["planner"])).modelVariables}
    wanted = ["finished", "zone"]
    config = tmp_path / "LogConfig.xml"
    config.write_text('<?xml version="1.0" encoding="UTF-8"?>\n'
                      '<configuration timestampedFilenames="false"/>\n'
                      '<simulators xmlns="http://opensimulationplatform.com/LogConfig">\n'
                      '  <simulator name="planner">\n'
                      + "".join(f'    <variable name="{name}"/>\n' for name in wanted)
                      + "  </simulator>\n</simulators>\n")
    logs = tmp_path / "logs"
    logs.mkdir()
    execution = CosimExecution.from_osp_config_file(str(structure))
    observer = compat.file_observer_from_config(logs, config)
    assert observer is not None
    assert execution.add_observer(observer)
    assert execution.step(10)
    del execution, observer          # the file observer writes its files when it is released
    assert sorted(p.name for p in logs.glob("*.csv")) == ["planner.csv"]
    with (logs / "planner.csv").open(newline="") as f:
        header, *rows = [r for r in csv.reader(f) if r]
    assert sorted(header[2:]) == sorted(wanted) and all(planner[name].causality == "output" for name in wanted), header
    assert [int(r[1]) for r in rows] == list(range(11))      # step 0 and the ten steps


def test_a_missing_log_config_is_refused_before_libcosim_sees_it(tmp_path):
    """(libcosim aborts the process on a LogConfig it cannot open.)"""
    with pytest.raises(FileNotFoundError, match="missing.xml"):
        compat.file_observer_from_config(tmp_path, tmp_path / "missing.xml")
