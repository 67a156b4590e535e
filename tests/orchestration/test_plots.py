"""``orchestration.viz.plots``: each figure is drawn from the columns it needs, or skipped and named;
its labels, units, legend, title, zones and line styles.

The records are the hand-made ones of :mod:`tests.helpers.results` (two transitions, every signal
but the load's position), with columns removed.
"""
import re
from pathlib import Path

import numpy as np
import pytest

from cranefmi import contract
from orchestration.crane.fmus import CATALOGUE
from orchestration.crane.signals import G
from orchestration.viz import layout, plots
from orchestration.viz.figure import pyplot
from orchestration.viz.load import goals
from orchestration.viz.signals import load_position
from tests.helpers.results import ESTIMATES, PLANNED, TRUE_STATE, H, N, record, results
from tests.helpers.results import ZONES as ZONES_COLUMNS

ALL = ["fig08_trajectories.png", "fig09_voltages.png", "fig10_observer_errors.png", "fig11_swing.png",
       "fig12_references.png", "fig13_tracking_error.png", "fig_load_path_xy.png", "fig_load_path_3d.png",
       "fig_swing_amplitude.png"]
TIME_PLOTS = ALL[:6] + ["fig_swing_amplitude.png"]
ZONES = ["accelerating zone", "constant velocity zone", "decelerating zone"]
MODIFIED = "modified (corrected, re-planned)"
#: fig08's axes: position and tracking error of each axis, in this order
POSITION_AXES, ERROR_AXES = (0, 2, 4), (1, 3, 5)


def c(name):
    return contract.column(name)


def labels(ax):
    return [line.get_label() for line in ax.lines]


def zones(ax):
    """[(label, t0, t1)] of the zones shaded on ``ax``, in time order."""
    out = []
    for coll in ax.collections:
        gid = coll.get_gid() or ""
        if gid.startswith("zone:"):
            out += [(gid[5:], p.vertices[:, 0].min(), p.vertices[:, 0].max()) for p in coll.get_paths()]
    return sorted(out, key=lambda z: z[1])


def footnote(fig):
    return [t.get_text() for t in fig.texts if t is not getattr(fig, "_suptitle", None)]


def legend(fig):
    """The entries of the figure's legend (there is one, below the axes)."""
    assert len(fig.legends) == 1 and all(ax.get_legend() is None for ax in fig.axes)
    return [t.get_text() for t in fig.legends[0].get_texts()]


def title(fig):
    return fig.get_suptitle()


def close(fig):
    pyplot.close(fig)


def test_every_figure_of_a_full_record(tmp_path):
    staged, omitted = plots.figures(results(record()), tmp_path, title="(t)")
    assert omitted == []
    assert [p.name for p in staged] == ALL
    assert list(staged) == [tmp_path / name for name in ALL]
    for final, tmp in staged.items():
        assert tmp == tmp_path / f".{final.name}.tmp" and tmp.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert not final.exists()                           # the caller commits
    assert list(plots.FIGURES) == ALL


def test_full_figures_have_no_footnote_and_every_line():
    r = results(record())
    fig = plots.draw("fig12_references.png", r, "(t)")
    assert footnote(fig) == [] and len(fig.axes) == 9
    assert labels(fig.axes[0]) == ["original (planned)", MODIFIED]
    assert labels(fig.axes[2]) == ["hoist reference"]
    assert [len(ax.lines) for ax in fig.axes] == [2, 2, 1] * 3          # rows: positions, velocities, accelerations
    assert np.array_equal(fig.axes[2].lines[0].get_ydata(), r[c("l_ref")][1:])
    assert np.array_equal(fig.axes[5].lines[0].get_ydata(), r[c("v_l_ref")][1:])
    assert np.array_equal(fig.axes[8].lines[0].get_ydata(), r[c("a_l_cmd")][1:])
    close(fig)
    fig = plots.draw("fig10_observer_errors.png", r)                     # one panel per signal
    assert [labels(ax) for ax in fig.axes] == [[f"{q}_{a} error"] for q in ("theta", "omega") for a in "xy"]
    close(fig)


def test_without_swing_estimates_fig10_is_skipped(tmp_path):
    staged, omitted = plots.figures(results(record(), drop=ESTIMATES), tmp_path)
    assert omitted == [{"figure": "fig10_observer_errors.png", "missing": [c("theta_x_est"), c("theta_y_est")]}]
    assert [p.name for p in staged] == [n for n in ALL if n != "fig10_observer_errors.png"]
    assert not (tmp_path / ".fig10_observer_errors.png.tmp").exists()
    with pytest.raises(KeyError, match="controller.theta_x_est, controller.theta_y_est"):
        plots.draw("fig10_observer_errors.png", results(record(), drop=ESTIMATES))


def test_without_rate_estimates_fig10_draws_the_angles_only():
    fig = plots.draw("fig10_observer_errors.png", results(record(), drop=[c("omega_x_est"), c("omega_y_est")]))
    assert [labels(ax) for ax in fig.axes] == [["theta_x error"], ["theta_y error"]]
    assert footnote(fig) == ["not recorded: controller.omega_x_est, controller.omega_y_est"]
    close(fig)


def test_without_planned_accelerations_fig12_draws_the_modified_references():
    r = results(record(), drop=PLANNED)
    fig = plots.draw("fig12_references.png", r)
    assert len(fig.axes) == 9
    assert [len(ax.lines) for ax in fig.axes] == [1] * 9            # modified x_ref, v_ref, a_cmd only
    assert labels(fig.axes[0]) == [MODIFIED]
    assert footnote(fig) == ["not recorded: planner.a_x_ref, planner.a_y_ref"]
    close(fig)
    # no accelerations at all: two rows
    commands = [c("a_x_cmd"), c("a_y_cmd"), c("a_l_cmd")]
    fig = plots.draw("fig12_references.png", results(record(), drop=PLANNED + commands))
    assert len(fig.axes) == 6 and [len(ax.lines) for ax in fig.axes] == [1] * 6
    assert footnote(fig) == ["not recorded: planner.a_x_ref, planner.a_y_ref, planner.a_x_cmd, planner.a_y_cmd, "
                             "planner.a_l_cmd"]
    close(fig)
    # one planned acceleration: only that column has the original
    fig = plots.draw("fig12_references.png", results(record(), drop=[c("a_y_ref")]))
    assert [len(ax.lines) for ax in fig.axes] == [2, 1, 1] * 3           # axes row by row: x, y, l
    close(fig)


def test_without_the_true_state_the_encoders_are_drawn(tmp_path):
    r = results(record(), drop=TRUE_STATE)
    staged, omitted = plots.figures(r, tmp_path)
    assert omitted == [{"figure": "fig10_observer_errors.png", "missing": [c("theta_x"), c("theta_y")]},
                       {"figure": "fig_swing_amplitude.png",
                        "missing": [c("theta_x"), c("theta_y"), c("omega_x"), c("omega_y")]}]
    assert len(staged) == 7
    fig = plots.draw("fig08_trajectories.png", r)
    assert [labels(fig.axes[i]) for i in POSITION_AXES] == [["encoder", "reference"]] * 3
    assert [labels(fig.axes[i]) for i in ERROR_AXES] == [["tracking error (vs encoder)"]] * 3
    assert footnote(fig) == ["encoder for plant.x, plant.y, plant.l"]
    assert np.array_equal(fig.axes[0].lines[0].get_ydata(), r[c("x_meas")])
    close(fig)
    fig = plots.draw("fig_load_path_xy.png", r)
    assert footnote(fig) == ["encoder for plant.x, plant.y; load computed from plant.x_meas, plant.y_meas, "
                             "plant.l_meas, plant.theta_x_meas, plant.theta_y_meas"]
    close(fig)
    fig = plots.draw("fig11_swing.png", r)
    assert [labels(ax) for ax in fig.axes] == [["theta_x (encoder)"], ["theta_y (encoder)"]]
    close(fig)
    fig = plots.draw("fig13_tracking_error.png", r)
    assert [labels(ax) for ax in fig.axes] == [["e_x (vs encoder)"], ["e_y (vs encoder)"], ["e_l (vs encoder)"]]
    # e_x of sample 9 = x_ref(row 10) - x_meas(row 9) = -2**-11 m
    assert fig.axes[0].lines[0].get_ydata()[9] == -1e3 * 2 ** -11
    close(fig)


def test_true_state_is_preferred_and_mixed_per_axis():
    r = results(record(), drop=[c("y")])
    fig = plots.draw("fig08_trajectories.png", r)
    assert [labels(fig.axes[i])[0] for i in POSITION_AXES] == ["actual", "encoder", "actual"]
    assert footnote(fig) == ["encoder for plant.y"]
    assert np.array_equal(fig.axes[0].lines[0].get_ydata(), r[c("x")])
    close(fig)


def test_without_any_position_fig08_and_fig13_name_every_alternative(tmp_path):
    drop = [c("x"), c("x_meas")]
    staged, omitted = plots.figures(results(record(), drop=drop), tmp_path)
    assert omitted == [{"figure": name, "missing": drop} for name in
                       ("fig08_trajectories.png", "fig13_tracking_error.png", "fig_load_path_xy.png",
                        "fig_load_path_3d.png")]
    assert [p.name for p in staged] == ALL[1:5] + ["fig_swing_amplitude.png"]


def test_compare_swing_falls_back_to_the_encoders(tmp_path):
    runs = {"a": results(record()), "b": results(record(), drop=TRUE_STATE),
            "c": results(record(), drop=TRUE_STATE + [c("theta_x_meas"), c("theta_y_meas")])}
    tmp = plots.compare_swing(runs, tmp_path / "fig11_swing_by_scenario.png")
    assert tmp == tmp_path / ".fig11_swing_by_scenario.png.tmp" and tmp.stat().st_size > 0


def test_figure_needs_are_contract_columns():
    for spec in plots.FIGURE_SPECS:
        for need in spec.needs + spec.optional:
            for column in (need,) if isinstance(need, str) else need:
                assert contract.column(column.partition(".")[2]) == column, (spec.file, column)


# -- what every figure says: title, units, legend, zones, line styles ----------------------------------
OWN = {"planner": "/w/fmus/CranePlanner.fmu", "controller": "fmus/CraneController.fmu", "plant": "CranePlant.fmu"}
LEGENDS = {
    "fig08_trajectories.png": ["actual", "reference", "tracking error d_ref(k) - d(t_k)"] + ZONES,
    "fig09_voltages.png": ["u_x", "u_y", "u_l", "±24 V limit"] + ZONES,
    "fig10_observer_errors.png": ["theta_x error", "theta_y error", "omega_x error", "omega_y error"] + ZONES,
    "fig11_swing.png": ["theta_x", "theta_y"] + ZONES,
    "fig12_references.png": ["original (planned)", MODIFIED, "hoist reference"] + ZONES,
    "fig13_tracking_error.png": ["e_x", "e_y", "e_l"] + ZONES,
    "fig_load_path_xy.png": ["trolley reference", "trolley", "load", "goal (transitions)", "start",
                             "load's offset from the trolley"],
    "fig_load_path_3d.png": ["trolley", "load", "goal"],
    "fig_swing_amplitude.png": ["A_x", "A_y"] + ZONES,
}
TITLES = {"fig08_trajectories.png": "Trajectories", "fig09_voltages.png": "Control voltages",
          "fig10_observer_errors.png": "Swing observer errors", "fig11_swing.png": "Load swing",
          "fig12_references.png": "References", "fig13_tracking_error.png": "Tracking errors",
          "fig_load_path_xy.png": "Trolley and load paths, top view",
          "fig_load_path_3d.png": "Trolley and load paths",
          "fig_swing_amplitude.png": "Swing amplitude √(θ² + (θ'/ω)²), ω = √(g/L), g = 9.81 m/s²"}
#: the y labels of the hoist's panels (shaded with its own zones)
HOIST = {"rope length l [m]", "e_l [mm]", "u_l [V]", "l_ref [m]", "v_l_ref [m/s]", "a_l [m/s²]"}
UNIT = re.compile(r"\S \[[^\[\]]+\]$")


def axis_labels(ax):
    out = [ax.get_xlabel(), ax.get_ylabel()]
    if hasattr(ax, "get_zlabel"):
        out.append(ax.get_zlabel())
    return out


@pytest.mark.parametrize("file", ALL)
def test_titles_name_the_run_and_the_foreign_fmus(file):
    r = results(record())
    for fmus in (None, {}, OWN):
        fig = plots.draw(file, r, "(fast-III)", fmus=fmus)
        assert title(fig) == f"{TITLES[file]} (fast-III)"
        close(fig)
    foreign = dict(OWN, plant="/tmp/x/LinearPlant.fmu", planner=Path("other/Planner2.fmu"))
    fig = plots.draw(file, r, "(fast-III)", fmus=foreign)
    assert title(fig) == f"{TITLES[file]} (fast-III)\nFMUs: planner = Planner2.fmu; plant = LinearPlant.fmu"
    close(fig)


def test_figures_pass_the_fmus_to_every_title(tmp_path, monkeypatch):
    titles = {}
    save = plots.stage_png

    def recording(fig, path):
        titles[path.name] = title(fig)
        return save(fig, path)

    monkeypatch.setattr(plots, "stage_png", recording)
    # in this process: the forked workers' records would not come back
    plots.figures(results(record()), tmp_path, title="(t)", fmus={"controller": "My.fmu"}, workers=1)
    assert list(titles) == ALL
    assert all(text.endswith("\nFMUs: controller = My.fmu") for text in titles.values())


def test_foreign_fmus():
    assert layout.foreign_fmus(None) == {} and layout.foreign_fmus(OWN) == {}
    assert layout.foreign_fmus({"plant": "a/CranePlanner.fmu"}) == {"plant": "CranePlanner.fmu"}   # another role's
    assert layout.heading("Load swing", "", {"controller": "x/C.fmu"}) == "Load swing\nFMUs: controller = C.fmu"


def test_own_fmus_are_the_built_ones():
    assert layout.OWN_FMUS == {role: f"{CATALOGUE[role].model_name}.fmu" for role in contract.ROLES}


@pytest.mark.parametrize("file", ALL)
def test_every_axis_states_its_unit(file):
    fig = plots.draw(file, results(record()), "(t)")
    for ax in fig.axes:
        named = [text for text in axis_labels(ax) if text]
        assert ax.get_ylabel() and named, (file, ax)
        for text in named:
            assert UNIT.search(text), (file, text)
    xlabels = [ax.get_xlabel() for ax in fig.axes if ax.get_xlabel()]
    if file in TIME_PLOTS:
        assert xlabels and set(xlabels) == {"time [s]"}
    elif file == "fig_load_path_xy.png":      # the paths, and the load's offset from the trolley
        assert xlabels == ["travelling x [m]", "x offset [mm]"] and fig.axes[0].get_ylabel() == "traversing y [m]"
    else:
        assert xlabels == ["travelling x [m]"] and fig.axes[0].get_ylabel() == "traversing y [m]"
    close(fig)


@pytest.mark.parametrize("file", ALL)
def test_legend_entries_and_placement(file):
    fig = plots.draw(file, results(record()), "(t)")
    assert legend(fig) == LEGENDS[file]
    fig.canvas.draw()
    box = fig.legends[0].get_window_extent()
    assert fig.bbox.x0 <= box.x0 and box.x1 <= fig.bbox.x1 and 0 <= box.y0      # within the figure
    for ax in fig.axes:                        # the legend covers no axes (nor their labels), so no data
        a = ax.get_tightbbox()
        overlap = max(0.0, min(box.x1, a.x1) - max(box.x0, a.x0)) * max(0.0, min(box.y1, a.y1) - max(box.y0, a.y0))
        assert overlap == 0.0, (file, ax)
    close(fig)


def test_footnote_stays_clear_of_the_legend():
    fig = plots.draw("fig08_trajectories.png", results(record(), drop=TRUE_STATE), "(t)")
    fig.canvas.draw()
    note = next(t for t in fig.texts if t is not getattr(fig, "_suptitle", None)).get_window_extent()
    box = fig.legends[0].get_window_extent()
    assert note.y1 <= box.y0
    assert all(note.y1 <= box.y0 <= box.y1 <= ax.get_tightbbox().y0 for ax in fig.axes)
    close(fig)


@pytest.mark.parametrize("file", TIME_PLOTS)
def test_zones_are_shaded_on_every_time_plot(file):
    fig = plots.draw(file, results(record()), "(t)")
    for ax in fig.axes:
        shading = zones(ax)
        # the hoist's panels show its own zones: it does not move in this record
        assert len(shading) == (0 if ax.get_ylabel() in HOIST else 6), (file, ax)      # 2 transitions x 3 zones
        assert all(p.get_alpha() == layout.ZONE_ALPHA and p.get_zorder() == 0 for p in ax.collections)
    label, t0, t1 = zones(fig.axes[0])[0]                     # samples 0-2 accelerate: [t_0, t_3)
    assert label == "accelerating" and (t0, t1) == pytest.approx((0.0, 3 * H), abs=1e-15)
    close(fig)
    # without the planner's zones: the transitions found from the reference motion
    fig = plots.draw(file, results(record(), drop=ZONES_COLUMNS), "(t)")
    assert all(len(zones(ax)) == (0 if ax.get_ylabel() in HOIST else 2) for ax in fig.axes)
    assert legend(fig)[-1] == "moving (from the reference motion)" and not set(ZONES) & set(legend(fig))
    assert "zones from the reference motion (no planner.zone)" in footnote(fig)[0]
    close(fig)


def test_paths_are_not_shaded():
    for file in ("fig_load_path_xy.png", "fig_load_path_3d.png"):
        fig = plots.draw(file, results(record()))
        assert all(not zones(ax) for ax in fig.axes)
        close(fig)


@pytest.mark.parametrize("file", ["fig09_voltages.png", "fig10_observer_errors.png", "fig11_swing.png",
                                  "fig13_tracking_error.png", "fig_swing_amplitude.png"])
def test_signals_that_coincide_get_a_panel_each(file):
    """x and y (equal on the symmetric moves) never share an axes; each axis keeps its colour."""
    fig = plots.draw(file, results(record()))
    data = [[line for line in ax.lines if not line.get_label().startswith(("_", "±"))] for ax in fig.axes]
    assert all(len(lines) == 1 for lines in data), file
    labels_ = [lines[0].get_label() for lines in data]
    assert len(set(labels_)) == len(labels_) >= 2
    for (line,), label in zip(data, labels_):
        axis = "l" if "_l" in label else ("y" if "_y" in label else "x")
        assert line.get_color() == layout.AXIS_STYLE[axis]["color"], (file, label)
    close(fig)


def test_fig08_shows_the_tracking_error_below_each_axis():
    r = results(record())
    fig = plots.draw("fig08_trajectories.png", r)
    assert len(fig.axes) == 6
    for i, a in zip(ERROR_AXES, "xyl"):
        err = fig.axes[i]
        assert err.get_ylabel() == f"e_{a} [mm]"
        assert np.array_equal(err.lines[0].get_ydata(), 1e3 * (r[c(f"{a}_ref")][1:] - r[c(a)][:-1]))
    assert fig.axes[1].lines[0].get_ydata()[9] == -1e3 * 2 ** -10            # the offset of row 9
    close(fig)


def test_fig09_limit_has_one_legend_entry():
    fig = plots.draw("fig09_voltages.png", results(record()))
    limits = [line for ax in fig.axes for line in ax.lines if list(line.get_ydata()) in ([24, 24], [-24, -24])]
    assert len(limits) == 6 and [line.get_label() for line in limits].count("±24 V limit") == 1
    close(fig)


def test_swing_amplitude_values():
    r = results(record())
    fig = plots.draw("fig_swing_amplitude.png", r)
    w = np.sqrt(G / r[c("l")])
    for line, a in zip((ax.lines[0] for ax in fig.axes), "xy"):
        assert np.allclose(line.get_ydata(), np.degrees(np.hypot(r[c(f"theta_{a}")], r[c(f"omega_{a}")] / w)),
                           rtol=1e-15, atol=0)
    close(fig)


def test_goals_are_where_the_reference_rests():
    assert goals(results(record())) == [(1, 0.5, 0.0, 2.0), (2, 0.5, 0.5, 2.0)]
    assert goals(results(record(), drop=ZONES_COLUMNS)) == [(1, 0.5, 0.0, 2.0), (2, 0.5, 0.5, 2.0)]
    fig = plots.draw("fig_load_path_xy.png", results(record()))
    marks = [line for line in fig.axes[0].lines if line.get_marker() == "X"]
    assert [(list(m.get_xdata()), list(m.get_ydata())) for m in marks] == [([0.5], [0.0]), ([0.5], [0.5])]
    assert [t.get_text() for t in fig.axes[0].texts] == ["1", "2", "start"]
    close(fig)


def test_load_position_recorded_or_computed():
    cols = record()
    xyz, how = load_position(results(cols))
    assert how == "computed from plant.x, plant.y, plant.l, plant.theta_x, plant.theta_y"
    tx, ty, l = cols[c("theta_x")], cols[c("theta_y")], cols[c("l")]
    assert np.array_equal(xyz[:, 0], cols[c("x")] + l * np.sin(tx) * np.cos(ty))
    assert np.array_equal(xyz[:, 2], -l * np.cos(tx) * np.cos(ty))
    cols.update({c("load_x"): np.ones(N + 1), c("load_y"): np.zeros(N + 1), c("load_z"): -np.ones(N + 1)})
    xyz, how = load_position(results(cols))
    assert how == "recorded" and np.array_equal(xyz[:, 0], np.ones(N + 1))
    xyz, how = load_position(results(record(), drop=[c("theta_x"), c("theta_x_meas")]))
    assert xyz is None and how == "not recorded"
    fig = plots.draw("fig_load_path_xy.png", results(record(), drop=[c("theta_x"), c("theta_x_meas")]))
    assert "load" not in labels(fig.axes[0])
    assert footnote(fig) == ["not recorded: plant.load_x, plant.load_y, plant.load_z"]
    close(fig)
