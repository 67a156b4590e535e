"""What the live status line of a crane run shows besides the pacing: the load's swing.

:class:`SwingGauge` is a gauge of :class:`orchestration.cosim.pacing.LiveStatus`: an observer
that, once the run has started, reads the swing angles in the latest recorded row.
"""
from __future__ import annotations

import math
from typing import Optional

from orchestration.cosim.observers import Observer, Reader, RunInfo
from orchestration.crane.signals import SWING


class SwingGauge(Observer):
    """The swing of the load, ``max(|theta_x|, |theta_y|)`` [deg], in the latest recorded row."""

    def __init__(self) -> None:
        self._readers: Optional[tuple[Reader, Reader]] = None

    def started(self, run: RunInfo) -> None:
        x, y = (run.latest(column) for column in SWING)
        self._readers = (x, y) if x is not None and y is not None else None

    def degrees(self) -> Optional[float]:
        """The swing now [deg]; None before the run started or when the run records no swing, NaN
        when an angle is not a finite number."""
        if self._readers is None:
            return None
        x, y = (read() for read in self._readers)
        # an angle that is not a number makes the swing unknown (max() would drop it or not,
        # depending on the order)
        return math.degrees(max(abs(x), abs(y))) if math.isfinite(x) and math.isfinite(y) else math.nan

    def text(self) -> str:
        """``swing  1.23 deg`` (``swing    -- deg`` when unknown or not finite)."""
        value = self.degrees()
        shown = "   --" if value is None or not math.isfinite(value) else f"{value:5.2f}"
        return f"swing {shown} deg"


__all__ = ["SwingGauge"]
