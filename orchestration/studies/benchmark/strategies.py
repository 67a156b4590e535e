"""The anti-sway strategies of the benchmark, the system each runs, and their check at start-up.

Every strategy runs the paper's experiment of the chosen trajectory (Table 2, three times
forward and back, 4 s dwell) on the same CranePlant: a paper case (whose presets apply to the
FMUs that declare them; the shaping planner has no ``swing_control``) with its planner and
controller FMUs, by their keys in the FMU catalogue (:data:`FMU_KEYS`,
:mod:`orchestration.crane.fmus`).  ``l_design`` is the fixed shapers' design length, default
the mean of the trajectory's l_low and l_high.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Optional

from orchestration.cosim.config import SystemConfig
from orchestration.cosim.errors import ConfigError, SimulationError
from orchestration.cosim.master import Master
from orchestration.cosim.names import did_you_mean
from orchestration.crane.scenarios import TRAJECTORIES, paper_case

__all__ = ["FMU_KEYS", "Strategy", "STRATEGIES", "BY_NAME", "select", "check_l_design", "strategy_config",
           "validate"]

#: the FMUs a benchmark uses, by their keys in the FMU catalogue
FMU_KEYS = ("plant", "controller", "planner", "shaper_planner", "lqr_controller")


@dataclass(frozen=True)
class Strategy:
    """One anti-sway strategy: which planner and controller, the paper case, their parameters."""

    name: str
    description: str
    scenario: str                   # the paper case whose presets apply
    planner: str = "planner"        # CATALOGUE key of the planner FMU
    controller: str = "controller"  # CATALOGUE key of the controller FMU
    planner_parameters: dict = field(default_factory=dict)
    controller_parameters: dict = field(default_factory=dict)

    @property
    def fixed_shaper(self) -> bool:
        return self.planner == "shaper_planner" and self.planner_parameters.get("frequency_mode") == 0


def _shaper(name: str, code: int, mode: int) -> Strategy:
    how = "designed at l_design" if mode == 0 else "scheduled on the reference rope length"
    return Strategy(f"{name}-{'fixed' if mode == 0 else 'scheduled'}",
                    f"{name} input shaper {how}, the paper's controller with feedforward", "II",
                    planner="shaper_planner", planner_parameters={"shaper": code, "frequency_mode": mode})


STRATEGIES: tuple[Strategy, ...] = (
    Strategy("paper-I", "the paper's Scenario I: state feedback only", "I"),
    Strategy("paper-II", "the paper's Scenario II: with the computed-torque feedforward", "II"),
    Strategy("paper-III", "the paper's Scenario III: feedforward and load swing control", "III"),
    _shaper("ZV", 0, 0), _shaper("ZVD", 1, 0), _shaper("EI", 2, 0),
    _shaper("ZV", 0, 1), _shaper("ZVD", 1, 1), _shaper("EI", 2, 1),
    Strategy("LQR", "gain-scheduled LQR anti-sway controller, the paper's planner without swing control", "II",
             controller="lqr_controller"),
)
BY_NAME = {s.name: s for s in STRATEGIES}

def select(names: Optional[list[str]] = None) -> list[Strategy]:
    """The strategies of ``names`` (all, in table order, for None); ConfigError for an unknown one."""
    if names is None:
        return list(STRATEGIES)
    unknown = [n for n in names if n not in BY_NAME]
    if unknown:
        raise ConfigError(f"unknown strategy {', '.join(repr(n) + did_you_mean(n, BY_NAME) for n in unknown)}; "
                          f"strategies are {', '.join(BY_NAME)}")
    if not names:
        raise ConfigError("no strategy selected")
    return [BY_NAME[n] for n in dict.fromkeys(names)]


def check_l_design(l_design: Optional[float]) -> None:
    """ConfigError unless ``l_design`` is None (the default) or a finite length > 0."""
    if l_design is None:
        return
    if isinstance(l_design, bool) or not isinstance(l_design, (int, float)) or not math.isfinite(l_design) \
            or not l_design > 0.0:
        raise ConfigError(f"l_design = {l_design!r} m: the fixed shapers' design length must be a finite length > 0 "
                          "(leave it out for the mean of the trajectory's l_low and l_high)")


def strategy_config(strategy: Strategy, trajectory: str, fmus: dict, l_design: Optional[float] = None,
                    planner: Optional[dict] = None, plant: Optional[dict] = None,
                    schedules: Sequence = ()) -> SystemConfig:
    """The SystemConfig of one strategy: a paper case with its planner and controller FMUs.

    ``planner`` and ``plant`` are further explicit parameters (every FMU must declare them);
    ``schedules`` drive free inputs (the gust).
    """
    cfg = paper_case(trajectory, strategy.scenario,
                     fmus={"plant": fmus["plant"], "controller": fmus[strategy.controller],
                           "planner": fmus[strategy.planner]})
    planner_params = {**strategy.planner_parameters, **(planner or {})}
    if l_design is not None and strategy.fixed_shaper:
        planner_params["l_design"] = float(l_design)
    params = {"planner": planner_params, "controller": dict(strategy.controller_parameters),
              "plant": dict(plant or {})}
    return replace(cfg, parameters={k: v for k, v in params.items() if v}, schedules=list(schedules))


def _refusal(err: SimulationError) -> str:
    return err.log if getattr(err, "log", None) else str(err)


def validate(strategies: list[Strategy], trajectory: str, fmus: dict, l_design: Optional[float]) -> None:
    """Build and initialize every strategy's system once; ConfigError naming the first refusal.

    Initialization is where an FMU refuses a configuration (a shaper that does not fit the
    move, weights the LQR design refuses); nothing is run.
    """
    if trajectory not in TRAJECTORIES:
        raise ConfigError(f"unknown trajectory {trajectory!r}; choose one of {', '.join(TRAJECTORIES)}")
    check_l_design(l_design)
    needed = sorted({"plant", *(s.planner for s in strategies), *(s.controller for s in strategies)},
                    key=FMU_KEYS.index)
    missing = [str(fmus[k]) for k in needed if not Path(fmus[k]).exists()]
    if missing:
        raise ConfigError(f"FMU file(s) {', '.join(missing)} do not exist; build them with `crane build`")
    for strategy in strategies:
        cfg = strategy_config(strategy, trajectory, fmus, l_design)
        try:
            Master(cfg).initial_values()
        except ConfigError as err:
            raise ConfigError(f"strategy {strategy.name}: {err}") from None
        except SimulationError as err:
            raise ConfigError(f"strategy {strategy.name}: the {err.component} refuses its configuration: "
                              f"{_refusal(err)}") from None
