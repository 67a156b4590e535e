"""The copy for a long run's figures keeps every row where the run changes.

Fast III runs for 600 s: 54 s of moves, then the trolley at rest with the load swinging on.  The
recorder's copy (its default size) is thinned, yet it holds every step of the moves and of the
seconds after them that a figure zoomed to the moves shows, so the lines of every figure over
time drawn from it are those drawn from every step, point for point.
"""
from dataclasses import replace

import numpy as np
import pytest

from orchestration.cosim.master import Master
from orchestration.crane.scenarios import paper_case
from orchestration.store.extremes import FigureCopy
from orchestration.store.recorder import MAX_FIGURE_ROWS, Recorder
from orchestration.viz import plots
from orchestration.viz.figure import pyplot
from orchestration.viz.signals import Signals

H = 0.01
TIME_PLOTS = ["fig08_trajectories.png", "fig09_voltages.png", "fig10_observer_errors.png", "fig11_swing.png",
              "fig12_references.png", "fig13_tracking_error.png", "fig_swing_amplitude.png"]


@pytest.fixture(scope="module")
def long_run(fmus, tmp_path_factory):
    full = Master(replace(paper_case("fast", "III", fmus=fmus), stop_time=600.0)).run()
    rec = Recorder(tmp_path_factory.mktemp("moves") / "results.csv", H, output_interval=10.0)
    rng = np.random.default_rng(11)
    first = 0
    while first < full.data.shape[0]:
        w = int(rng.integers(1, 5000))
        rec.rows(first, full.columns, full.data[first:first + w])
        first += w
    rec.finish()
    return {"full": full, "copy": rec.figure_results(full)}


def test_the_copy_is_thinned_but_keeps_every_step_of_the_zoom(long_run):
    full, copy = long_run["full"], long_run["copy"]
    steps = np.rint(copy.time / H).astype(int)
    assert copy.meta["decimated"]["every"] >= 64 and steps.size <= MAX_FIGURE_ROWS
    assert copy.meta["decimated"]["changing_every"] == 1
    assert np.array_equal(copy.data, full.data[steps])                          # whole rows
    shown = Signals(copy).window()
    assert shown is not None and shown == Signals(full).window() and shown[1] > 54.0
    needed = np.arange(0, int(np.ceil(shown[1] / H)) + 2)                      # the zoom and a row beyond
    assert np.isin(needed, steps).all()
    assert steps.size < 0.2 * full.data.shape[0]                               # the swinging rest compressed


def _lines(fig, planned=True):
    """Per axes, (x, y) of every line; without fig12's planned lines (dashed in its first six axes)
    unless ``planned``."""
    return [[(np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)) for line in ax.lines
             if planned or i >= 6 or line.get_linestyle() != "--"] for i, ax in enumerate(fig.axes)]


@pytest.mark.parametrize("file", TIME_PLOTS)
def test_a_zoomed_figure_of_the_copy_draws_the_full_records_lines(long_run, file):
    planned = file != "fig12_references.png"     # its planned (integrated) lines need every step
    full = plots.draw(file, long_run["full"], "(t)")
    want = _lines(full, planned)
    pyplot.close(full)
    fig = plots.draw(file, long_run["copy"], "(t)")
    got = _lines(fig, planned)
    every = long_run["copy"].meta["decimated"]["every"]
    # the title says which stretches are whole: not "every n-th step" alone
    title = fig.get_suptitle()
    assert f"thinned record: every step where the run changes, every {every}" in title, title
    assert f" step of {long_run['copy'].meta['decimated']['steps']} (" in title and " elsewhere and the extremes" in title
    pyplot.close(fig)
    assert [len(ax) for ax in got] == [len(ax) for ax in want] and all(len(ax) for ax in got)
    for ax_got, ax_want in zip(got, want):
        for (xg, yg), (xw, yw) in zip(ax_got, ax_want):
            # the same samples at the same times (the copy's times are t0 + k h, a record's as the master
            # sums them: a few ulps apart) and the same values
            assert xg.shape == xw.shape and np.max(np.abs(xg - xw), initial=0.0) < 1e-9
            assert np.array_equal(yg, yw, equal_nan=True)


def test_a_run_that_changes_throughout_falls_back_to_blocks(long_run):
    """The moves tiled over 100 000 steps: no span is steady, the copy stays within its size and
    its changing part is thinned as the rest would be."""
    full = long_run["full"]
    rows = 100_000
    data = full.data[np.arange(rows) % 5401]
    copy = FigureCopy(full.columns, 2000)
    for first in range(0, rows, 3000):
        copy.add(first, data[first:first + 3000])
    copy.close()
    steps, kept = copy.kept()
    assert steps.size <= 2000 and 1 < copy.fine <= copy.every and copy.fine & (copy.fine - 1) == 0
    assert np.array_equal(kept, data[steps]) and steps[-1] == rows - 1
    assert copy.changing[:copy.count].mean() > 0.9
