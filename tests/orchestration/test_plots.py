"""``orchestration.plots``: each figure is drawn from the columns it needs, or skipped and named.

The records are those of ``test_metrics`` (two transitions, every signal), with columns removed.
"""
import numpy as np
import pytest

from cranefmi import contract
from orchestration import plots
from tests.orchestration.test_metrics import ESTIMATES, PLANNED, TRUE_STATE, record, results

ALL = ["fig08_trajectories.png", "fig09_voltages.png", "fig10_observer_errors.png", "fig11_swing.png",
       "fig12_references.png", "fig13_tracking_error.png"]


def c(name):
    return contract.column(name)


def labels(ax):
    return [line.get_label() for line in ax.lines]


def footnote(fig):
    return [t.get_text() for t in fig.texts]


def close(fig):
    plots._plt().close(fig)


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
    assert footnote(fig) == [] and len(fig.axes) == 6
    assert labels(fig.axes[0]) == ["original", "modified"]
    assert [len(ax.lines) for ax in fig.axes] == [2] * 6
    close(fig)
    fig = plots.draw("fig10_observer_errors.png", r)
    assert [labels(ax) for ax in fig.axes] == [["theta_x", "theta_y"], ["omega_x", "omega_y"]]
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
    assert len(fig.axes) == 1 and labels(fig.axes[0]) == ["theta_x", "theta_y"]
    assert footnote(fig) == ["not recorded: controller.omega_x_est, controller.omega_y_est"]
    close(fig)


def test_without_planned_accelerations_fig12_draws_the_modified_references():
    r = results(record(), drop=PLANNED)
    fig = plots.draw("fig12_references.png", r)
    assert len(fig.axes) == 6
    assert [len(ax.lines) for ax in fig.axes] == [1] * 6            # modified x_ref, v_ref, a_cmd only
    assert labels(fig.axes[0]) == ["modified"]
    assert footnote(fig) == ["not recorded: planner.a_x_ref, planner.a_y_ref"]
    close(fig)
    # no accelerations at all: two rows
    fig = plots.draw("fig12_references.png", results(record(), drop=PLANNED + [c("a_x_cmd"), c("a_y_cmd")]))
    assert len(fig.axes) == 4 and [len(ax.lines) for ax in fig.axes] == [1] * 4
    assert footnote(fig) == ["not recorded: planner.a_x_ref, planner.a_y_ref, planner.a_x_cmd, planner.a_y_cmd"]
    close(fig)
    # one planned acceleration: only that column has the original
    fig = plots.draw("fig12_references.png", results(record(), drop=[c("a_y_ref")]))
    assert [len(ax.lines) for ax in fig.axes] == [2, 1, 2, 1, 2, 1]       # axes row by row: x, y
    close(fig)


def test_without_the_true_state_the_encoders_are_drawn(tmp_path):
    r = results(record(), drop=TRUE_STATE)
    staged, omitted = plots.figures(r, tmp_path)
    assert omitted == [{"figure": "fig10_observer_errors.png", "missing": [c("theta_x"), c("theta_y")]}]
    assert len(staged) == 5
    fig = plots.draw("fig08_trajectories.png", r)
    assert [labels(ax) for ax in fig.axes] == [["encoder", "reference"]] * 3
    assert footnote(fig) == ["encoder for plant.x, plant.y, plant.l"]
    assert np.array_equal(fig.axes[0].lines[0].get_ydata(), r[c("x_meas")])
    close(fig)
    fig = plots.draw("fig11_swing.png", r)
    assert labels(fig.axes[0]) == ["theta_x (encoder)", "theta_y (encoder)"]
    close(fig)
    fig = plots.draw("fig13_tracking_error.png", r)
    assert labels(fig.axes[0]) == ["e_x (vs encoder)", "e_y (vs encoder)", "e_l (vs encoder)"]
    # e_x of sample 9 = x_ref(row 10) - x_meas(row 9) = -2**-11 m
    assert fig.axes[0].lines[0].get_ydata()[9] == -1e3 * 2 ** -11
    close(fig)


def test_true_state_is_preferred_and_mixed_per_axis():
    r = results(record(), drop=[c("y")])
    fig = plots.draw("fig08_trajectories.png", r)
    assert [labels(ax)[0] for ax in fig.axes] == ["actual", "encoder", "actual"]
    assert footnote(fig) == ["encoder for plant.y"]
    assert np.array_equal(fig.axes[0].lines[0].get_ydata(), r[c("x")])
    close(fig)


def test_without_any_position_fig08_and_fig13_name_every_alternative(tmp_path):
    drop = [c("x"), c("x_meas")]
    staged, omitted = plots.figures(results(record(), drop=drop), tmp_path)
    assert omitted == [{"figure": "fig08_trajectories.png", "missing": drop},
                       {"figure": "fig13_tracking_error.png", "missing": drop}]
    assert [p.name for p in staged] == ALL[1:5]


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
