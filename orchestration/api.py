"""The Python API: run the crane from a notebook or a script, and look at the results.

``import orchestration`` gives these few names (loaded on first use)::

    import orchestration as crane

    base = crane.run()                                    # fast Scenario III, the paper's default
    mine = crane.run(fmus={"controller": "MyController.fmu"}, parameters={"plant.m": 1.5})
    base["plant.theta_x"]                                 # a numpy array, by contract name
    base.metrics["peak_swing_deg"]                        # the metrics, as a dict
    print(crane.compare({"paper": base, "mine": mine}))   # a Markdown table of their metrics

A run here writes nothing to disk unless ``out`` names a folder: then it is exactly what
``crane run --out`` writes (results.csv, metrics.json, figures), by the same code.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Mapping, Optional, Sequence

import numpy as np

from cranefmi import contract
from orchestration.analysis import compute
from orchestration.cosim.config import SystemConfig
from orchestration.cosim.errors import ConfigError
from orchestration.cosim.master import Master
from orchestration.cosim.results import Results
from orchestration.crane.naming import case_name
from orchestration.crane.overrides import with_parameters, with_renames
from orchestration.crane.scenarios import load_scenario_file, paper_case
from orchestration.studies.experiments import run_case

__all__ = ["Run", "case", "scenario", "run", "compare", "COMPARED"]


def case(trajectory: str = "fast", scenario: str = "III", coupling: str = "gauss-seidel") -> SystemConfig:
    """The configuration of one of the paper's six cases (``trajectory`` slow or fast, ``scenario`` I, II, III)."""
    return paper_case(trajectory, scenario, coupling=coupling)


def scenario(path: str | Path) -> SystemConfig:
    """The configuration of a scenario file (TOML, as ``crane run --config`` reads it)."""
    return load_scenario_file(path)[1]


def _nested(flat: Mapping[str, Any], what: str) -> dict[str, dict[str, Any]]:
    """``{"plant.m": 1.2}`` -> ``{"plant": {"m": 1.2}}``."""
    out: dict[str, dict[str, Any]] = {}
    for dotted, value in flat.items():
        component, dot, name = dotted.partition(".")
        if not dot or not component or not name:
            raise ConfigError(f"{what} {dotted!r}: write COMPONENT.NAME, e.g. plant.m")
        out.setdefault(component, {})[name] = value
    return out


def _with(config: SystemConfig, fmus: Optional[Mapping[str, str | Path]],
          parameters: Optional[Mapping[str, Any]], renames: Optional[Mapping[str, str]],
          stop_time: Optional[float], coupling: Optional[str]) -> SystemConfig:
    """``config`` with FMUs swapped, parameters set, variables renamed, a stop time and a coupling."""
    if fmus:
        unknown = sorted(set(fmus) - set(config.components))
        if unknown:
            raise ConfigError(f"fmus: no component {unknown[0]!r} (components: {', '.join(config.components)})")
        config = replace(config, components={**config.components, **{k: Path(v) for k, v in fmus.items()}})
    if parameters:
        config = with_parameters(config, _nested(parameters, "parameter"))
    if renames:
        config = with_renames(config, _nested(renames, "rename"))
    if stop_time is not None:
        config = replace(config, stop_time=stop_time, stop_when=None)
    if coupling is not None:
        config = replace(config, coupling=coupling)
    return config


@dataclass
class Run:
    """One finished run: its configuration, its recorded results and its metrics.

    ``run["plant.theta_x"]`` is a recorded column as a numpy array (renamed variables are
    found under their contract name); ``run["theta_x"]``, a contract signal by itself, is the
    column of the component that produces it.  ``run.time`` is the time of each row [s].
    """

    name: str
    config: SystemConfig
    results: Results
    metrics: dict

    @property
    def time(self) -> np.ndarray:
        return self.results.time

    @property
    def columns(self) -> list[str]:
        return list(self.results.columns)

    def _column(self, name: str) -> str:
        if name in self.results.columns:
            return name
        if contract.is_signal(name):
            for role in (contract.signal(name).producer, *contract.signal(name).consumers):
                if f"{role}.{name}" in self.results.columns:
                    return f"{role}.{name}"
        raise KeyError(f"{name!r} is not recorded; recorded: {', '.join(self.results.columns)}")

    def __getitem__(self, name: str) -> np.ndarray:
        return self.results[self._column(name)]

    def arrays(self) -> dict[str, np.ndarray]:
        """``{"time": ..., column: ...}``: every recorded column as a numpy array."""
        return {"time": self.results.time, **{c: self.results.data[:, j] for j, c in enumerate(self.results.columns)}}

    def frame(self) -> Any:
        """The results as a pandas DataFrame indexed by time [s] (pandas is optional)."""
        # pandas is not a dependency of the project: imported only when asked for
        import pandas as pd

        return pd.DataFrame(self.results.data, index=pd.Index(self.results.time, name="time"),
                            columns=self.results.columns)


def run(config: Optional[SystemConfig | str | Path] = None, *, trajectory: str = "fast", scenario: str = "III",
        fmus: Optional[Mapping[str, str | Path]] = None, parameters: Optional[Mapping[str, Any]] = None,
        renames: Optional[Mapping[str, str]] = None, stop_time: Optional[float] = None,
        coupling: Optional[str] = None, out: Optional[str | Path] = None, name: Optional[str] = None) -> Run:
    """Run a system and return its :class:`Run`.

    Parameters
    ----------
    config : SystemConfig, or path of a scenario file, optional
        What to run; default the paper's case ``trajectory``/``scenario``.
    fmus : {component: path}, optional
        Swap FMUs, e.g. ``{"controller": "MyController.fmu"}``.
    parameters : {"component.parameter": value}, optional
        Parameters to set, e.g. ``{"plant.m": 1.5}``.
    renames : {"component.own_name": "contract_name"}, optional
        Name mappings of a component whose variables are not named as the contract names them.
    stop_time : float, optional
        [s]; default the planner's end of the experiment.
    coupling : "gauss-seidel" or "jacobi", optional
    out : path, optional
        Write the run folder there (what ``crane run --out`` writes); default nothing is written.

    Raises
    ------
    ConfigError
        A configuration that cannot run, every problem listed.
    SimulationError, RunInterrupted
        A component failed, or the run was interrupted (both carry the partial results).
    """
    if config is None:
        cfg, label = case(trajectory, scenario), case_name(trajectory, scenario)
    elif isinstance(config, SystemConfig):
        cfg, label = config, "run"
    else:
        label, cfg = load_scenario_file(config)
    cfg = _with(cfg, fmus, parameters, renames, stop_time, coupling)
    label = name or label
    if out is not None:
        results, metrics, _ = run_case(label, cfg, Path(out), quiet=True)
        return Run(label, cfg, results, metrics)
    results = Master(cfg).run()
    return Run(label, cfg, results, compute(results))


#: the metrics :func:`compare` shows by default, with their labels
COMPARED = {
    "peak_swing_deg": "peak swing [deg]",
    "max_swing_amplitude_end_constant_deg": "swing amplitude, end of cruise [deg]",
    "max_end_of_transition_error_mm": "end-of-transition error [mm]",
    "rms_tracking_error_moving_mm": "RMS tracking error moving [mm]",
    "max_abs_u_V": "max abs(u) [V]",
}


def _cell(value: Any) -> str:
    if isinstance(value, dict):
        return ", ".join(f"{k} {_cell(v)}" for k, v in value.items())
    if isinstance(value, float):
        return f"{value:.4g}"
    return "" if value is None else str(value)


def compare(runs: Mapping[str, Run] | Sequence[Run], metrics: Optional[Sequence[str]] = None) -> str:
    """A Markdown table of the runs' metrics, a row per run (default metrics: :data:`COMPARED`)."""
    named = dict(runs) if isinstance(runs, Mapping) else {r.name: r for r in runs}
    keys = list(metrics) if metrics is not None else list(COMPARED)
    header = ["run", *(COMPARED.get(k, k) for k in keys)]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for label, r in named.items():
        lines.append("| " + " | ".join([label, *(_cell(r.metrics.get(k)) for k in keys)]) + " |")
    return "\n".join(lines)
