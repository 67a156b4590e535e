"""The recorder's copy for a long run's figures keeps every block's extremes.

A record of fast III with spikes between the copy's grid rows (in a plotted column, a reference,
an angle rate, a voltage) is fed through the Recorder in windows of random sizes, with room for
far fewer rows than the run has.  The figures drawn from the copy plot, per panel, the same lowest
and highest values as those drawn from every row (read back from the matplotlib Axes), for the
plain signals and the derived ones: the tracking error, the observer's errors, the swing amplitude.
"""
import numpy as np
import pytest

from cranefmi import contract
from orchestration.analysis.rows import rows_of, tracking_error
from orchestration.cosim.master import Master
from orchestration.cosim.results import Results
from orchestration.crane.scenarios import paper_case
from orchestration.store.extremes import PLOTTED, FigureCopy, derived
from orchestration.store.recorder import Recorder
from orchestration.viz import plots
from orchestration.viz.figure import pyplot

TIME_PLOTS = ["fig08_trajectories.png", "fig09_voltages.png", "fig10_observer_errors.png", "fig11_swing.png",
              "fig12_references.png", "fig13_tracking_error.png", "fig_swing_amplitude.png"]
H = 0.01


def c(name):
    return contract.column(name)


def _spiked(full: Results) -> Results:
    """``full`` with spikes at rows that are no multiple of any power of two above 1."""
    data = full.data.copy()
    for name, row, value in (("theta_x", 1237, 0.3), ("u_x", 3001, -40.0), ("x_ref", 2001, 9.0),
                             ("omega_y", 4443, -2.0), ("theta_y_est", 999, 0.5), ("l", 2777, 0.05)):
        data[row, full.columns.index(c(name))] = value
    # sample 2000's reference, and its velocity as the reference model (24) has it: d_ref(2001) unchanged
    ref, v = full.columns.index(c("x_ref")), full.columns.index(c("v_x_ref"))
    data[2001, v] = (data[2002, ref] - 9.0) / H
    return Results(time=full.time, columns=full.columns, data=data, complete=True, wall_time=0.0,
                   steps=full.steps, meta=dict(full.meta))


def _feed(copy_or_recorder, r: Results, seed: int = 3) -> None:
    rng = np.random.default_rng(seed)
    first = 0
    while first < r.data.shape[0]:
        w = int(rng.integers(1, 700))
        if isinstance(copy_or_recorder, Recorder):
            copy_or_recorder.rows(first, r.columns, r.data[first:first + w])
        else:
            copy_or_recorder.add(first, r.data[first:first + w])
        first += w


@pytest.fixture(scope="module")
def runs(fmus, tmp_path_factory):
    """The spiked record of every row, and the recorder's copy of it (room for 1200 rows)."""
    full = Master(paper_case("fast", "III", fmus=fmus)).run()
    spiked = _spiked(full)
    rec = Recorder(tmp_path_factory.mktemp("extremes") / "results.csv", H, output_interval=1.0,
                   max_figure_rows=1200)
    _feed(rec, spiked)
    rec.finish()
    return {"full": spiked, "copy": rec.figure_results(spiked)}


def extremes(fig, planned=True):
    """Per axes: (lowest, highest) over the data lines (not the limits' lines), or None; without
    fig12's planned positions and velocities (dashed in its first two rows) unless ``planned``."""
    out = []
    for i, ax in enumerate(fig.axes):
        ys = [np.asarray(line.get_ydata(), float) for line in ax.lines if line.get_label() != "_nolegend_"
              and not line.get_label().startswith("±") and (planned or i >= 6 or line.get_linestyle() != "--")]
        ys = [y for y in ys if y.size > 2]
        out.append((min(np.nanmin(y) for y in ys), max(np.nanmax(y) for y in ys)) if ys else None)
    return out


def test_the_copy_is_thinned_whole_rows_ending_with_the_last(runs):
    full, copy = runs["full"], runs["copy"]
    every = rows_of(copy).every
    assert every >= 16 and copy.data.shape[0] <= 1200
    changing = copy.meta["decimated"]["changing_every"]          # the room for 1200 rows thins the moves too
    assert copy.meta["decimated"] == {"every": every, "steps": 5400, "extremes": True, "changing_every": changing}
    assert 1 < changing <= every
    steps = np.rint(copy.time / H).astype(int)
    assert np.all(np.diff(steps) > 0) and steps[0] == 0 and steps[-1] == 5400
    assert set(range(0, 5401, every)) <= set(steps)                        # the grid rows
    assert np.array_equal(copy.data, full.data[steps])                    # each row a whole step
    for row in (1237, 3001, 2000, 4443, 999, 2777):                       # the spikes (x_ref's: sample 2000)
        assert row in steps


@pytest.mark.parametrize("file", TIME_PLOTS)
def test_a_figure_of_the_copy_plots_the_full_records_extremes(runs, file):
    # fig12's planned positions and velocities are integrated from every step: not drawn from the copy
    planned = file != "fig12_references.png"
    full = plots.draw(file, runs["full"], "(t)")
    want = extremes(full, planned)
    pyplot.close(full)
    fig = plots.draw(file, runs["copy"], "(t)")
    assert "and the extremes between, min/max per pixel column" in fig.get_suptitle()
    got = extremes(fig, planned)
    pyplot.close(fig)
    assert got == want


def test_the_spikes_reach_the_figures(runs):
    """The spikes are the panels' extremes: what a copy of every n-th row would have missed."""
    full = runs["full"]
    fig = plots.draw("fig13_tracking_error.png", runs["copy"])
    e_x = fig.axes[0]
    assert max(np.max(line.get_ydata()) for line in e_x.lines) == 1e3 * (9.0 - full[c("x")][2000])
    pyplot.close(fig)
    fig = plots.draw("fig_swing_amplitude.png", runs["copy"])
    a_y = max(np.max(line.get_ydata()) for line in fig.axes[1].lines)
    assert a_y > 5.0                                                      # omega_y = -2 rad/s
    pyplot.close(fig)
    thinned = full.data[::32]
    assert np.degrees(thinned[:, full.columns.index(c("theta_x"))]).max() < 17.0 < np.degrees(0.3)


def test_every_blocks_extremes_are_kept(runs):
    """Per block of the copy's k steps, each plotted column's and derived signal's lowest and
    highest values are at rows of the copy."""
    full, copy = runs["full"], runs["copy"]
    k = rows_of(copy).every
    kept = set(np.rint(copy.time / H).astype(int))
    steps = np.arange(full.data.shape[0])
    signals = [full[name] for name in PLOTTED if full.has(name)]
    signals += [compute(full, np.ones(steps.size - 1, dtype=bool)) for _, compute, _ in derived(full.columns)]
    assert len(signals) > 30
    for values in signals:
        for start in range(1, steps.size, k):
            block = values[start:start + k]
            if np.isnan(block).all():
                continue
            for value in (np.nanmin(block), np.nanmax(block)):
                rows = start + np.flatnonzero(block == value)
                assert kept & set(rows.tolist()), (start, value)


def test_the_tracking_error_of_a_kept_pair_is_the_full_records(runs):
    full, copy = runs["full"], runs["copy"]
    t, err, how = tracking_error(copy, rows_of(copy), c("x_ref"), copy[c("x")], c("v_x_ref"))
    samples = np.rint(t / H).astype(int)
    exact = full[c("x_ref")][1:] - full[c("x")][:-1]
    steps = np.rint(copy.time / H).astype(int)
    paired = [i for i in range(steps.size - 1) if steps[i + 1] == steps[i] + 1]
    assert len(paired) > 10 and how == "same sample"
    for i in paired:
        j = int(np.flatnonzero(samples == steps[i])[0])
        assert err[j] == exact[steps[i]]
    assert np.max(np.abs(err - exact[np.minimum(samples, exact.size - 1)])[samples < exact.size]) < 1e-9


def test_a_run_that_fits_is_kept_whole(runs, tmp_path):
    full = runs["full"]
    rec = Recorder(tmp_path / "results.csv", H, output_interval=1.0)
    _feed(rec, full, seed=5)
    rec.finish()
    copy = rec.figure_results(full)
    assert "decimated" not in copy.meta and copy.meta.get("step_size", H) == H
    assert np.array_equal(copy.data, full.data) and np.array_equal(copy.time, full.time)


@pytest.mark.parametrize("rows, capacity", [(5401, 400), (5401, 2000), (100_000, 400)])
def test_the_copy_stays_within_its_capacity(runs, rows, capacity):
    full = runs["full"]
    data = full.data[np.arange(rows) % full.data.shape[0]]
    copy = FigureCopy(full.columns, capacity)
    _feed(copy, Results(time=H * np.arange(rows), columns=full.columns, data=data, complete=True,
                        wall_time=0.0, steps=rows - 1), seed=rows)
    copy.close()
    steps, kept = copy.kept()
    k = copy.every
    assert steps.size <= capacity and k & (k - 1) == 0 and k > 1
    assert steps[0] == 0 and steps[-1] == rows - 1 and np.array_equal(kept, data[steps])


def test_too_small_a_copy_is_refused(runs):
    with pytest.raises(ValueError, match="needs room for at least"):
        FigureCopy(runs["full"].columns, 50)


def test_a_long_runs_copy_names_a_swing_beyond_the_zoom(runs, tmp_path):
    """600 s: the moves, then at rest with one swing spike; the copy (default size) is thinned,
    its figure zoomed to the moves, and the spike, kept, is named in the footnote."""
    full = runs["full"]
    rows = 60_001
    data = np.vstack([full.data, np.repeat(full.data[-1:], rows - full.data.shape[0], axis=0)])
    data[40_001, full.columns.index(c("theta_x"))] = 0.4          # above the moves' spike of 0.3 rad
    long = Results(time=H * np.arange(rows), columns=full.columns, data=data, complete=True, wall_time=0.0,
                   steps=rows - 1, meta={"step_size": H})
    rec = Recorder(tmp_path / "results.csv", H, output_interval=10.0)
    _feed(rec, long, seed=7)
    rec.finish()
    copy = rec.figure_results(long)
    assert rows_of(copy).every > 1 and 40_001 in set(np.rint(copy.time / H).astype(int))
    fig = plots.draw("fig11_swing.png", copy, "(t)")
    notes = " ".join(t.get_text() for t in fig.texts if t is not getattr(fig, "_suptitle", None)).replace("\n", " ")
    assert "beyond the zoom, theta_x reaches" in notes and "22.9" in notes
    pyplot.close(fig)
