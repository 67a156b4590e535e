"""Every line over time is drawn from its min/max per pixel column.

A PNG of a few hundred pixels' width cannot show more than two values per pixel column: the
lowest and the highest.  :func:`envelope` keeps exactly those (in the order they occur, with
the first and the last sample), so a line of a million samples draws as fast as one of a
thousand and no extreme is lost, however short.  :func:`line` draws through it, over the
x-range the axes show.  A path (x against y, or in 3D) keeps a point only where it enters
another cell of a fine grid over its extent (:func:`path`).
"""
from __future__ import annotations

from typing import Any, Optional

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

__all__ = ["envelope", "columns_of", "line", "path"]

#: pixel columns assumed when the axes' width is not known
DEFAULT_COLUMNS = 1000


def envelope(t: np.ndarray, y: np.ndarray, columns: int) -> tuple[np.ndarray, np.ndarray]:
    """``(t, y)`` reduced to the first and last samples and, per group of consecutive samples
    (``columns`` groups), its lowest and highest, in time order.  Short lines come back whole.

    NaN samples are skipped within a group; a group of NaN only stays NaN (a gap in the line).
    """
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    n = y.size
    if n <= 2 * columns + 2:
        return t, y
    size = -(-n // columns)                       # samples per group
    groups = -(-n // size)
    padded = np.empty(groups * size)
    padded[:n], padded[n:] = y, y[-1]
    block = padded.reshape(groups, size)
    nan = np.isnan(block)
    low = np.argmin(np.where(nan, np.inf, block), axis=1)
    high = np.argmax(np.where(nan, -np.inf, block), axis=1)
    base = np.arange(groups) * size
    pairs = np.sort(np.column_stack([base + low, base + high]), axis=1).ravel()
    index = np.unique(np.r_[0, np.minimum(pairs, n - 1), n - 1])
    return t[index], y[index]


def columns_of(ax: Axes) -> int:
    """The pixel columns of ``ax`` as the figure is laid out now (at least 100)."""
    fig = ax.get_figure(root=True)
    if not isinstance(fig, Figure):
        return DEFAULT_COLUMNS
    width = ax.get_position().width * fig.get_figwidth() * fig.get_dpi()
    return max(100, int(width))


def line(ax: Axes, t: np.ndarray, y: np.ndarray, xlim: Optional[tuple[float, float]] = None,
         **style: Any) -> Line2D:
    """Plot ``y`` over ``t`` on ``ax`` from its :func:`envelope`, over ``xlim`` (the samples in
    it and one either side) when given; returns the line."""
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    if xlim is not None and t.size:
        a = max(int(np.searchsorted(t, xlim[0], side="left")) - 1, 0)
        b = min(int(np.searchsorted(t, xlim[1], side="right")) + 1, t.size)
        t, y = t[a:b], y[a:b]
    tt, yy = envelope(t, y, columns_of(ax))
    return ax.plot(tt, yy, **style)[0]


def path(*coordinates: np.ndarray, cells: int = 2000) -> list[np.ndarray]:
    """The points of a path (one array per coordinate) where it enters another cell of a grid of
    ``cells`` per coordinate over its extent, with the first and the last: what a figure can
    show of it (a cell is finer than a pixel), without the samples that stay within one cell."""
    arrays = [np.asarray(c, dtype=float) for c in coordinates]
    n = arrays[0].size
    if n <= 2 * cells:
        return arrays
    moved = np.zeros(n, dtype=bool)
    for c in arrays:
        lo, span = np.nanmin(c), np.nanmax(c) - np.nanmin(c)
        cell = np.floor((c - lo) * (cells / span)) if span > 0 else np.zeros(n)
        moved[1:] |= cell[1:] != cell[:-1]
    moved[0] = moved[-1] = True
    return [c[moved] for c in arrays]
