"""The master's recording and its observers: streamed windows equal the in-memory run, time grid
exact, every observer told of the start, the progress, each step and the end."""
import pickle
from dataclasses import replace

import numpy as np
import pytest

from orchestration.cosim import Engine, Observer, RowSink
from orchestration.cosim.errors import ConfigError, RunInterrupted, SimulationError
from orchestration.cosim.master import Master
from orchestration.crane.scenarios import paper_case
from orchestration.store.folder import CsvSink, read_csv
from orchestration.studies.experiments import make_master


@pytest.fixture(scope="module")
def reference(fmus):
    cfg = paper_case("fast", "III", fmus=fmus)
    cfg.stop_when, cfg.stop_time = None, 6.0
    return cfg, Master(cfg).run()


@pytest.mark.parametrize("window", [1, 7, 100, 600])
def test_streamed_windows_equal_the_in_memory_run(reference, window):
    cfg, full = reference
    blocks = []
    streamed = Master(cfg).run([RowSink(lambda first, cols, data: blocks.append((first, cols, data.copy())),
                                        window=window)])
    assert streamed.data.shape[0] == 0 and streamed.steps == full.steps
    firsts = [b[0] for b in blocks]
    assert firsts[0] == 0 and all(b - a == len(blocks[i][2]) for i, (a, b) in enumerate(zip(firsts, firsts[1:])))
    assert blocks[0][1] == full.columns
    assert np.array_equal(np.vstack([b[2] for b in blocks]), full.data)


def test_csv_sink_writes_the_same_results(reference, tmp_path):
    cfg, full = reference
    sink = CsvSink(tmp_path / "results.csv", cfg.step_size)
    Master(cfg).run([RowSink(sink, window=250)])
    assert not (tmp_path / "results.csv").exists()          # not before finish()
    back = read_csv(sink.finish())
    assert back.columns == full.columns
    np.testing.assert_array_equal(back.data, full.data)
    # the time as its grid point (orchestration.store.grid): t_0 + k h to the step's decimal places
    np.testing.assert_array_equal(back.time, [round(t, 2) for t in full.time.tolist()])


def test_time_grid_is_exact(reference):
    cfg, full = reference
    assert np.array_equal(full.time, cfg.start_time + cfg.step_size * np.arange(full.steps + 1))
    assert full.steps == 600


def test_both_masters_implement_the_engine_protocol(fmus):
    cfg = paper_case(fmus=fmus)
    ours = make_master(cfg, "fmpy")
    assert isinstance(ours, Engine) and len(ours.connections) == 21
    assert "plant.theta_x" in ours.columns() and "planner.finished" in ours.columns()
    pytest.importorskip("libcosimpy")
    theirs = make_master(replace(cfg, coupling="jacobi"), "libcosim")
    assert isinstance(theirs, Engine) and theirs.connections == ours.connections
    assert theirs.report() == make_master(replace(cfg, coupling="jacobi"), "fmpy").report()
    assert theirs.columns() == ours.columns()


class Log(Observer):
    """Writes down every call the master makes."""

    def __init__(self, records=False, window=None, per_step=False):
        self.records, self.window, self.per_step = records, window, per_step
        self.calls, self.run, self.rows_seen = [], None, 0

    def started(self, run):
        self.run = run
        self.calls.append(("started",))

    def rows(self, first_row, columns, data):
        assert first_row == self.rows_seen
        self.rows_seen += data.shape[0]
        self.calls.append(("rows", first_row, data.shape[0]))

    def stepped(self, k, t):
        self.calls.append(("stepped", k, t))

    def before_step(self, k):
        self.calls.append(("before", k))

    def after_step(self, k):
        self.calls.append(("after", k))

    def finished(self, results):
        self.calls.append(("finished", results.complete, results.steps))


def test_observers_hear_the_start_the_progress_each_step_and_the_end(reference):
    cfg, full = reference
    quiet, paced, recording = Log(), Log(per_step=True), Log(records=True, window=250)
    results = Master(cfg).run([quiet, paced, recording])
    # the recording observer streams the run: the results hold no rows once a window was handed over
    assert results.data.shape[0] == 0 and results.columns == full.columns and results.steps == 600
    run = quiet.run
    assert run.columns == tuple(full.columns) and run.max_steps == 600 and run.horizon == pytest.approx(6.0)
    assert quiet.calls[0] == ("started",) and quiet.calls[-1] == ("finished", True, 600)
    assert [c for c in quiet.calls if c[0] == "stepped"] == [("stepped", k, pytest.approx(k / 100))
                                                             for k in range(100, 601, 100)]
    assert [c for c in quiet.calls if c[0] in ("before", "after", "rows")] == []
    steps = [c for c in paced.calls if c[0] in ("before", "after")]
    assert steps == [(kind, k) for k in range(600) for kind in ("before", "after")]
    assert [c for c in recording.calls if c[0] == "rows"] == [("rows", 0, 251), ("rows", 251, 250),
                                                              ("rows", 501, 100)]
    # the latest row, as the run goes: the reader follows the steps across the windows
    swing = run.latest("plant.theta_x")
    assert swing() == full["plant.theta_x"][-1] and run.latest("plant.nothing") is None


def test_without_a_recording_observer_the_results_hold_every_row(reference):
    cfg, full = reference
    results = Master(cfg).run([Log(), Log(per_step=True, window=7)])
    np.testing.assert_array_equal(results.data, full.data)


def test_a_failure_reaches_the_observers_and_the_error_carries_the_partial_results(reference):
    cfg, full = reference

    class Fails(Log):
        def after_step(self, k):
            super().after_step(k)
            if k == 41:
                raise SimulationError("plant", 0.42, "fmi2DoStep", 3, "broken")

    log = Fails(per_step=True)
    with pytest.raises(SimulationError) as err:
        Master(cfg).run([log])
    assert log.calls[-1] == ("finished", False, 42)
    partial = err.value.results
    assert partial is not None and not partial.complete and partial.steps == 42 and not err.value.during_startup
    np.testing.assert_array_equal(partial.data, full.data[:43])
    assert str(err.value) == "plant failed at t = 0.42 s (fmi2DoStep -> error): broken"


def test_errors_keep_their_fields_through_a_copy_and_a_pickle(reference):
    cfg, full = reference
    err = SimulationError("plant", 1.5, "fmi2DoStep", 3, "broken").carrying(full, during_startup=True)
    back = pickle.loads(pickle.dumps(err))
    assert str(back) == str(err) == "plant failed at t = 1.50 s (fmi2DoStep -> error): broken"
    assert (back.component, back.time, back.status, back.log, back.during_startup) == ("plant", 1.5, 3, "broken", True)
    np.testing.assert_array_equal(back.results.data, full.data)
    stop = pickle.loads(pickle.dumps(RunInterrupted(2.0, 15)))
    assert str(stop) == "interrupted at t = 2.00 s" and stop.exit_code == 143 and stop.results is None
    assert pickle.loads(pickle.dumps(ConfigError(["a", "b"]))).problems == ["a", "b"]


def test_a_window_below_one_step_is_refused(reference):
    cfg, _ = reference
    with pytest.raises(ValueError, match="at least one step"):
        Master(cfg).run([Log(records=True, window=0)])


def test_libcosim_hands_its_rows_to_the_observers_at_the_end(fmus):
    pytest.importorskip("libcosimpy")
    cfg = replace(paper_case(fmus=fmus, coupling="jacobi"), stop_time=2.0, stop_when=None)
    full = make_master(cfg, "libcosim").run()
    recording, quiet = Log(records=True, window=50), Log()
    streamed = make_master(cfg, "libcosim").run([recording, quiet])
    assert streamed.data.shape[0] == 0 and streamed.columns == full.columns and streamed.steps == 200
    assert [c for c in recording.calls if c[0] == "rows"] == [("rows", 0, 201)]      # all of them, at the end
    assert quiet.run.columns == tuple(full.columns) and quiet.run.latest("plant.theta_x") is None
    assert quiet.calls[0] == ("started",) and quiet.calls[-1] == ("finished", True, 200)
    assert [c[1] for c in quiet.calls if c[0] == "stepped"] == [100, 200]
    with pytest.raises(ConfigError, match="cannot call an observer around every step"):
        make_master(cfg, "libcosim").run([Log(per_step=True)])
