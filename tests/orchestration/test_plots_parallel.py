"""The figures drawn side by side in forked workers (``orchestration.viz.parallel``): the same
files as drawn in one process, in the same order; an error or a Ctrl-C ends every worker and
leaves no staged file behind; where forking is not possible, or for one figure, the figures are
drawn in the calling process."""
import multiprocessing
import os
import signal
import threading
import time

import pytest

from orchestration.cosim.master import Master
from orchestration.crane.scenarios import paper_case
from orchestration.store import folder as output
from orchestration.store.recorder import Recorder
from orchestration.viz import parallel, plots
from tests.helpers.results import ESTIMATES, record, results

#: the check itself, before the fixture below replaces it
REAL_OTHER_THREADS = parallel._other_threads


@pytest.fixture(autouse=True)
def only_this_tests_threads(monkeypatch):
    """Threads that earlier tests of the session left idle (a thread pool not shut down, say) are
    not this module's to count: each test sees only the threads it starts itself."""
    before = {t.ident for t in threading.enumerate()}
    monkeypatch.setattr(parallel, "_other_threads",
                        lambda: any(t.ident not in before for t in threading.enumerate() if t.is_alive()))


def test_another_thread_is_seen_by_the_real_check():
    release = threading.Event()
    other = threading.Thread(target=release.wait)
    other.start()
    try:
        assert REAL_OTHER_THREADS()
    finally:
        release.set()
        other.join()


def staged_bytes(staged):
    return {final.name: tmp.read_bytes() for final, tmp in staged.items()}


def leftovers(folder):
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


def test_a_crane_runs_figures_are_the_same_bytes_drawn_serially_or_side_by_side(fmus, tmp_path):
    cfg = paper_case("fast", "III", fmus=fmus)
    rec = Recorder(tmp_path / output.RESULTS, cfg.step_size)
    run = Master(cfg).run([rec])
    rec.finish()
    shown = rec.figure_results(run)
    assert parallel.worker_count(9, wanted=2) == 2            # side by side indeed
    (tmp_path / "serial").mkdir()
    (tmp_path / "forked").mkdir()
    serial, omitted = plots.figures(shown, tmp_path / "serial", title="(fast-III)", workers=1)
    forked, omitted_forked = plots.figures(shown, tmp_path / "forked", title="(fast-III)", workers=2)
    assert not omitted and omitted_forked == omitted
    assert [p.name for p in forked] == [p.name for p in serial] == [s.file for s in plots.FIGURE_SPECS]
    assert staged_bytes(forked) == staged_bytes(serial)
    assert multiprocessing.active_children() == []


def test_progress_counts_every_figure_once_in_order(tmp_path):
    told = []
    staged, omitted = plots.figures(results(record(), drop=ESTIMATES), tmp_path, workers=2,
                                    progress=lambda done, total: told.append((done, total)))
    assert len(omitted) == 1 and len(staged) == 8
    assert told == [(n, 9) for n in range(1, 10)]


def test_the_draw_order_holds_every_figure_once():
    assert sorted(plots._DRAW_ORDER) == sorted(plots.FIGURES)


def test_worker_count(monkeypatch):
    monkeypatch.setattr(parallel, "_cores", lambda: 2)
    assert parallel.worker_count(9) == 2
    assert parallel.worker_count(9, wanted=4) == 4
    assert parallel.worker_count(3, wanted=8) == 3
    assert parallel.worker_count(1) == 1                 # a single figure: drawn here
    monkeypatch.setattr(parallel, "_cores", lambda: 1)
    assert parallel.worker_count(9) == 1
    monkeypatch.setattr(parallel, "_cores", lambda: 2)
    monkeypatch.setattr(multiprocessing, "get_all_start_methods", lambda: ["spawn"])
    assert parallel.worker_count(9) == 1                 # no fork: drawn here


def test_a_daemonic_process_draws_in_itself(monkeypatch):
    monkeypatch.setattr(multiprocessing.current_process(), "daemon", True, raising=False)
    assert parallel.worker_count(9, wanted=2) == 1


def test_a_process_with_other_threads_draws_in_itself(monkeypatch):
    monkeypatch.setattr(parallel, "_cores", lambda: 2)
    release = threading.Event()
    other = threading.Thread(target=release.wait)
    other.start()
    try:
        assert parallel.worker_count(9) == 1
    finally:
        release.set()
        other.join()
    assert parallel.worker_count(9) == 2


def test_one_worker_draws_in_this_process(tmp_path, monkeypatch):
    pids = set()
    save = plots.stage_png

    def recording(fig, path):
        pids.add(os.getpid())
        return save(fig, path)

    monkeypatch.setattr(plots, "stage_png", recording)
    staged, _ = plots.figures(results(record()), tmp_path, workers=1)
    assert len(staged) == 9 and pids == {os.getpid()}


def test_an_error_in_a_worker_is_raised_and_leaves_nothing_behind(tmp_path, monkeypatch):
    draw = plots.draw

    def failing(file, *args, **kw):
        if file == "fig11_swing.png":
            raise ValueError("no room for the legend")
        return draw(file, *args, **kw)

    monkeypatch.setattr(plots, "draw", failing)
    with pytest.raises(ValueError, match="no room for the legend"):
        plots.figures(results(record()), tmp_path, workers=2)
    assert leftovers(tmp_path) == []
    assert multiprocessing.active_children() == []


def test_a_worker_that_dies_is_named_and_leaves_nothing_behind(tmp_path, monkeypatch):
    save = plots.stage_png

    def dying(fig, path):
        if path.name == "fig09_voltages.png":
            path.with_name(f".{path.name}.tmp").write_bytes(b"half a PNG")
            os._exit(3)
        return save(fig, path)

    monkeypatch.setattr(plots, "stage_png", dying)
    with pytest.raises(RuntimeError, match=r"exit code 3\) while drawing fig09_voltages.png"):
        plots.figures(results(record()), tmp_path, workers=2)
    assert leftovers(tmp_path) == []
    assert multiprocessing.active_children() == []


def test_ctrl_c_in_the_parent_ends_every_worker(tmp_path):
    """A KeyboardInterrupt while a worker is still busy: the busy one is terminated, none is left."""
    def job(n):
        if n == 1:
            time.sleep(60)
        return tmp_path / str(n)

    def done(n, _):
        raise KeyboardInterrupt

    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        parallel.run_tasks([1, 2, 3], job, done, workers=2)
    assert time.monotonic() - start < 30
    assert multiprocessing.active_children() == []


def test_workers_ignore_sigint(tmp_path):
    """A Ctrl-C reaches the whole process group: the workers carry on, the parent decides."""
    def job(n):
        os.kill(os.getpid(), signal.SIGINT)
        return tmp_path / str(n)

    got = {}
    parallel.run_tasks([1, 2, 3, 4], job, lambda n, p: got.update({n: p}), workers=2)
    assert got == {n: tmp_path / str(n) for n in (1, 2, 3, 4)}
