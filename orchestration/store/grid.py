"""The ``time`` column of a results CSV: each row's time on the step grid, as short as it is exact.

Row k of a run is at t_0 + k h.  In floating point that sum is often one unit in the last place
off the grid point a reader expects (``0.30000000000000004``); printed at full precision it would
read so.  The grid points have no more decimal places than h and t_0 have, so the time is
written as ``repr(round(t_0 + k h, digits))`` with ``digits`` those decimal places: ``0.3``, not
``0.30000000000000004``.  Only the time is rounded; every other column stays at full precision.
"""
from __future__ import annotations

from decimal import Decimal

import numpy as np

__all__ = ["time_digits", "grid_times", "format_rows"]

#: more decimal places than a double holds: a step such as 1/3 s is written at full precision
_MAX_DIGITS = 17


def _decimals(value: float) -> int:
    """The decimal places of the shortest representation of ``value`` (``0.01`` -> 2, ``1e-05`` -> 5)."""
    exponent = Decimal(repr(float(value))).as_tuple().exponent
    return max(0, -int(exponent)) if isinstance(exponent, int) else _MAX_DIGITS


def time_digits(step_size: float, start_time: float = 0.0) -> int:
    """The decimal places of the grid t_0 + k h: those of h or of t_0 [s], whichever has more."""
    return min(_MAX_DIGITS, max(_decimals(step_size), _decimals(start_time)))


def grid_times(times: np.ndarray, digits: int) -> list[str]:
    """``times`` [s] (grid points computed as t_0 + k h) as the CSV writes them."""
    return [repr(round(t, digits)) for t in np.asarray(times, dtype=float).tolist()]


def format_rows(times: np.ndarray, values: np.ndarray, digits: int) -> str:
    """CSV lines of ``time`` (its grid point, ``digits`` decimal places) and ``values`` (``%.17g``)."""
    stamps = grid_times(times, digits)
    rows = np.asarray(values, dtype=float).tolist()
    line = "%s" + ",%.17g" * (len(rows[0]) if rows else 0) + "\n"
    return (line * len(stamps)) % tuple(x for t, row in zip(stamps, rows) for x in (t, *row))
