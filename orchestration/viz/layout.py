"""What every figure of a run looks like: line styles, zone shading, titles, one legend below the
axes and the footnote under it.

* **Legends** sit outside the axes, in one figure legend below them, so they never cover data
  (:func:`finish`).
* **Titles** name the run, and the FMUs that ran when they are not the project's own
  (:func:`heading`, :func:`foreign_fmus`).
* The x (travelling) and y (traversing) axes, and the hoist l, have their own colour and line
  style in every figure (:data:`AXIS_STYLE`), so coinciding lines stay visible.
"""
from __future__ import annotations

import textwrap
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Optional

import matplotlib.patches as mpatches
from matplotlib.artist import Artist
from matplotlib.collections import PolyCollection
from matplotlib.figure import Figure
from matplotlib.legend import Legend
from matplotlib.text import Text
from matplotlib.ticker import AutoLocator

from cranefmi import contract
from orchestration.viz.figure import pyplot

__all__ = ["OWN_FMUS", "AXIS_STYLE", "ZONE_STYLE", "MOTION_STYLE", "HOIST_STYLE", "ZONE_ALPHA", "TIME", "MARGIN",
           "foreign_fmus", "heading", "new_figure", "zone_patches", "finish"]

#: the project's own FMU of every role; :func:`foreign_fmus` names the others in the titles
OWN_FMUS = {"plant": "CranePlant.fmu", "controller": "CraneController.fmu", "planner": "CranePlanner.fmu"}

#: line style of each axis
AXIS_STYLE = {"x": {"color": "tab:blue", "ls": "-"},
              "y": {"color": "tab:orange", "ls": "--"},
              "l": {"color": "tab:green", "ls": "-."}}
#: shading of the planner's zones: {zone: (label, colour)}, and of a transition found from the motion
ZONE_STYLE = {1: ("accelerating", "tab:green"), 2: ("constant velocity", "tab:blue"), 3: ("decelerating", "tab:red")}
MOTION_STYLE = ("moving (from the reference motion)", "tab:gray")
#: the hoist's own zones (hatched, so that they are not taken for the trolley's): {kind: (label, colour)}
HOIST_STYLE = {1: ("hoist accelerating", "tab:green"), 2: ("hoist at constant speed", "tab:blue"),
               3: ("hoist decelerating", "tab:red"), 4: ("hoist moving", "tab:gray")}
ZONE_ALPHA = 0.16
_HOIST_LABELS = {label for label, _ in HOIST_STYLE.values()}
#: the label of every time axis
TIME = "time [s]"
#: figure fraction between the bottom edge, the footnote and the legend
MARGIN = 0.004


def foreign_fmus(fmus: Optional[Mapping[str, object]]) -> dict[str, str]:
    """``{role: file name}`` of the FMUs in ``fmus`` ({role: path or file name}) that are not the
    project's own (:data:`OWN_FMUS`), roles in the contract's order."""
    if not fmus:
        return {}
    roles = [r for r in contract.ROLES if r in fmus] + [r for r in fmus if r not in contract.ROLES]
    out = {}
    for role in roles:
        name = Path(str(fmus[role])).name
        if name != OWN_FMUS.get(role):
            out[role] = name
    return out


def heading(name: str, title: str = "", fmus: Optional[Mapping[str, object]] = None) -> str:
    """A figure's title: what it shows, the run, and the FMUs that are not the project's own."""
    text = f"{name} {title}".strip()
    foreign = foreign_fmus(fmus)
    if foreign:
        text += "\nFMUs: " + "; ".join(f"{role} = {file}" for role, file in foreign.items())
    return text


def new_figure(rows: int = 1, cols: int = 1, figsize: tuple[float, float] = (9, 4), **kw: Any) -> tuple[Figure, Any]:
    """A figure and its grid of axes (always 2D), laid out by :func:`finish`."""
    return pyplot.subplots(rows, cols, figsize=figsize, squeeze=False, **kw)


def zone_patches(ax: Any, spans: list[tuple[float, float, str, str]]) -> None:
    """Shade ``spans`` (``(t0 [s], t1 [s], label, colour)``) behind the data over the axes' height:
    one collection per zone (gid ``"zone:<label>"``), hatched for the hoist's own zones."""
    groups: dict[tuple[str, str], list] = {}
    for t0, t1, label, colour in spans:
        groups.setdefault((label, colour), []).append([(t0, 0.0), (t0, 1.0), (t1, 1.0), (t1, 0.0)])
    for (label, colour), boxes in groups.items():
        hoist = label in _HOIST_LABELS
        patches = PolyCollection(boxes, transform=ax.get_xaxis_transform(), facecolors=colour, alpha=ZONE_ALPHA,
                                 edgecolors=colour if hoist else "none", linewidths=0, zorder=0,
                                 hatch="///" if hoist else None)
        patches.set_gid(f"zone:{label}")
        ax.add_collection(patches, autolim=False)


def _legend(fig: Figure, shaded: list[str], ncols: int) -> Optional[Legend]:
    """One legend for the figure: the lines of every axes (each label once), then the zones."""
    handles: list[Artist] = []
    labels: list[str] = []
    for ax in fig.axes:
        for artist in ax.get_legend_handles_labels()[0]:
            label = str(artist.get_label())
            if label and not label.startswith("_") and label not in labels:
                handles.append(artist)
                labels.append(label)
    styles = dict(ZONE_STYLE.values())
    styles[MOTION_STYLE[0]] = MOTION_STYLE[1]
    styles.update(HOIST_STYLE.values())
    for label in shaded:
        hatch = "///" if label in _HOIST_LABELS else None
        handles.append(mpatches.Patch(facecolor=styles[label], edgecolor=styles[label], alpha=min(1.0, 2.5 * ZONE_ALPHA),
                                      hatch=hatch, lw=0))
        labels.append(f"{label} zone" if label in dict(ZONE_STYLE.values()) else label)
    if not handles:
        return None
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    for n in range(min(ncols, len(handles)), 0, -1):       # as many columns as fit in the figure's width
        legend = fig.legend(handles, labels, loc="lower center", ncols=n, fontsize="small", frameon=False)
        if n == 1 or legend.get_window_extent(renderer).width <= 0.98 * fig.bbox.width:
            return legend
        legend.remove()
    return None


def _footnote(fig: Figure, text: Optional[str]) -> Optional[Text]:
    """The footnote at the bottom-left corner, wrapped to the figure's width; None without text."""
    if text is None:
        return None
    note = fig.text(0.01, MARGIN, text, fontsize=7, va="bottom", ha="left")
    width = note.get_window_extent(fig.canvas.get_renderer()).width  # type: ignore[attr-defined]
    if width > 0.97 * fig.bbox.width:
        chars = max(20, int(len(text) * 0.97 * fig.bbox.width / width))
        note.set_text("\n".join(textwrap.wrap(text, chars, break_on_hyphens=False)))
    return note


#: room [in] for the y tick labels and label left of a panel, the x tick labels and label below
#: it, the space between panels that share their x axis, and the edges of the figure
LEFT_IN, BELOW_IN, BETWEEN_IN, EDGE_IN = 0.95, 0.55, 0.16, 0.15


def _text_height(fig: Figure, text: Optional[Text], renderer: Any) -> float:
    """Height [in] of ``text`` (0 if it is None or empty)."""
    if text is None or not text.get_text():
        return 0.0
    return text.get_window_extent(renderer).height / fig.dpi


def _place_axes(fig: Figure, bottom: float, renderer: Any) -> None:
    """Lay the axes out above ``bottom`` (figure fraction) in fixed margins [in]: tick labels and
    axis labels outside the panels, the title and the panels' own titles above them.  A fixed
    layout rather than matplotlib's constrained one: it needs no drawing to find the margins,
    which otherwise costs more than drawing the figure."""
    width, height = fig.get_size_inches()
    axes = fig.axes
    spec = axes[0].get_subplotspec() if axes else None
    if spec is None:
        return
    gridspec = spec.get_gridspec()
    rows, cols = gridspec.get_geometry()
    flat = not hasattr(axes[0], "get_zlim")             # a 3D view has its labels inside its box
    titled = max((_text_height(fig, ax.title, renderer) for ax in axes), default=0.0)
    title = getattr(fig, "_suptitle", None)
    if title is not None:                               # its top at the edge, the panels below it
        title.set_y(1.0 - 0.5 * EDGE_IN / height)
        title.set_verticalalignment("top")
    top_in = EDGE_IN + _text_height(fig, title, renderer) + (titled + 0.08 if titled else 0)
    left_in, below_in = (LEFT_IN, BELOW_IN) if flat else (EDGE_IN, EDGE_IN)
    tall = height * (1.0 - bottom) - top_in - below_in
    wide = width - left_in - EDGE_IN
    between_h = BETWEEN_IN + (titled + 0.08 if titled and rows > 1 and any(ax.get_title() for ax in axes[cols:])
                              else 0.0)
    labelled = sum(1 for ax in axes if ax.xaxis.get_label().get_text()) > cols          # x labels inside
    between_h += BELOW_IN if labelled and rows > 1 else 0.0
    # y labels beside the first column only (shared y axes): the columns stand close together
    inner = [ax for ax in axes if (ax.get_subplotspec() or spec).colspan.start > 0]
    between_w = 0.0 if cols == 1 else (LEFT_IN if any(ax.get_ylabel() for ax in inner) else 0.3)
    panel_h = (tall - (rows - 1) * between_h) / rows
    panel_w = (wide - (cols - 1) * between_w) / cols
    fig.subplots_adjust(left=left_in / width, right=1.0 - EDGE_IN / width, bottom=bottom + below_in / height,
                        top=1.0 - top_in / height, hspace=between_h / panel_h if rows > 1 else 0.0,
                        wspace=between_w / panel_w if cols > 1 else 0.0)


class _InView(AutoLocator):
    """matplotlib's automatic ticks without those beyond the view: matplotlib makes a tick object for
    each (a fifth of them, the costliest part of a small panel) and never draws it."""

    def __call__(self) -> Any:
        ticks = super().__call__()
        vmin, vmax = sorted(self.axis.get_view_interval()) if self.axis is not None else (-1e300, 1e300)
        slack = 1e-3 * (vmax - vmin)                 # wider than matplotlib's own test of what it draws
        return [t for t in ticks if vmin - slack <= t <= vmax + slack]


def _ticks_in_view(fig: Figure) -> None:
    """:class:`_InView` for every automatic axis of the figure's 2D axes."""
    for ax in fig.axes:
        if hasattr(ax, "get_zlim"):
            continue
        for axis in (ax.xaxis, ax.yaxis):
            if type(axis.get_major_locator()) is AutoLocator:
                axis.set_major_locator(_InView())


def finish(fig: Figure, shaded: list[str], footnote: Optional[str] = None, ncols: int = 6) -> None:
    """Legend and footnote below the axes: the footnote at the bottom, the legend above it, and the
    axes (with their labels) laid out above both, so that neither covers any data.

    ``shaded``: the zone labels shaded on the axes, in order (they join the legend)."""
    _ticks_in_view(fig)
    legend, note = _legend(fig, shaded, ncols), _footnote(fig, footnote)
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    height = fig.bbox.height
    y = MARGIN
    if note is not None:
        y += note.get_window_extent(renderer).height / height + MARGIN
    if legend is not None:
        legend.set_bbox_to_anchor((0.5, y), transform=fig.transFigure)
        y += legend.get_window_extent(renderer).height / height + 2 * MARGIN
    _place_axes(fig, y, renderer)
