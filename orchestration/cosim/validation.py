"""Start-up validation: a :class:`SystemConfig` checked against the FMUs it names.

:func:`validate` reads every model description, applies the name mappings, connects the
system by the rules of :mod:`orchestration.cosim.system`, resolves parameters and presets, the
initial-state links, the schedules and the stop rule, and raises one :class:`ConfigError`
that lists every problem found.  Nothing is loaded or run: the result, a :class:`System`,
is what a master runs.
"""
from __future__ import annotations

from typing import Optional

import numpy as np

from orchestration.cosim.config import COUPLINGS, SystemConfig, check_stop_time, coerce
from orchestration.cosim.errors import ConfigError
from orchestration.cosim.names import did_you_mean
from orchestration.cosim.system import (
    ComponentInfo,
    Connection,
    apply_renames,
    connect,
    connect_explicit,
    infer_renames,
    load_component,
)


class System:
    """A validated system: what a master needs to run a :class:`SystemConfig`.

    Attributes
    ----------
    infos : list of ComponentInfo
        The components in dataflow order, name mappings applied.
    connections : list of Connection
    parameters : {component: {parameter: value}}
        Every value the run sets: the presets that apply, then the explicit parameters.
    init_links : list of (source, output, target, parameter)
        The initial-state links that apply.
    skipped : list of dict
        Presets and links that do not apply, and why.
    warnings : list of str
    renames : {component: {own name: system name}}
    stop_time, stop_when, stop_estimate, stop_rule
        The stop rule resolved: a time [s], a Boolean output, an end estimate, and a sentence.
    """

    def __init__(self, config: SystemConfig):
        if config.coupling not in COUPLINGS:
            raise ConfigError(f"unknown coupling {config.coupling!r}; choose one of {', '.join(COUPLINGS)}")
        if not config.step_size > 0:
            raise ConfigError(f"step size must be positive, got {config.step_size}")
        self.config = config
        rules = config.rules
        infos = [load_component(name, path, rules.role_of(name)) for name, path in config.components.items()]
        renames = {comp: dict(m) for comp, m in config.renames.items()}
        if config.connections is not None:
            for comp, mapping in infer_renames(infos, config.connections, rules).items():
                renames.setdefault(comp, {}).update(mapping)
        self.infos, problems = apply_renames(infos, renames)
        self.renames = {c.name: dict(c.renames) for c in self.infos if c.renames}
        schedule_targets = [s.target for s in config.schedules]
        free = set(config.free_inputs) | set(schedule_targets)
        try:
            if config.connections is None:
                wiring = connect(self.infos, free, rules, config.allow_unconnected)
            else:
                wiring = connect_explicit(self.infos, config.connections, free, rules, config.allow_unconnected)
        except ConfigError as err:
            problems += err.problems
            wiring = None
        #: what the run reports about its system: warnings, presets and links skipped, stop rule
        self.warnings: list[str] = list(wiring.warnings) if wiring else []
        self.connections: list[Connection] = wiring.connections if wiring else []
        self.skipped: list[dict] = []
        problems += self._check_parameters()
        problems += self._check_schedules()
        problems += self._resolve_stop()
        if problems:
            raise ConfigError(list(dict.fromkeys(problems)))

    # -- start-up validation ------------------------------------------------------------
    def _check_parameters(self) -> list[str]:
        """Explicit parameters must exist; presets and init links apply where they can."""
        by_name = {i.name: i for i in self.infos}
        problems = []
        self.parameters: dict[str, dict[str, object]] = {}
        for comp, params in self.config.presets.items():
            for name, value in params.items():
                reason = self._preset_refusal(by_name.get(comp), comp, name, value)
                if reason:
                    self.skipped.append({"preset": f"{comp}.{name}", "value": value, "reason": reason})
                else:
                    self.parameters.setdefault(comp, {})[name] = value
        for comp, params in self.config.parameters.items():
            if comp not in by_name:
                problems.append(f"parameters given for unknown component {comp!r}{did_you_mean(comp, by_name)}")
                continue
            for name, value in params.items():
                var = by_name[comp].variable(name)
                if var is None:
                    problems.append(f"{comp} ({by_name[comp].path.name}) has no variable {name!r}"
                                    + did_you_mean(name, by_name[comp].ports("parameter")))
                elif var.causality != "parameter":
                    problems.append(f"{comp}.{name} is a {var.causality}, not a parameter")
                else:
                    try:
                        coerce(var, value, f"{comp}.{name}")
                    except ConfigError as err:
                        problems.append(str(err))
                    self.parameters.setdefault(comp, {})[name] = value

        def declares(comp: str, name: str, causality: str) -> bool:
            var = by_name[comp].variable(name) if comp in by_name else None
            return var is not None and var.causality == causality

        self.init_links = []
        for link in self.config.init_links:
            src, out, dst, param = link
            missing = [f"{comp} has no {causality} {name!r}" for comp, name, causality in
                       ((src, out, "output"), (dst, param, "parameter"))
                       if not declares(comp, name, causality)]
            if missing:
                self.skipped.append({"preset": f"{dst}.{param} = {src}.{out}", "value": None,
                                     "reason": "; ".join(missing)})
            else:
                self.init_links.append(link)
        return problems

    @staticmethod
    def _preset_refusal(info: Optional[ComponentInfo], comp: str, name: str, value) -> Optional[str]:
        """Why a preset does not apply to ``info`` (None: it applies)."""
        if info is None:
            return f"no component {comp!r}"
        var = info.variable(name)
        if var is None or var.causality != "parameter":
            return f"{info.path.name} has no parameter {name!r}"
        try:
            coerce(var, value, f"{comp}.{name}")
        except ConfigError:
            return f"{info.path.name} declares {name!r} as {var.type}"
        return None

    def _check_schedules(self) -> list[str]:
        by_name = {i.name: i for i in self.infos}
        problems = []
        for s in self.config.schedules:
            comp, _, name = s.target.partition(".")
            var = by_name[comp].variable(name) if comp in by_name else None
            if var is None or var.causality != "input" or var.type != "Real":
                inputs = [f"{i.name}.{k}" for i in self.infos for k in i.ports("input")]
                problems.append(f"schedule target {s.target} is not a Real input of a component"
                                + did_you_mean(s.target, inputs))
            elif len(s.times) != len(s.values) or not s.times:
                problems.append(f"schedule for {s.target}: times and values must be non-empty and of equal length")
            elif any(b < a for a, b in zip(s.times, s.times[1:])):
                problems.append(f"schedule for {s.target}: times must be increasing")
            else:
                bad = [v for v in list(s.times) + list(s.values) if not np.isfinite(v)]
                if bad:
                    problems.append(f"schedule for {s.target}: times and values must be finite numbers, "
                                    f"got {bad[0]}")
        return problems

    def _resolve_stop(self) -> list[str]:
        """The run's end: the stop time, else a Boolean output, else a DefaultExperiment stopTime."""
        cfg = self.config
        self.stop_time, self.stop_when, self.stop_estimate = cfg.stop_time, None, None
        by_name = {i.name: i for i in self.infos}
        if cfg.stop_estimate is not None:
            comp, name = cfg.stop_estimate
            if comp in by_name and by_name[comp].variable(name) is not None:
                self.stop_estimate = cfg.stop_estimate
        if cfg.stop_time is not None:
            self.stop_rule = f"stop time {cfg.stop_time!r} s"
            return check_stop_time(cfg.stop_time, cfg.start_time, cfg.step_size)
        if cfg.stop_when is None:
            self.stop_rule = f"at most {cfg.max_time:g} s"
            return []
        comp, name = cfg.stop_when
        info = by_name.get(comp)
        if info is None:
            return [f"stop condition names unknown component {comp!r}"]
        var = info.variable(name)
        if var is not None and var.causality == "output" and var.type == "Boolean":
            self.stop_when = cfg.stop_when
            self.stop_rule = f"when {comp}.{name} becomes true (at most {cfg.max_time:g} s)"
            return []
        experiment = info.model_description.defaultExperiment
        stop = getattr(experiment, "stopTime", None) if experiment is not None else None
        if stop is not None:
            self.stop_time = float(stop)
            self.stop_rule = f"the DefaultExperiment stopTime {self.stop_time:g} s of {info.label}"
            return [f"{info.label}: DefaultExperiment {p}" for p in
                    check_stop_time(self.stop_time, cfg.start_time, cfg.step_size)]
        return [f"{info.label} has no Boolean output {name!r} and no DefaultExperiment stopTime: "
                "give the stop time (--stop-time SECONDS, or stop_time in a scenario file)"]



def validate(config: SystemConfig) -> System:
    """The validated :class:`System` of ``config``, or ConfigError listing every problem."""
    return System(config)
