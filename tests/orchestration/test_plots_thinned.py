"""The figures of a thinned record draw the run's own data: the same samples compared (the row
convention of ``orchestration.analysis.rows``), every extreme kept (min/max per pixel column,
``orchestration.viz.decimate``), the thinning named in the title, a long run's moves zoomed.

The plotted data are read back from the matplotlib Axes: per panel, the lowest and the highest
value of every line, compared between a full-rate record of fast III and thinned ones (a CSV
recorded every 10th step, and the recorder's copy for the figures: blocks' extremes, see also
``test_figure_extremes``).
"""
import json

import numpy as np
import pytest

from cranefmi import contract
from orchestration.analysis.rows import Rows, mark_thinned, rows_of, tracking_error
from orchestration.cosim.master import Master
from orchestration.cosim.results import Results
from orchestration.crane.scenarios import paper_case
from orchestration.store import folder as output
from orchestration.store.recorder import Recorder
from orchestration.viz import decimate, plots
from orchestration.viz.figure import pyplot

TIME_PLOTS = ["fig08_trajectories.png", "fig09_voltages.png", "fig10_observer_errors.png", "fig11_swing.png",
              "fig12_references.png", "fig13_tracking_error.png", "fig_swing_amplitude.png"]
H = 0.01


def c(name):
    return contract.column(name)


@pytest.fixture(scope="module")
def records(fmus, tmp_path_factory):
    """fast III: the full-rate Results, its CSV recorded every 10th step read back as ``crane plot``
    reads it, and the recorder's copy for the figures in 1000 rows (blocks of k steps, their extremes)."""
    tmp = tmp_path_factory.mktemp("thinned")
    cfg = paper_case("fast", "III", fmus=fmus)
    rec = Recorder(tmp / output.RESULTS, cfg.step_size, output_interval=0.1, max_figure_rows=1000)
    full = Master(cfg).run()
    assert Master(cfg).run([rec]).complete
    rec.finish()
    (tmp / output.METRICS).write_text(json.dumps({"steps": full.steps, "simulated_time_s": 54.0}))
    csv = plots.with_run_step(output.read_csv(tmp / output.RESULTS), tmp / output.METRICS)
    return {"full": full, "csv": csv, "copy": rec.figure_results(full)}


def extremes(fig):
    """Per axes: (lowest, highest) over the data lines (not the limits' lines), or None."""
    out = []
    for ax in fig.axes:
        ys = [np.asarray(line.get_ydata(), float) for line in ax.lines if line.get_label() != "_nolegend_"
              and not line.get_label().startswith("±")]
        ys = [y for y in ys if y.size > 2]
        out.append((min(np.nanmin(y) for y in ys), max(np.nanmax(y) for y in ys)) if ys else None)
    return out


def test_thinned_records_are_recognized(records):
    assert rows_of(records["full"]) == Rows(H, 1, None)
    assert rows_of(records["csv"]) == Rows(pytest.approx(H), 10, 5400)
    every = rows_of(records["copy"]).every
    assert every > 1 and every & (every - 1) == 0 and rows_of(records["copy"]).h == pytest.approx(H)


def test_the_tracking_error_compares_the_same_sample(records):
    """A thinned record gives d_ref(m) - d(t_m) at its rows: the full-rate errors of those samples."""
    full, csv = records["full"], records["csv"]
    t, err, how = tracking_error(full, rows_of(full), c("x_ref"), full[c("x")], c("v_x_ref"))
    assert how == "same sample" and np.array_equal(err, full[c("x_ref")][1:] - full[c("x")][:-1])
    tt, thin, how = tracking_error(csv, rows_of(csv), c("x_ref"), csv[c("x")], c("v_x_ref"))
    assert how == "same sample"
    samples = np.rint(tt / H).astype(int)
    assert samples[0] == 10 and np.all(np.diff(samples)[:-1] == 10)
    # the reference model, not a 0.1 s lag (the last row's sample, 5400, is past the full record's last)
    assert samples[-1] == 5400 and np.max(np.abs(thin[:-1] - err[samples[:-1]])) < 1e-12
    # without v_ref the lag of one step is said, never hidden
    bare = Results(time=csv.time, columns=[c("x_ref")], data=csv[c("x_ref")][:, None], complete=True,
                   wall_time=0.0, steps=csv.steps, meta=dict(csv.meta))
    assert tracking_error(bare, rows_of(bare), c("x_ref"), csv[c("x")])[2] == "reference one step behind"


@pytest.mark.parametrize("file", TIME_PLOTS + ["fig_load_path_xy.png"])
def test_thinned_figures_draw_the_runs_own_data(records, file):
    full = plots.draw(file, records["full"], "(t)")
    want = extremes(full)
    assert "thinned" not in full.get_suptitle()
    pyplot.close(full)
    for kind in ("csv", "copy"):
        fig = plots.draw(file, records[kind], "(t)")
        every = rows_of(records[kind]).every
        assert f"thinned record: every {every}" in fig.get_suptitle() and " step of 5400 (" in fig.get_suptitle()
        got = extremes(fig)
        assert len(got) == len(want)
        for panel, (a, b) in enumerate(zip(want, got)):
            assert (a is None) == (b is None), (file, kind, panel)
            if a is None:
                continue
            span = max(a[1] - a[0], 1e-12)
            # nothing beyond the full run's extremes, and most of its range
            assert a[0] - 0.02 * span <= b[0] and b[1] <= a[1] + 0.02 * span, (file, kind, panel, a, b)
            assert b[1] - b[0] >= 0.5 * span, (file, kind, panel, a, b)
        pyplot.close(fig)


def test_full_rate_figures_keep_every_extreme(records):
    """The min/max per pixel column keeps the largest tracking error exactly, as metrics gives it."""
    full = records["full"]
    fig = plots.draw("fig13_tracking_error.png", full)
    for ax, a in zip(fig.axes, "xyl"):
        err = 1e3 * (full[c(f"{a}_ref")][1:] - full[c(a)][:-1])
        y = ax.lines[0].get_ydata()
        assert y.size < err.size / 2                       # decimated ...
        assert (y.min(), y.max()) == (err.min(), err.max())  # ... without losing an extreme
    pyplot.close(fig)


def test_the_envelope_keeps_each_columns_extremes():
    rng = np.random.default_rng(1)
    t = np.arange(100_000) * H
    y = rng.normal(size=t.size)
    y[77_777] = 50.0
    tt, yy = decimate.envelope(t, y, 500)
    assert yy.size <= 2 * 500 + 2 and tt[0] == t[0] and tt[-1] == t[-1]
    assert yy.max() == 50.0 and yy.min() == y.min() and np.all(np.diff(tt) > 0)
    size = -(-t.size // 500)
    for g in (0, 155, 499):                                # every group's lowest and highest are there
        block = y[g * size:(g + 1) * size]
        assert block.min() in yy and block.max() in yy
    short_t, short_y = decimate.envelope(t[:50], y[:50], 500)
    assert np.array_equal(short_y, y[:50])
    y[1000:2000] = np.nan
    assert np.isnan(decimate.envelope(t, y, 500)[1]).any()     # a gap stays a gap


def test_a_path_keeps_what_a_figure_shows():
    s = np.linspace(0, 1, 200_000)
    x, y = np.cos(8 * s), np.sin(8 * s) * (s < 0.5)            # then at rest on the axis
    xx, yy = decimate.path(x, y)
    assert xx.size < x.size / 10 and (xx[0], yy[0]) == (x[0], y[0]) and (xx[-1], yy[-1]) == (x[-1], y[-1])
    assert yy.max() == pytest.approx(y.max(), abs=1e-3) and xx.min() == pytest.approx(x.min(), abs=1e-3)


def _long(full: Results, stop_s: float) -> Results:
    """``full`` then at rest (its last row repeated) until ``stop_s``."""
    extra = int(round(stop_s / H)) - full.steps
    data = np.vstack([full.data, np.repeat(full.data[-1:], extra, axis=0)])
    time = H * np.arange(data.shape[0])
    return Results(time=time, columns=full.columns, data=data, complete=True, wall_time=0.0,
                   steps=data.shape[0] - 1, meta={"step_size": H})


def test_a_long_runs_moves_are_zoomed_and_the_rest_named(records):
    long = _long(records["full"], 600.0)
    fig = plots.draw("fig13_tracking_error.png", long, "(t)")
    for ax in fig.axes:
        lo, hi = ax.get_xlim()
        assert lo <= 0.5 and 54.0 <= hi <= 70.0
    notes = [t.get_text() for t in fig.texts if t is not getattr(fig, "_suptitle", None)]
    assert any("zoomed to the moves" in n and "of a run of 0-600 s" in n.replace("\n", " ") for n in notes)
    pyplot.close(fig)
    # a swing after the moves, larger than any during them: named in the footnote
    theta = long.columns.index(c("theta_x"))
    long.data[40_000, theta] = 0.2
    fig = plots.draw("fig11_swing.png", long, "(t)")
    notes = " ".join(t.get_text() for t in fig.texts if t is not getattr(fig, "_suptitle", None)).replace("\n", " ")
    assert "beyond the zoom, theta_x reaches" in notes and "11.5" in notes
    pyplot.close(fig)


def test_mark_thinned_only_whole_multiples():
    t = np.arange(11) * 0.1
    r = Results(time=t, columns=["a"], data=t[:, None], complete=True, wall_time=0.0, steps=10,
                meta={"step_size": 0.1})
    assert mark_thinned(r, 0.03).meta.get("decimated") is None           # 0.1 s is no whole multiple of 0.03 s
    assert mark_thinned(r, 0.1).meta.get("decimated") is None            # every step
    assert mark_thinned(r, 0.01, 100).meta["decimated"] == {"every": 10, "steps": 100}


def test_the_scenario_comparison_draws_x_and_y_apart(records, tmp_path, monkeypatch):
    """Fig. 11 by scenario: theta_x above theta_y for each run, a thinned run named so, its extremes kept."""
    drawn = {}

    def keep(fig, path):
        drawn["fig"] = fig
        return tmp_path / "kept.png"

    monkeypatch.setattr(plots, "stage_png", keep)
    runs = {"full": records["full"], "thinned": records["csv"]}
    plots.compare_swing(runs, tmp_path / "fig11_swing_by_scenario.png")
    fig = drawn["fig"]
    grid = fig.axes
    assert [line.get_label() for line in grid[0].lines] == ["theta_x"]          # row 0: theta_x of run 1
    assert [line.get_label() for line in grid[3].lines] == ["theta_y"]          # row 1: theta_y of run 1
    assert grid[0].get_title() == "full" and grid[1].get_title() == "thinned (thinned: every 10th step)"
    full_y = np.degrees(records["full"][c("theta_y")])
    assert grid[3].lines[0].get_ydata().max() == full_y.max()                   # min/max per pixel column
    pyplot.close(fig)
