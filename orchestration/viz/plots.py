"""Figures of a run, after the paper's Figs 8-13, the load's path and swing amplitude, and the
scenario comparison of Fig. 11.

Every figure of :data:`FIGURE_SPECS` declares the columns it draws, named through
:mod:`cranefmi.contract`:

* ``needs``: without any of them the figure is not drawn.  An entry may be a tuple of
  alternatives, drawn from the first one recorded: the plant's true state, else its encoder
  reading (the line is then labelled "encoder").
* ``optional``: lines drawn when their columns are recorded (fig12's planned references,
  fig10's rate errors, the load's position, the planner's zones).

A figure drawn without some optional lines, or from an encoder instead of the true state, says
so in a footnote ("not recorded: ...", "encoder for ...").

Every figure follows the same rules:

* **Zones** are shaded lightly on every plot over time: the planner's accelerating,
  constant-velocity and decelerating zones when ``planner.zone`` is recorded, else the
  transitions found from the reference motion (:func:`orchestration.analysis.find_transitions`).
* **Legends** sit outside the axes, in one figure legend below them, so they never cover data.
* **Units** are in every axis label, as ``[unit]``.
* **Titles** name the run, and the FMUs that ran when they are not the project's own
  (``figures(..., fmus={role: FMU file})``, see :func:`foreign_fmus`).
* The x (travelling) and y (traversing) axes, and the hoist l, have their own colour and line
  style in every figure, so coinciding lines stay visible.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Mapping, Optional, Union

import numpy as np

from cranefmi import contract
from orchestration.analysis import find_transitions, pendulum_lengths
from orchestration.cosim.results import Results

if TYPE_CHECKING:                       # matplotlib is imported when a figure is drawn
    from matplotlib.figure import Figure

Need = Union[str, tuple[str, ...]]

#: the project's own FMU of every role; :func:`foreign_fmus` names the others in the titles
OWN_FMUS = {"plant": "CranePlant.fmu", "controller": "CraneController.fmu", "planner": "CranePlanner.fmu"}
#: gravity for the pendulum frequency w = sqrt(g / l) of the swing amplitude [m/s2]
G = 9.81

#: line style of each axis
AXIS_STYLE = {"x": {"color": "tab:blue", "ls": "-"},
              "y": {"color": "tab:orange", "ls": "--"},
              "l": {"color": "tab:green", "ls": "-."}}
#: shading of the planner's zones: {zone: (label, colour)}, and of a transition found from the motion
ZONE_STYLE = {1: ("accelerating", "tab:green"), 2: ("constant velocity", "tab:blue"), 3: ("decelerating", "tab:red")}
MOTION_STYLE = ("moving (from the reference motion)", "tab:gray")
ZONE_ALPHA = 0.09


def _c(name: str) -> str:
    return contract.column(name)


def _true_or_encoder(name: str) -> tuple[str, str]:
    """The plant's true ``name``, else its encoder reading ``name_meas``."""
    return _c(name), _c(f"{name}_meas")


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> Path:
    tmp = path.with_name(f".{path.name}.tmp")
    fig.savefig(tmp, dpi=110, format="png")
    _plt().close(fig)
    return tmp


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


def load_position(r: Results) -> tuple[Optional[np.ndarray], str]:
    """The load's position per row, ``(array (n, 3) or None, how)``.

    ``how`` is ``"recorded"`` (``plant.load_x/y/z``), ``"computed from <columns>"`` (as the plant
    computes it: x + l sin(theta_x) cos(theta_y), y + l sin(theta_y), -l cos(theta_x) cos(theta_y),
    from the true state or else the encoder readings), or ``"not recorded"`` (None).
    """
    load = [_c(f"load_{a}") for a in "xyz"]
    if all(r.has(c) for c in load):
        return np.column_stack([r[c] for c in load]), "recorded"
    used = []
    for name in ("x", "y", "l", "theta_x", "theta_y"):
        column = next((c for c in _true_or_encoder(name) if r.has(c)), None)
        if column is None:
            return None, "not recorded"
        used.append(column)
    x, y, l, tx, ty = (r[c] for c in used)
    xyz = np.column_stack([x + l * np.sin(tx) * np.cos(ty), y + l * np.sin(ty), -l * np.cos(tx) * np.cos(ty)])
    return xyz, "computed from " + ", ".join(used)


class _Signals:
    """The columns a figure reads, with a record of what it had to do without."""

    def __init__(self, results: Results):
        self.r = results
        self.not_recorded: list[str] = []
        self.instead: list[tuple[str, str]] = []        # (wanted, drawn instead)
        self.notes: list[str] = []
        self._spans: Optional[list[tuple[float, float, str, str]]] = None
        self.shaded: list[str] = []                     # zone labels drawn, in order

    def get(self, column: str):
        """The column, or None (noted) if it is not recorded."""
        if self.r.has(column):
            return self.r[column]
        if column not in self.not_recorded:
            self.not_recorded.append(column)
        return None

    def first(self, *columns: str):
        """(values, True if it is the first choice) of the first recorded of ``columns`` (a need of
        the figure: one of them is recorded)."""
        for i, column in enumerate(columns):
            if self.r.has(column):
                if i and (columns[0], column) not in self.instead:
                    self.instead.append((columns[0], column))
                return self.r[column], i == 0
        raise KeyError(f"none of {', '.join(columns)} is recorded")

    def note(self, text: str):
        if text not in self.notes:
            self.notes.append(text)

    def load(self):
        """The load's position (n, 3), or None; notes how it was found."""
        xyz, how = load_position(self.r)
        if xyz is None:
            for column in (_c("load_x"), _c("load_y"), _c("load_z")):
                self.get(column)
        elif how != "recorded":
            self.note(f"load {how}")
        return xyz

    def spans(self):
        """[(t_start, t_end, label, colour)] of the zones to shade (see the module's docstring)."""
        if self._spans is None:
            r, t = self.r, self.r.time
            self._spans = []
            if r.has(_c("zone")) and len(t) > 1:
                z = r[_c("zone")][1:].astype(int)                  # zone of sample k, [t_k, t_k+1)
                edges = np.flatnonzero(np.diff(z)) + 1
                for a, b in zip(np.r_[0, edges], np.r_[edges, z.size]):
                    if z[a] in ZONE_STYLE:
                        self._spans.append((t[a], t[b], *ZONE_STYLE[z[a]]))
            else:
                transitions, source = find_transitions(r)
                if source == "motion":
                    for tr in transitions:
                        stop = tr.end if tr.end is not None else tr.last + 1
                        self._spans.append((t[tr.first], t[min(stop, len(t) - 1)], *MOTION_STYLE))
                    self.note("zones from the reference motion (no planner.zone)")
        return self._spans

    def shade(self, ax):
        """Shade the zones on a time axis, behind the data."""
        for t0, t1, label, colour in self.spans():
            ax.axvspan(t0, t1, color=colour, alpha=ZONE_ALPHA, lw=0, zorder=0)
            if label not in self.shaded:
                self.shaded.append(label)
        if self.spans() == [] and not self.r.has(_c("zone")):
            self.get(_c("zone"))

    def footnote(self, fig):
        """The footnote text at the bottom-left corner, or None."""
        notes = []
        if self.instead:
            notes.append("encoder for " + ", ".join(wanted for wanted, _ in self.instead))
        if self.not_recorded:
            notes.append("not recorded: " + ", ".join(self.not_recorded))
        notes += self.notes
        if not notes:
            return None
        import textwrap

        text = "; ".join(notes)
        note = fig.text(0.01, _MARGIN, text, fontsize=7, va="bottom", ha="left")
        width = note.get_window_extent(fig.canvas.get_renderer()).width
        if width > 0.97 * fig.bbox.width:                 # wrapped to the figure's width
            chars = max(20, int(len(text) * 0.97 * fig.bbox.width / width))
            note.set_text("\n".join(textwrap.wrap(text, chars, break_on_hyphens=False)))
        return note


#: figure fraction between the bottom edge, the footnote and the legend
_MARGIN = 0.004


def _figure(rows=1, cols=1, figsize=(9, 4), **kw):
    plt = _plt()
    return plt.subplots(rows, cols, figsize=figsize, layout="constrained", squeeze=False, **kw)


def _legend(fig, s: _Signals, ncols: int = 6):
    """One legend for the figure: the lines of every axes (each label once), then the zones."""
    import matplotlib.patches as mpatches

    handles, labels = [], []
    for ax in fig.axes:
        for artist in ax.get_legend_handles_labels()[0]:
            label = artist.get_label()
            if label and not label.startswith("_") and label not in labels:
                handles.append(artist)
                labels.append(label)
    styles = dict(ZONE_STYLE.values())
    styles[MOTION_STYLE[0]] = MOTION_STYLE[1]
    for label in s.shaded:
        handles.append(mpatches.Patch(color=styles[label], alpha=min(1.0, 3 * ZONE_ALPHA), lw=0))
        labels.append(f"{label} zone" if label in dict(ZONE_STYLE.values()) else label)
    if not handles:
        return None
    renderer = fig.canvas.get_renderer()
    for n in range(min(ncols, len(handles)), 0, -1):       # as many columns as fit in the figure's width
        legend = fig.legend(handles, labels, loc="lower center", ncols=n, fontsize="small", frameon=False)
        if n == 1 or legend.get_window_extent(renderer).width <= 0.98 * fig.bbox.width:
            return legend
        legend.remove()


def _finish(fig, s: _Signals, ncols: int = 6):
    """Legend and footnote below the axes: the footnote at the bottom, the legend above it, and the
    axes (with their labels) laid out above both, so that neither covers any data."""
    legend, note = _legend(fig, s, ncols), s.footnote(fig)
    renderer = fig.canvas.get_renderer()
    height = fig.bbox.height
    y = _MARGIN
    if note is not None:
        y += note.get_window_extent(renderer).height / height + _MARGIN
    if legend is not None:
        legend.set_bbox_to_anchor((0.5, y), transform=fig.transFigure)
        y += legend.get_window_extent(renderer).height / height + 2 * _MARGIN
    fig.get_layout_engine().set(rect=(0.0, y, 1.0, 1.0 - y))


def original_reference(r: Results, axis: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Integrate the planned accelerations a_ref with the reference model (24)-(25)."""
    h = float(r.meta.get("step_size", 0.01))
    a = r[_c(f"a_{axis}_ref")][1:]
    d = np.empty(a.size + 1)
    v = np.empty(a.size + 1)
    d[0], v[0] = r[_c(f"{axis}_ref")][1], 0.0
    for k in range(a.size):
        d[k + 1] = d[k] + h * v[k]
        v[k + 1] = v[k] + h * a[k]
    return d[:-1], v[:-1], a


_LABELS = {"x": "travelling x [m]", "y": "traversing y [m]", "l": "rope length l [m]"}
_TIME = "time [s]"


def _fig08(s: _Signals):
    """Per axis: actual vs reference, and below it the tracking error that they hide."""
    r = s.r
    t, ts = r.time, r.time[:-1]                       # time of row k, of sample k
    plt = _plt()
    fig = plt.figure(figsize=(9, 10), layout="constrained")
    grid = fig.add_gridspec(6, 1, height_ratios=[3, 1.2] * 3)
    axes, first = [], None
    for i, a in enumerate("xyl"):
        ax = fig.add_subplot(grid[2 * i], sharex=first)
        first = first or ax
        err = fig.add_subplot(grid[2 * i + 1], sharex=first)
        axes += [ax, err]
        actual, true = s.first(*_true_or_encoder(a))
        reference = r[_c(f"{a}_ref")][1:]
        ax.plot(t, actual, color="tab:blue", lw=1.6, label="actual" if true else "encoder")
        ax.plot(ts, reference, color="black", ls="--", lw=1.0, label="reference")
        ax.set_ylabel(_LABELS[a])
        err.plot(ts, 1e3 * (reference - actual[:-1]), color="tab:red", lw=0.9,
                 label="tracking error d_ref(k) - d(t_k)" if true else "tracking error (vs encoder)")
        err.set_ylabel(f"e_{a} [mm]")
        for each in (ax, err):
            s.shade(each)
            each.grid(True)
            if each is not err or i < 2:
                each.tick_params(labelbottom=False)
    axes[-1].set_xlabel(_TIME)
    return fig


def _fig09(s: _Signals):
    r = s.r
    fig, axes = _figure()
    ax = axes[0, 0]
    for a in "xyl":
        ax.plot(r.time[:-1], r[_c(f"u_{a}")][1:], lw=1.0, label=f"u_{a}", **AXIS_STYLE[a])
    ax.axhline(24, color="k", lw=0.9, ls=":", label="±24 V limit")
    ax.axhline(-24, color="k", lw=0.9, ls=":", label="_nolegend_")
    ax.set_ylabel("voltage [V]")
    ax.set_xlabel(_TIME)
    s.shade(ax)
    ax.grid(True)
    return fig


def _fig10(s: _Signals):
    r = s.r
    t = r.time
    rates = {a: (s.get(_c(f"omega_{a}_est")), s.get(_c(f"omega_{a}"))) for a in "xy"}
    rates = {a: pair for a, pair in rates.items() if pair[0] is not None and pair[1] is not None}
    fig, axes = _figure(2 if rates else 1, 1, figsize=(9, 6.5 if rates else 4), sharex=True)
    axes = axes[:, 0]
    for a in "xy":
        axes[0].plot(t[1:], np.degrees(r[_c(f"theta_{a}_est")][1:] - r[_c(f"theta_{a}")][1:]), lw=0.8,
                     label=f"theta_{a}", **AXIS_STYLE[a])
        if a in rates:
            est, true = rates[a]
            axes[1].plot(t[1:], np.degrees(est[1:] - true[1:]), lw=0.8, label=f"omega_{a}", **AXIS_STYLE[a])
    axes[0].set_ylabel("angle error [deg]")
    if rates:
        axes[1].set_ylabel("rate error [deg/s]")
    axes[-1].set_xlabel(_TIME)
    for ax in axes:
        s.shade(ax)
        ax.grid(True)
    return fig


def _fig11(s: _Signals):
    r = s.r
    fig, axes = _figure()
    ax = axes[0, 0]
    for a in "xy":
        theta, true = s.first(*_true_or_encoder(f"theta_{a}"))
        ax.plot(r.time, np.degrees(theta), lw=1.0, label=f"theta_{a}" if true else f"theta_{a} (encoder)",
                **AXIS_STYLE[a])
    ax.set_ylabel("swing angle [deg]")
    ax.set_xlabel(_TIME)
    s.shade(ax)
    ax.grid(True)
    return fig


_COLUMN_TITLES = {"x": "travelling x", "y": "traversing y", "l": "hoisting l"}


def _fig12(s: _Signals):
    r = s.r
    ts = r.time[:-1]
    planned = {a: s.get(_c(f"a_{a}_ref")) is not None for a in "xy"}
    commanded = {a: s.get(_c(f"a_{a}_cmd")) for a in "xyl"}
    accelerations = any(planned.values()) or any(c is not None for c in commanded.values())
    rows = 3 if accelerations else 2
    fig, axes = _figure(rows, 3, figsize=(13, 8 if accelerations else 5.6), sharex=True)
    for col, a in enumerate("xyl"):
        if a in planned and planned[a]:              # colours fixed: a missing line keeps the others'
            d0, v0, a0 = original_reference(r, a)
            dashed = {"ls": "--", "color": "black", "lw": 0.9, "zorder": 3}    # on top: visible where equal
            axes[0, col].plot(ts, d0, label="original (planned)", **dashed)
            axes[1, col].plot(ts, v0, **dashed)
            axes[2, col].plot(ts, a0, **dashed)
        if a == "l":                                  # the hoist's reference is not swing-corrected
            style, label = {"color": AXIS_STYLE["l"]["color"], "ls": "-"}, "hoist reference"
        else:
            style, label = {"color": "tab:orange", "ls": "-"}, "modified (corrected, re-planned)"
        axes[0, col].plot(ts, r[_c(f"{a}_ref")][1:], lw=1.2, label=label, **style)
        axes[1, col].plot(ts, r[_c(f"v_{a}_ref")][1:], lw=1.2, **style)
        if commanded[a] is not None:
            axes[2, col].plot(ts, commanded[a][1:], lw=1.0, **style)
        axes[0, col].set_title(_COLUMN_TITLES[a], fontsize="medium")
        axes[0, col].set_ylabel(f"{a}_ref [m]")
        axes[1, col].set_ylabel(f"v_{a}_ref [m/s]")
        if accelerations:
            axes[2, col].set_ylabel(f"a_{a} [m/s²]")
        axes[-1, col].set_xlabel(_TIME)
    for ax in axes.flat:
        s.shade(ax)
        ax.grid(True)
    return fig


def _fig13(s: _Signals):
    r = s.r
    fig, axes = _figure()
    ax = axes[0, 0]
    for a in "xyl":
        actual, true = s.first(*_true_or_encoder(a))
        ax.plot(r.time[:-1], 1e3 * (r[_c(f"{a}_ref")][1:] - actual[:-1]), lw=1.0,
                label=f"e_{a}" if true else f"e_{a} (vs encoder)", **AXIS_STYLE[a])
    ax.set_ylabel("tracking error [mm]")
    ax.set_xlabel(_TIME)
    s.shade(ax)
    ax.grid(True)
    return fig


def goals(r: Results) -> list[tuple[int, float, float, float]]:
    """Where the reference rests at the end of every move: ``[(transition, x_ref, y_ref, l_ref)]``.

    The reference of the first sample after the transition's decelerating zone (or its first
    sample at rest, for transitions found from the motion); the last sample's for a transition
    the run did not finish.  Without any transition, the end of the run.
    """
    n = r.data.shape[0] - 1
    refs = [r[_c(f"{a}_ref")] for a in "xyl"]
    transitions, _ = find_transitions(r)
    out: list[tuple[int, float, float, float]] = []
    for t in transitions:
        sample = t.end if t.end is not None else t.last
        row = min(sample + 1, n)                      # sample k's reference is row k+1
        x, y, l = (float(v[row]) for v in refs)
        out.append((t.index, x, y, l))
    if not out:
        x, y, l = (float(v[-1]) for v in refs)
        out.append((0, x, y, l))
    return out


def _goal_marks(ax, r: Results, z=None):
    """Mark the goals (each point once, with the transitions that end there)."""
    points: dict[tuple, list[int]] = {}
    for n, gx, gy, gl in goals(r):
        key = (round(gx, 9), round(gy, 9)) + ((round(-gl, 9),) if z == "load" else ())
        points.setdefault(key, []).append(n)
    first = True
    for key, numbers in points.items():
        label = ("goal (transitions)" if z is None else "goal") if first else "_nolegend_"
        if z is None:
            ax.plot(*key, "X", color="black", ms=9, ls="none", label=label, zorder=5)
            ax.annotate(", ".join(str(n) for n in numbers if n), key, textcoords="offset points", xytext=(7, 6),
                        fontsize=7)
        else:
            zz = key[2] if z == "load" else 0.0
            ax.plot([key[0]], [key[1]], [zz], "X", color="black", ms=8, ls="none", label=label, zorder=5)
        first = False


def _paths(s: _Signals):
    """(trolley x, y, load (n, 3) or None) for the path figures."""
    x, _ = s.first(*_true_or_encoder("x"))
    y, _ = s.first(*_true_or_encoder("y"))
    return x, y, s.load()


def _fig_load_path_xy(s: _Signals):
    r = s.r
    x, y, load = _paths(s)
    fig, axes = _figure(figsize=(7.5, 7))
    ax = axes[0, 0]
    ax.plot(r[_c("x_ref")][1:], r[_c("y_ref")][1:], color="0.55", ls=":", lw=1.0, label="trolley reference")
    ax.plot(x, y, color="tab:blue", lw=1.6, label="trolley")
    if load is not None:
        ax.plot(load[:, 0], load[:, 1], color="tab:red", lw=0.8, label="load")
    ax.plot([x[0]], [y[0]], "o", color="tab:blue", mfc="none", ms=8, label="start")
    _goal_marks(ax, r)
    ax.set_xlabel("travelling x [m]")
    ax.set_ylabel("traversing y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True)
    return fig


def _fig_load_path_3d(s: _Signals):
    r = s.r
    x, y, load = _paths(s)
    plt = _plt()
    fig = plt.figure(figsize=(8, 7), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    ax.plot(x, y, np.zeros_like(x), color="tab:blue", lw=1.6, label="trolley")
    if load is not None:
        ax.plot(load[:, 0], load[:, 1], load[:, 2], color="tab:red", lw=0.8, label="load")
    _goal_marks(ax, r, z="trolley")
    if load is not None:
        _goal_marks(ax, r, z="load")
    ax.set_xlabel("travelling x [m]")
    ax.set_ylabel("traversing y [m]")
    ax.set_zlabel("height z [m]", labelpad=14)
    ax.tick_params(axis="z", pad=6)
    ax.view_init(elev=22, azim=-60)
    return fig


def _fig_swing_amplitude(s: _Signals):
    r = s.r
    rope, _ = s.first(*_true_or_encoder("l"))
    w = np.sqrt(G / pendulum_lengths(r, rope))
    fig, axes = _figure()
    ax = axes[0, 0]
    for a in "xy":
        amp = np.hypot(r[_c(f"theta_{a}")], r[_c(f"omega_{a}")] / w)
        ax.plot(r.time, np.degrees(amp), lw=1.0, label=f"A_{a}", **AXIS_STYLE[a])
    ax.set_ylabel("swing amplitude [deg]")
    ax.set_xlabel(_TIME)
    ax.set_ylim(bottom=0.0)
    s.shade(ax)
    ax.grid(True)
    return fig


@dataclass(frozen=True)
class FigureSpec:
    """One figure: its file, what it shows, the columns it needs and those it draws if recorded."""

    file: str
    description: str
    needs: tuple[Need, ...]
    optional: tuple[str, ...]
    draw: Callable[[_Signals], Figure]
    title: str = ""


_XYL = ("x", "y", "l")
_ZONE = (_c("zone"),)
_LOAD = tuple(_c(f"load_{a}") for a in "xyz")

#: the figures of a run, in order
FIGURE_SPECS: tuple[FigureSpec, ...] = (
    FigureSpec("fig08_trajectories.png",
               "actual vs reference trajectories: travelling x, traversing y, hoisting l, each with its "
               "tracking error (paper Fig. 8)",
               tuple(_c(f"{a}_ref") for a in _XYL) + tuple(_true_or_encoder(a) for a in _XYL), _ZONE, _fig08,
               "Trajectories"),
    FigureSpec("fig09_voltages.png", "control voltages u_x, u_y, u_l within +-24 V (paper Fig. 9)",
               tuple(_c(f"u_{a}") for a in _XYL), _ZONE, _fig09, "Control voltages"),
    FigureSpec("fig10_observer_errors.png",
               "swing observer errors of angle and rate, against the true angles (paper Fig. 10)",
               tuple(_c(f"theta_{a}_est") for a in "xy") + tuple(_c(f"theta_{a}") for a in "xy"),
               tuple(_c(f"omega_{a}_est") for a in "xy") + tuple(_c(f"omega_{a}") for a in "xy") + _ZONE, _fig10,
               "Swing observer errors"),
    FigureSpec("fig11_swing.png", "load swing theta_x, theta_y (paper Fig. 11, one scenario)",
               tuple(_true_or_encoder(f"theta_{a}") for a in "xy"), _ZONE, _fig11, "Load swing"),
    FigureSpec("fig12_references.png",
               "original (planned) vs modified (swing-corrected, re-planned) trolley references, and the "
               "hoist reference: positions, velocities, accelerations (paper Fig. 12)",
               tuple(_c(n) for n in ("x_ref", "v_x_ref", "y_ref", "v_y_ref", "l_ref", "v_l_ref")),
               tuple(_c(n) for n in ("a_x_ref", "a_y_ref", "a_x_cmd", "a_y_cmd", "a_l_cmd")) + _ZONE, _fig12,
               "References"),
    FigureSpec("fig13_tracking_error.png", "trajectory tracking errors d_ref(k) - d(t_k) (paper Fig. 13)",
               tuple(_c(f"{a}_ref") for a in _XYL) + tuple(_true_or_encoder(a) for a in _XYL), _ZONE, _fig13,
               "Tracking errors"),
    FigureSpec("fig_load_path_xy.png",
               "top view of the trolley's and the load's paths, with the goals where the reference rests",
               (_c("x_ref"), _c("y_ref"), _true_or_encoder("x"), _true_or_encoder("y")), _LOAD,
               _fig_load_path_xy, "Trolley and load paths, top view"),
    FigureSpec("fig_load_path_3d.png", "the trolley's and the load's paths in 3D, with the goals",
               (_c("x_ref"), _c("y_ref"), _c("l_ref"), _true_or_encoder("x"), _true_or_encoder("y")),
               _LOAD, _fig_load_path_3d, "Trolley and load paths"),
    FigureSpec("fig_swing_amplitude.png",
               "swing amplitude sqrt(theta^2 + (omega/w)^2), w = sqrt(g/L), L the pendulum's length, per axis",
               tuple(_c(f"theta_{a}") for a in "xy") + tuple(_c(f"omega_{a}") for a in "xy")
               + (_true_or_encoder("l"),), _ZONE, _fig_swing_amplitude,
               f"Swing amplitude √(θ² + (θ'/ω)²), ω = √(g/L), g = {G:g} m/s²"),
)

#: {file: what it shows}
FIGURES = {spec.file: spec.description for spec in FIGURE_SPECS}
_BY_FILE = {spec.file: spec for spec in FIGURE_SPECS}


def missing(spec: FigureSpec, results: Results) -> list[str]:
    """The columns whose absence keeps ``spec`` from being drawn (every alternative of a need)."""
    out = []
    for need in spec.needs:
        alternatives = (need,) if isinstance(need, str) else need
        if not any(results.has(c) for c in alternatives):
            out += [c for c in alternatives if c not in out]
    return out


def draw(file: str, results: Results, title: str = "", fmus: Optional[Mapping[str, object]] = None) -> Figure:
    """The matplotlib figure ``file`` of :data:`FIGURES` (KeyError naming the columns it misses).

    ``title`` names the run (e.g. ``"(fast-III)"``); ``fmus`` ({role: FMU path or file name}) is
    what ran, and the FMUs that are not the project's own are named in the title."""
    spec = _BY_FILE[file]
    gone = missing(spec, results)
    if gone:
        raise KeyError(f"{file} needs {', '.join(gone)}")
    signals = _Signals(results)
    fig = spec.draw(signals)
    fig.suptitle(heading(spec.title, title, fmus))
    _finish(fig, signals)
    return fig


def figures(r: Results, out_dir: Path, title: str = "",
            fmus: Optional[Mapping[str, object]] = None) -> tuple[dict[Path, Path], list[dict]]:
    """Write the figures of ``FIGURES`` whose signals are recorded, under temporary names.

    ``title`` names the run; ``fmus`` ({role: FMU path or file name}, e.g. the configuration's
    components) says what ran: the FMUs that are not the project's own are named in every title.

    Returns ``(staged, omitted)``: ``staged`` maps each final path to its temporary file (rename
    them to commit); ``omitted`` lists the figures not drawn, in order, as ``{"figure": file,
    "missing": [columns]}``.  A figure drawn without some optional lines is in ``staged`` and
    names what it lacks in its footnote.
    """
    out = Path(out_dir)
    staged, omitted = {}, []
    for spec in FIGURE_SPECS:
        gone = missing(spec, r)
        if gone:
            omitted.append({"figure": spec.file, "missing": gone})
            continue
        staged[out / spec.file] = _save(draw(spec.file, r, title, fmus), out / spec.file)
    return staged, omitted


def compare_swing(runs: dict[str, Results], path: Path) -> Path:
    """Fig. 11 across scenarios: one panel per (trajectory, scenario); the encoder angles for a
    run without the true ones, no lines for a run with neither."""
    keys = list(runs)
    fig, axes = _figure(2, 3, figsize=(13, 6.5), sharey=True)
    shaded = []
    for ax, key in zip(axes.flat, keys):
        r = runs[key]
        s = _Signals(r)
        for a in "xy":
            column = next((c for c in _true_or_encoder(f"theta_{a}") if r.has(c)), None)
            if column is None:
                continue
            encoder = column != _c(f"theta_{a}")
            ax.plot(r.time, np.degrees(r[column]), lw=0.9, label=f"theta_{a}" + (" (encoder)" if encoder else ""),
                    **AXIS_STYLE[a])
        s.shade(ax)
        shaded += [label for label in s.shaded if label not in shaded]
        ax.set_title(key, fontsize="medium")
        ax.grid(True)
        ax.set_xlabel(_TIME)
    for ax in axes[:, 0]:
        ax.set_ylabel("swing angle [deg]")
    fig.suptitle("Load swing by scenario")
    legend = _Signals(next(iter(runs.values()))) if runs else None
    if legend is not None:
        legend.shaded = shaded
        _finish(fig, legend, ncols=6)
    tmp = _save(fig, Path(path))
    return tmp
