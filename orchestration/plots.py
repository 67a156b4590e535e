"""Figures of a run, after the paper's Figs 8-13, and the scenario comparison of Fig. 11.

Every figure of :data:`FIGURE_SPECS` declares the columns it draws, named through
:mod:`cranefmi.contract`:

* ``needs``: without any of them the figure is not drawn.  An entry may be a tuple of
  alternatives, drawn from the first one recorded: the plant's true state, else its encoder
  reading (the line is then labelled "encoder").
* ``optional``: lines drawn when their columns are recorded (fig12's planned references,
  fig10's rate errors).

A figure drawn without some optional lines, or from an encoder instead of the true state, says
so in a footnote ("not recorded: ...", "encoder for ...").
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Union

import numpy as np

from cranefmi import contract

from .master import Results

Need = Union[str, tuple[str, ...]]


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


class _Signals:
    """The columns a figure reads, with a record of what it had to do without."""

    def __init__(self, results: Results):
        self.r = results
        self.not_recorded: list[str] = []
        self.instead: list[tuple[str, str]] = []        # (wanted, drawn instead)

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
                if i:
                    self.instead.append((columns[0], column))
                return self.r[column], i == 0
        raise KeyError(f"none of {', '.join(columns)} is recorded")

    def footnote(self, fig):
        notes = []
        if self.instead:
            notes.append("encoder for " + ", ".join(wanted for wanted, _ in self.instead))
        if self.not_recorded:
            notes.append("not recorded: " + ", ".join(self.not_recorded))
        if notes:
            fig.text(0.01, 0.005, "; ".join(notes), fontsize=7, va="bottom", ha="left")


def original_reference(r: Results, axis: str):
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


def _fig08(s: _Signals, title: str):
    plt, r = _plt(), s.r
    t, ts = r.time, r.time[:-1]                       # time of row k, of sample k
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    for ax, a in zip(axes, "xyl"):
        actual, true = s.first(*_true_or_encoder(a))
        ax.plot(t, actual, label="actual" if true else "encoder")
        ax.plot(ts, r[_c(f"{a}_ref")][1:], "--", label="reference")
        ax.set_ylabel(_LABELS[a])
        ax.grid(True)
    axes[0].legend()
    axes[0].set_title(f"Trajectories {title}")
    axes[-1].set_xlabel("time [s]")
    return fig


def _fig09(s: _Signals, title: str):
    plt, r = _plt(), s.r
    fig, ax = plt.subplots(figsize=(9, 4))
    for a in "xyl":
        ax.plot(r.time[:-1], r[_c(f"u_{a}")][1:], label=f"u_{a}")
    ax.axhline(24, color="k", lw=0.8, ls=":")
    ax.axhline(-24, color="k", lw=0.8, ls=":")
    ax.set_ylabel("voltage [V]")
    ax.set_xlabel("time [s]")
    ax.set_title(f"Control voltages {title}")
    ax.legend()
    ax.grid(True)
    return fig


def _fig10(s: _Signals, title: str):
    plt, r = _plt(), s.r
    t = r.time
    rates = {a: (s.get(_c(f"omega_{a}_est")), s.get(_c(f"omega_{a}"))) for a in "xy"}
    rates = {a: pair for a, pair in rates.items() if pair[0] is not None and pair[1] is not None}
    fig, axes = plt.subplots(2 if rates else 1, 1, figsize=(9, 6 if rates else 3.5), sharex=True, squeeze=False)
    axes = axes[:, 0]
    for a in "xy":
        axes[0].plot(t[1:], np.degrees(r[_c(f"theta_{a}_est")][1:] - r[_c(f"theta_{a}")][1:]), label=f"theta_{a}")
        if a in rates:
            est, true = rates[a]
            axes[1].plot(t[1:], np.degrees(est[1:] - true[1:]), label=f"omega_{a}")
    axes[0].set_ylabel("angle error [deg]")
    if rates:
        axes[1].set_ylabel("rate error [deg/s]")
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(f"Swing observer errors {title}")
    for ax in axes:
        ax.legend()
        ax.grid(True)
    return fig


def _fig11(s: _Signals, title: str):
    plt, r = _plt(), s.r
    fig, ax = plt.subplots(figsize=(9, 4))
    for a in "xy":
        theta, true = s.first(*_true_or_encoder(f"theta_{a}"))
        ax.plot(r.time, np.degrees(theta), label=f"theta_{a}" if true else f"theta_{a} (encoder)")
    ax.set_ylabel("swing [deg]")
    ax.set_xlabel("time [s]")
    ax.set_title(f"Load swing {title}")
    ax.legend()
    ax.grid(True)
    return fig


def _fig12(s: _Signals, title: str):
    plt, r = _plt(), s.r
    ts = r.time[:-1]
    planned = {a: s.get(_c(f"a_{a}_ref")) is not None for a in "xy"}
    commanded = {a: s.get(_c(f"a_{a}_cmd")) for a in "xy"}
    accelerations = any(planned.values()) or any(c is not None for c in commanded.values())
    rows = 3 if accelerations else 2
    fig, axes = plt.subplots(rows, 2, figsize=(11, 8 if accelerations else 5.6), sharex=True)
    for col, a in enumerate("xy"):
        if planned[a]:                                # colours fixed: a missing line keeps the others'
            d0, v0, a0 = original_reference(r, a)
            axes[0, col].plot(ts, d0, "--", color="C0", label="original")
            axes[1, col].plot(ts, v0, "--", color="C0")
            axes[2, col].plot(ts, a0, "--", color="C0")
        axes[0, col].plot(ts, r[_c(f"{a}_ref")][1:], color="C1", label="modified")
        axes[1, col].plot(ts, r[_c(f"v_{a}_ref")][1:], color="C1")
        if commanded[a] is not None:
            axes[2, col].plot(ts, commanded[a][1:], color="C1")
        axes[0, col].set_title(f"{'travelling' if a == 'x' else 'traversing'} {title}")
        axes[0, col].set_ylabel(f"{a}_ref [m]")
        axes[1, col].set_ylabel(f"v_{a}_ref [m/s]")
        if accelerations:
            axes[2, col].set_ylabel(f"a_{a} [m/s2]")
        axes[-1, col].set_xlabel("time [s]")
    axes[0, 0].legend()
    for ax in axes.flat:
        ax.grid(True)
    return fig


def _fig13(s: _Signals, title: str):
    plt, r = _plt(), s.r
    fig, ax = plt.subplots(figsize=(9, 4))
    for a in "xyl":
        actual, true = s.first(*_true_or_encoder(a))
        ax.plot(r.time[:-1], 1e3 * (r[_c(f"{a}_ref")][1:] - actual[:-1]),
                label=f"e_{a}" if true else f"e_{a} (vs encoder)")
    ax.set_ylabel("tracking error [mm]")
    ax.set_xlabel("time [s]")
    ax.set_title(f"Tracking errors {title}")
    ax.legend()
    ax.grid(True)
    return fig


@dataclass(frozen=True)
class FigureSpec:
    """One figure: its file, what it shows, the columns it needs and those it draws if recorded."""

    file: str
    description: str
    needs: tuple[Need, ...]
    optional: tuple[str, ...]
    draw: Callable[[_Signals, str], object]


_XYL = ("x", "y", "l")

#: the figures of a run, in order
FIGURE_SPECS: tuple[FigureSpec, ...] = (
    FigureSpec("fig08_trajectories.png",
               "actual vs reference trajectories: travelling x, traversing y, hoisting l (paper Fig. 8)",
               tuple(_c(f"{a}_ref") for a in _XYL) + tuple(_true_or_encoder(a) for a in _XYL), (), _fig08),
    FigureSpec("fig09_voltages.png", "control voltages u_x, u_y, u_l within +-24 V (paper Fig. 9)",
               tuple(_c(f"u_{a}") for a in _XYL), (), _fig09),
    FigureSpec("fig10_observer_errors.png",
               "swing observer errors of angle and rate, against the true angles (paper Fig. 10)",
               tuple(_c(f"theta_{a}_est") for a in "xy") + tuple(_c(f"theta_{a}") for a in "xy"),
               tuple(_c(f"omega_{a}_est") for a in "xy") + tuple(_c(f"omega_{a}") for a in "xy"), _fig10),
    FigureSpec("fig11_swing.png", "load swing theta_x, theta_y (paper Fig. 11, one scenario)",
               tuple(_true_or_encoder(f"theta_{a}") for a in "xy"), (), _fig11),
    FigureSpec("fig12_references.png",
               "original (planned) vs modified (swing-corrected, re-planned) trolley references: "
               "positions, velocities, accelerations (paper Fig. 12)",
               tuple(_c(n) for n in ("x_ref", "v_x_ref", "y_ref", "v_y_ref")),
               tuple(_c(n) for n in ("a_x_ref", "a_y_ref", "a_x_cmd", "a_y_cmd")), _fig12),
    FigureSpec("fig13_tracking_error.png", "trajectory tracking errors d_ref(k) - d(t_k) (paper Fig. 13)",
               tuple(_c(f"{a}_ref") for a in _XYL) + tuple(_true_or_encoder(a) for a in _XYL), (), _fig13),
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


def draw(file: str, results: Results, title: str = ""):
    """The matplotlib figure ``file`` of :data:`FIGURES` (KeyError naming the columns it misses)."""
    spec = _BY_FILE[file]
    gone = missing(spec, results)
    if gone:
        raise KeyError(f"{file} needs {', '.join(gone)}")
    signals = _Signals(results)
    fig = spec.draw(signals, title)
    signals.footnote(fig)
    return fig


def figures(r: Results, out_dir: Path, title: str = "") -> tuple[dict[Path, Path], list[dict]]:
    """Write the figures of ``FIGURES`` whose signals are recorded, under temporary names.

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
        staged[out / spec.file] = _save(draw(spec.file, r, title), out / spec.file)
    return staged, omitted


def compare_swing(runs: dict[str, Results], path: Path) -> Path:
    """Fig. 11 across scenarios: one panel per (trajectory, scenario); the encoder angles for a
    run without the true ones, no lines for a run with neither."""
    plt = _plt()
    keys = list(runs)
    fig, axes = plt.subplots(2, 3, figsize=(13, 6), sharey=True)
    for ax, key in zip(axes.flat, keys):
        r = runs[key]
        for a in "xy":
            column = next((c for c in _true_or_encoder(f"theta_{a}") if r.has(c)), None)
            if column is None:
                continue
            encoder = column != _c(f"theta_{a}")
            ax.plot(r.time, np.degrees(r[column]), label=f"theta_{a}" + (" (encoder)" if encoder else ""))
        ax.set_title(key)
        ax.grid(True)
        ax.set_xlabel("time [s]")
    axes[0, 0].set_ylabel("swing [deg]")
    axes[1, 0].set_ylabel("swing [deg]")
    if axes[0, 0].lines:
        axes[0, 0].legend()
    fig.tight_layout()
    tmp = _save(fig, Path(path))
    return tmp
