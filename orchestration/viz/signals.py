"""What a figure reads from a run's results, and what it had to do without.

Every figure names its columns through :mod:`cranefmi.contract` (:func:`column`).  A
:class:`Signals` hands them out and records what was missing, what an encoder reading stood in
for (:func:`true_or_encoder`) and how the load's position was found (:func:`load_position`), for
the footnote; it also shades the zones on every plot over time: the planner's accelerating,
constant-velocity and decelerating zones when ``planner.zone`` is recorded, else the transitions
found from the reference motion (:func:`orchestration.analysis.find_transitions`).
"""
from __future__ import annotations

from typing import Any, Optional

import numpy as np
from matplotlib.axes import Axes

from cranefmi import contract
from orchestration.analysis import find_transitions
from orchestration.cosim.results import Results
from orchestration.viz.layout import MOTION_STYLE, TIME, ZONE_ALPHA, ZONE_STYLE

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

    def shade(self, ax: Any) -> None:
        """Shade the zones on a time axis, behind the data."""
        for t0, t1, label, colour in self.spans():
            ax.axvspan(t0, t1, color=colour, alpha=ZONE_ALPHA, lw=0, zorder=0)
            if label not in self.shaded:
                self.shaded.append(label)
        if self.spans() == [] and not self.r.has(column("zone")):
            self.get(column("zone"))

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

    def over_time(self, ax: Axes, ylabel: str) -> None:
        """The usual end of a plot over time: its labels, the zones shaded, a grid."""
        ax.set_ylabel(ylabel)
        ax.set_xlabel(TIME)
        self.shade(ax)
        ax.grid(True)
