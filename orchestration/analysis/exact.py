"""Exact sums: an RMS over a run whose value does not depend on how its rows were grouped."""
from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

__all__ = ["ExactSum"]


class ExactSum:
    """The exact sum of a stream of float64 values; :meth:`mean` rounds once.

    A finite double is ``M * 2**(e - 53)`` with an integer mantissa ``|M| < 2**53`` (``frexp``),
    and ``e - 53 >= -1126``; the sum is kept as one Python integer in units of ``2**-1126``.  It
    is exact, so it does not depend on the order of the values nor on how they are split into
    windows.  Non-finite values are summed apart (an inf or a NaN makes the mean inf or NaN, as
    numpy's would be)."""

    _UNIT = 1126
    _CHUNK = 1 << 24          # per bincount: 2**24 values of |hi| <= 2**27 stay exact in a double

    def __init__(self) -> None:
        self.total = 0
        self.special = 0.0

    def add(self, values: npt.ArrayLike) -> None:
        """Add every value of ``values`` (any shape)."""
        v = np.asarray(values, dtype=float).ravel()
        if not v.size:
            return
        finite = np.isfinite(v)
        if not finite.all():
            with np.errstate(invalid="ignore"):
                self.special = float(self.special + np.sum(v[~finite]))
            v = v[finite]
        for i in range(0, v.size, self._CHUNK):
            self._add(v[i:i + self._CHUNK])

    def _add(self, v: np.ndarray) -> None:
        if not v.size:
            return
        fraction, exponent = np.frexp(v)
        mantissa = np.ldexp(fraction, 53).astype(np.int64)           # exact: |M| < 2**53
        hi, lo = mantissa >> 26, mantissa & ((1 << 26) - 1)           # M = hi * 2**26 + lo
        exponents, which = np.unique(exponent, return_inverse=True)
        which = which.ravel()
        his = np.bincount(which, weights=hi, minlength=exponents.size)
        los = np.bincount(which, weights=lo, minlength=exponents.size)
        total = self.total
        for e, h, low in zip(exponents.tolist(), his.tolist(), los.tolist()):
            total += ((int(h) << 26) + int(low)) << (e - 53 + self._UNIT)
        self.total = total

    def mean(self, count: int) -> float:
        """The sum divided by ``count``, correctly rounded."""
        if self.special != 0.0 or math.isnan(self.special):
            return self.special / count
        try:
            return self.total / (int(count) << self._UNIT)
        except OverflowError:
            return math.copysign(math.inf, self.total)
