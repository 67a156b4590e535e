"""The master's recording: streamed windows equal the in-memory run, time grid exact."""
from dataclasses import replace

import numpy as np
import pytest

from orchestration.cosim.master import Master
from orchestration.crane.scenarios import paper_case
from orchestration.store.folder import CsvSink, read_csv


@pytest.fixture(scope="module")
def reference(fmus):
    cfg = paper_case("fast", "III", fmus=fmus)
    cfg.stop_when, cfg.stop_time = None, 6.0
    return cfg, Master(cfg).run()


@pytest.mark.parametrize("window", [1, 7, 100, 600])
def test_streamed_windows_equal_the_in_memory_run(reference, window):
    cfg, full = reference
    blocks = []
    streamed = Master(cfg).run(sink=lambda first, cols, data: blocks.append((first, cols, data.copy())),
                               window=window)
    assert streamed.data.shape[0] == 0 and streamed.steps == full.steps
    firsts = [b[0] for b in blocks]
    assert firsts[0] == 0 and all(b - a == len(blocks[i][2]) for i, (a, b) in enumerate(zip(firsts, firsts[1:])))
    assert blocks[0][1] == full.columns
    assert np.array_equal(np.vstack([b[2] for b in blocks]), full.data)


def test_csv_sink_writes_the_same_results(reference, tmp_path):
    cfg, full = reference
    sink = CsvSink(tmp_path / "results.csv", cfg.step_size)
    Master(cfg).run(sink=sink, window=250)
    assert not (tmp_path / "results.csv").exists()          # not before finish()
    back = read_csv(sink.finish())
    assert back.columns == full.columns
    np.testing.assert_array_equal(back.data, full.data)
    np.testing.assert_array_equal(back.time, full.time)


def test_time_grid_is_exact(reference):
    cfg, full = reference
    assert np.array_equal(full.time, cfg.start_time + cfg.step_size * np.arange(full.steps + 1))
    assert full.steps == 600


def test_both_masters_implement_the_engine_protocol(fmus):
    from orchestration.cosim.engine import Engine
    from orchestration.studies.experiments import make_master

    cfg = paper_case(fmus=fmus)
    ours = make_master(cfg, "fmpy")
    assert isinstance(ours, Engine) and len(ours.connections) == 21
    pytest.importorskip("libcosimpy")
    theirs = make_master(replace(cfg, coupling="jacobi"), "libcosim")
    assert isinstance(theirs, Engine) and theirs.connections == ours.connections
    assert theirs.report() == make_master(replace(cfg, coupling="jacobi"), "fmpy").report()
