"""What a figure reads from a run's results, and what it had to do without.

Every figure names its columns through :mod:`cranefmi.contract` (:func:`column`).  A
:class:`Signals` hands them out and records what was missing, what an encoder reading stood in
for (:func:`true_or_encoder`) and how the load's position was found (:func:`load_position`), for
the footnote; it also shades the zones on every plot over time: the planner's accelerating,
constant-velocity and decelerating zones when ``planner.zone`` is recorded, else the transitions
found from the reference motion (:func:`orchestration.analysis.find_transitions`); the hoist's
own zones from its reference (:meth:`Signals.hoist_spans`).

Every line over time goes through :meth:`Signals.plot`: drawn from its min/max per pixel column
(:mod:`orchestration.viz.decimate`), at the time of the sample it holds (the row convention of
:mod:`orchestration.analysis.rows`: :meth:`Signals.held` for the planner's and the controller's
outputs), over the moves only when they fill a small part of a long run
(:meth:`Signals.window`; what lies beyond is named in the footnote if it exceeds what is shown).
"""
from __future__ import annotations

from typing import Any, Optional

import numpy as np
from matplotlib.axes import Axes

from cranefmi import contract
from orchestration.analysis import find_transitions
from orchestration.analysis.rows import held_time, rows_of
from orchestration.cosim.results import Results
from orchestration.viz import decimate
from orchestration.viz.layout import HOIST_STYLE, MOTION_STYLE, TIME, ZONE_STYLE, zone_patches

#: the moves fill less than this fraction of the run: the time axes show the moves only
ZOOM_BELOW = 0.25
#: time shown after the last move when zoomed, at least [s] (and a tenth of the moves' span)
ZOOM_AFTER_S = 5.0
#: the hoist's reference speed below this is at rest [m/s] (the sum of its accelerations leaves ~1e-17)
V_HOIST_REST = 1e-9

__all__ = ["column", "true_or_encoder", "load_position", "Signals"]


def column(name: str) -> str:
    """The results column of the contract signal ``name`` (``"x"`` -> ``"plant.x"``)."""
    return contract.column(name)


def true_or_encoder(name: str) -> tuple[str, str]:
    """The plant's true ``name``, else its encoder reading ``name_meas``."""
    return column(name), column(f"{name}_meas")


def load_position(r: Results) -> tuple[Optional[np.ndarray], str]:
    """The load's position per row, ``(array (n, 3) or None, how)``.

    ``how`` is ``"recorded"`` (``plant.load_x/y/z``), ``"computed from <columns>"`` (as the plant
    computes it: x + l sin(theta_x) cos(theta_y), y + l sin(theta_y), -l cos(theta_x) cos(theta_y),
    from the true state or else the encoder readings), or ``"not recorded"`` (None).
    """
    load = [column(f"load_{a}") for a in "xyz"]
    if all(r.has(c) for c in load):
        return np.column_stack([r[c] for c in load]), "recorded"
    used = []
    for name in ("x", "y", "l", "theta_x", "theta_y"):
        found = next((c for c in true_or_encoder(name) if r.has(c)), None)
        if found is None:
            return None, "not recorded"
        used.append(found)
    x, y, l, tx, ty = (r[c] for c in used)
    xyz = np.column_stack([x + l * np.sin(tx) * np.cos(ty), y + l * np.sin(ty), -l * np.cos(tx) * np.cos(ty)])
    return xyz, "computed from " + ", ".join(used)


class Signals:
    """The columns a figure reads, with a record of what it had to do without."""

    def __init__(self, results: Results):
        self.r = results
        self.not_recorded: list[str] = []
        self.instead: list[tuple[str, str]] = []        # (wanted, drawn instead)
        self.notes: list[str] = []
        self._spans: Optional[list[tuple[float, float, str, str]]] = None
        self.shaded: list[str] = []                     # zone labels drawn, in order
        self.rows = rows_of(results)
        self._window: Optional[tuple[Optional[tuple[float, float]]]] = None
        self._zoomed: set[int] = set()                  # the axes zoomed to the moves (marked once)

    def get(self, name: str) -> Optional[np.ndarray]:
        """The column, or None (noted) if it is not recorded."""
        if self.r.has(name):
            return self.r[name]
        if name not in self.not_recorded:
            self.not_recorded.append(name)
        return None

    def first(self, *columns: str) -> tuple[np.ndarray, bool]:
        """(values, True if it is the first choice) of the first recorded of ``columns`` (a need of
        the figure: one of them is recorded)."""
        for i, name in enumerate(columns):
            if self.r.has(name):
                if i and (columns[0], name) not in self.instead:
                    self.instead.append((columns[0], name))
                return self.r[name], i == 0
        raise KeyError(f"none of {', '.join(columns)} is recorded")

    def note(self, text: str) -> None:
        if text not in self.notes:
            self.notes.append(text)

    def load(self) -> Optional[np.ndarray]:
        """The load's position (n, 3), or None; notes how it was found."""
        xyz, how = load_position(self.r)
        if xyz is None:
            for name in (column("load_x"), column("load_y"), column("load_z")):
                self.get(name)
        elif how != "recorded":
            self.note(f"load {how}")
        return xyz

    def held(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """(time [s], values) of a planner's or a controller's column: row m's value at t_m - h."""
        return held_time(self.r, self.rows), self.r[name][1:]

    def window(self) -> Optional[tuple[float, float]]:
        """The time range the axes show when the moves fill less than :data:`ZOOM_BELOW` of the run
        (from the first move's start to a little after the last's end), else None (all of it)."""
        if self._window is None:
            t = self.r.time
            spans = self.spans()
            shown = None
            if spans and t.size > 1:
                start, end = min(a for a, _, _, _ in spans), max(b for _, b, _, _ in spans)
                run = float(t[-1] - t[0])
                if run > 0 and (end - start) < ZOOM_BELOW * run:
                    after = max(ZOOM_AFTER_S, 0.1 * (end - start))
                    shown = (max(float(t[0]), start - 0.02 * (end - start)), min(float(t[-1]), end + after))
                    self.note(f"time axes zoomed to the moves, {shown[0]:g}-{shown[1]:g} s of a run of "
                              f"{t[0]:g}-{t[-1]:g} s")
            self._window = (shown,)
        return self._window[0]

    def plot(self, ax: Axes, t: np.ndarray, y: np.ndarray, **style: Any) -> None:
        """Draw ``y`` over ``t`` from its min/max per pixel column, over :meth:`window`; a part
        beyond the window that reaches past what is shown is named in the footnote."""
        shown = self.window()
        decimate.line(ax, t, y, xlim=shown, **style)
        if shown is None:
            return
        inside = (t >= shown[0]) & (t <= shown[1])
        if inside.all() or not inside.any():
            return
        outside, within = y[~inside], y[inside]
        lo, hi = np.nanmin(within), np.nanmax(within)
        margin = 0.01 * max(hi - lo, 1e-300)
        if np.nanmin(outside) < lo - margin or np.nanmax(outside) > hi + margin:
            label = style.get("label") or ax.get_ylabel() or "a line"
            self.note(f"beyond the zoom, {label} reaches {np.nanmin(outside):.3g} to {np.nanmax(outside):.3g}")

    def spans(self) -> list[tuple[float, float, str, str]]:
        """[(t_start, t_end, label, colour)] of the zones to shade (see the module's docstring)."""
        if self._spans is None:
            r, t = self.r, self.r.time
            self._spans = []
            if r.has(column("zone")) and len(t) > 1:
                z = r[column("zone")][1:].astype(int)              # zone of sample k, [t_k, t_k+1)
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

    def hoist_spans(self) -> list[tuple[float, float, str, str]]:
        """The hoist's own zones, from its reference velocity and commanded acceleration (held
        values): accelerating where they share a sign, decelerating where they do not, constant
        speed where it moves without accelerating; "hoist moving" without ``a_l_cmd``."""
        v_name, a_name = column("v_l_ref"), column("a_l_cmd")
        if not self.r.has(v_name):
            return []
        t, v = self.held(v_name)
        a = self.r[a_name][1:] if self.r.has(a_name) else None
        moving = np.abs(v) > V_HOIST_REST
        if a is None:
            kind = np.where(moving, 4, 0)
        else:
            kind = np.where(a * v > 0, 1, np.where(a * v < 0, 3, 2))
            kind = np.where(moving, kind, np.where(a != 0.0, 1, 0))     # from rest: accelerating
        if t.size < 2:
            return []
        end = np.r_[t[1:], t[-1] + (t[-1] - t[-2])]
        edges = np.flatnonzero(np.diff(kind)) + 1
        return [(float(t[a0]), float(end[b0 - 1]), *HOIST_STYLE[int(kind[a0])])
                for a0, b0 in zip(np.r_[0, edges], np.r_[edges, kind.size]) if kind[a0] in HOIST_STYLE]

    def shade(self, ax: Any, hoist: bool = False) -> None:
        """Shade the zones on a time axis, behind the data (the hoist's own zones if ``hoist``),
        and show :meth:`window` of the run."""
        spans = self.hoist_spans() if hoist else self.spans()
        zone_patches(ax, spans)
        for _, _, label, _ in spans:
            if label not in self.shaded:
                self.shaded.append(label)
        shown = self.window()
        if shown is not None and id(ax) not in self._zoomed:
            ax.set_xlim(*shown)
            ax.text(0.995, 0.96, f"run goes on to {self.r.time[-1]:g} s ▸", transform=ax.transAxes, ha="right",
                    va="top", fontsize=7, color="0.25", bbox={"facecolor": "white", "alpha": 0.8, "lw": 0})
            self._zoomed.add(id(ax))
        if not hoist and self.spans() == [] and not self.r.has(column("zone")):
            self.get(column("zone"))

    def thinned(self, short: bool = False) -> Optional[str]:
        """The title's line for a thinned record (every n-th step; ``short``: just that), else None."""
        rows = self.rows
        if not rows.thinned:
            return None
        of = f" of {rows.steps}" if rows.steps else ""
        n = rows.every
        if short:
            return f"thinned: every {_ordinal(n)} step"
        decimated = self.r.meta.get("decimated") or {}
        extremes = " and the extremes between" if decimated.get("extremes") else ""
        changing = int(decimated.get("changing_every") or n)
        if changing < n:
            # the copy keeps the stretches where the run changes at a finer rate than its steady ones
            where = "every step" if changing == 1 else f"every {_ordinal(changing)} step"
            return (f"thinned record: {where} where the run changes, every {_ordinal(n)} step{of} "
                    f"({n * rows.h:g} s) elsewhere{extremes}, min/max per pixel column")
        return f"thinned record: every {_ordinal(n)} step{of} ({n * rows.h:g} s){extremes}, min/max per pixel column"

    def footnote(self) -> Optional[str]:
        """What the figure did without (the encoders it drew instead, the columns not recorded, the
        notes), for the footnote; None if nothing."""
        notes = []
        if self.instead:
            notes.append("encoder for " + ", ".join(wanted for wanted, _ in self.instead))
        if self.not_recorded:
            notes.append("not recorded: " + ", ".join(self.not_recorded))
        notes += self.notes
        return "; ".join(notes) if notes else None

    def over_time(self, ax: Axes, ylabel: str, xlabel: bool = True, hoist: bool = False) -> None:
        """The usual end of a plot over time: its labels, the zones shaded, a grid."""
        ax.set_ylabel(ylabel)
        if xlabel:
            ax.set_xlabel(TIME)
        self.shade(ax, hoist)
        ax.grid(True)


def _ordinal(n: int) -> str:
    """``n`` with its English ordinal suffix: 1st, 2nd, 3rd, 11th, 32nd."""
    suffix = "th" if 10 <= n % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")
    return f"{n}{suffix}"
