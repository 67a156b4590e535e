"""The run's own facts among the metrics: simulated time and steps, the list of transitions, the
voltages, the re-planning of the decelerating zones, and what the run cost."""
from __future__ import annotations

from typing import Optional

import numpy as np

from orchestration.analysis.accumulator import Accumulator, RunContext, known, running_max
from orchestration.analysis.columns import AXES, REPLAN_BRANCH, REPLAN_COUNT, T_B_REPLAN, VOLTAGE, ZONE_DECEL
from orchestration.analysis.transitions import Chunk
from orchestration.cosim.results import Results

__all__ = ["RunFacts", "TransitionList", "Voltages", "Replanning", "ReplanCount", "Cost", "wall_time_split"]


class RunFacts(Accumulator):
    """Simulated time [s], steps, and whether the run completed."""

    def finish(self, run: RunContext, out: dict) -> None:
        r, stream = run.results, run.stream
        out["simulated_time_s"] = float(known(stream.t_last) - known(stream.t_first))
        out["steps"] = int(r.steps)
        out["complete"] = bool(r.complete)


class TransitionList(Accumulator):
    """The ``transitions`` list: one item per transition, which the per-transition metrics fill."""

    def finish(self, run: RunContext, out: dict) -> None:
        run.items = [{"transition": t.index, "start_s": t.first * run.h} for t in run.transitions]
        out["transitions"] = run.items


class Voltages(Accumulator):
    """The largest |u| per axis [V]."""

    def __init__(self) -> None:
        self.largest: dict[str, Optional[float]] = {a: None for a in AXES}

    def rows(self, chunk: Chunk) -> None:
        for a in AXES:
            self.largest[a] = running_max(self.largest[a], np.abs(chunk.row(VOLTAGE[a])))

    def finish(self, run: RunContext, out: dict) -> None:
        out["max_abs_u_V"] = {a: float(known(self.largest[a])) for a in AXES}


class Replanning(Accumulator):
    """t_b' and the Fig. 6 branch of every decelerating zone, from its first sample."""

    def finish(self, run: RunContext, out: dict) -> None:
        for t, item in zip(run.transitions, run.items):
            if ZONE_DECEL in t.zones:
                row = t.zones[ZONE_DECEL][0] + 1              # the decelerating zone's first sample
                item["t_b_replanned_s"] = float(run.at(t, T_B_REPLAN, row))
                item["replan_branch"] = int(run.at(t, REPLAN_BRANCH, row))


class ReplanCount(Accumulator):
    """The decelerating zones the planner re-planned, from the last row."""

    def finish(self, run: RunContext, out: dict) -> None:
        out["replan_count"] = int(run.last(REPLAN_COUNT))


def wall_time_split(results: Results) -> dict[str, Optional[float]]:
    """The run's wall time in parts [s]: ``startup`` (loading and initializing the FMUs, None if
    unknown), ``stepping`` (the steps alone), then each observer's share as
    ``results.meta["observers_s"]`` gives it ({label: seconds}, e.g. recording, pacing, display;
    :mod:`orchestration.cosim.timing`)."""
    startup = results.meta.get("startup_s")
    observers = {str(k): float(v) for k, v in (results.meta.get("observers_s") or {}).items()}
    stepping = max(0.0, float(results.wall_time) - (startup or 0.0) - sum(observers.values()))
    return {"startup": float(startup) if startup is not None else None, "stepping": stepping, **observers}


class Cost(Accumulator):
    """Wall time, start-up, microseconds per step of the stepping alone and the real-time factor."""

    def finish(self, run: RunContext, out: dict) -> None:
        r = run.results
        split = wall_time_split(r)
        out["wall_time_s"] = float(r.wall_time)
        out["startup_s"] = split["startup"]
        # the cost of stepping alone: loading and initializing the FMUs is paid once per run,
        # writing, pacing and showing the run are its observers'
        out["us_per_step"] = float(1e6 * (split["stepping"] or 0.0) / max(1, r.steps))
        out["real_time_factor"] = float(out["simulated_time_s"] / r.wall_time) if r.wall_time > 0 else None
