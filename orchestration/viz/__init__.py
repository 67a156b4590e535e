"""Figures and the 3D animation of a run.

* :mod:`.figure`: the matplotlib set-up every figure shares, and a figure staged as a PNG file;
* :mod:`.layout`: styles, titles, the legend below the axes and the footnote;
* :mod:`.signals`: what a figure reads from the results, and what it had to do without;
* :mod:`.paper`, :mod:`.load`: the paper's Figs 8-13, the load's paths and swing amplitude;
* :mod:`.plots`: the catalogue of a run's figures (:data:`FIGURES`), drawn and staged;
* :mod:`.parallel`: the figures drawn side by side in forked worker processes;
* :mod:`.overlay`: several runs on one figure (:func:`overlay_figure`, ``crane compare RUN_DIR ...``);
* :mod:`.scene`, :mod:`.writers`, :mod:`.animation`: the animation's frames, their encoders,
  and the command (:func:`animate`).
"""
from orchestration.viz.animation import DEFAULT_NAME, GIF_MAX_FPS, animate
from orchestration.viz.figure import DPI, pyplot, stage_png
from orchestration.viz.layout import AXIS_STYLE, OWN_FMUS, foreign_fmus, heading
from orchestration.viz.load import goals
from orchestration.viz.overlay import OVERLAY_PANELS, overlay_figure, overlay_signal
from orchestration.viz.plots import FIGURE_SPECS, FIGURES, FigureSpec, compare_swing, draw, figures, missing
from orchestration.viz.scene import Camera, Scene, frame_count, frame_times, project
from orchestration.viz.signals import Signals, load_position

__all__ = [
    # the figures of a run
    "figures", "draw", "compare_swing", "missing", "FIGURES", "FIGURE_SPECS", "FigureSpec", "goals", "load_position",
    "Signals",
    # several runs on one figure
    "overlay_figure", "overlay_signal", "OVERLAY_PANELS",
    # their look
    "heading", "foreign_fmus", "OWN_FMUS", "AXIS_STYLE", "pyplot", "stage_png", "DPI",
    # the animation
    "animate", "Scene", "Camera", "project", "frame_count", "frame_times", "DEFAULT_NAME", "GIF_MAX_FPS",
]
