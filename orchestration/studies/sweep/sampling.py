"""Samples and tasks: every run's drawn values, its system, and the task a worker runs.

Every sample is drawn in the driver from ``numpy.random.default_rng(seed)`` before anything is
submitted, column by column in file order (distributions, then the gust's amplitude,
direction, start and duration), ``runs`` values at a time.  So the same file and seed give the
same tasks, whatever runs them.
"""
from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np

from orchestration.cosim.config import Schedule, SystemConfig
from orchestration.cosim.master import Master
from orchestration.studies.sweep.constraints import check_constraints
from orchestration.studies.sweep.distributions import Distribution
from orchestration.studies.sweep.spec import GUST_KEYS, GUST_TARGETS, SweepSpec
from orchestration.studies.sweep.worker import Task


def noise_seed_of(seed: int, index: int) -> int:
    """The plant's noise_seed of run ``index`` of a sweep with ``seed`` (31 bits)."""
    return int(np.random.SeedSequence([seed, index]).generate_state(1)[0] >> 1)


def draw_samples(spec: SweepSpec) -> list[dict[str, Any]]:
    """Every run's drawn values {column: value}, from ``default_rng(seed)``, in column order."""
    rng = np.random.default_rng(spec.seed)
    columns: dict[str, list] = {}
    for label, dist in spec.distributions:
        columns[label] = dist.draw(rng, spec.runs)
    if spec.gust is not None:
        for key in GUST_KEYS:
            value = spec.gust[key]
            columns[f"gust.{key}"] = value.draw(rng, spec.runs) if isinstance(value, Distribution) \
                else [value] * spec.runs
    if spec.per_run_noise_seed:
        columns["plant.noise_seed"] = [noise_seed_of(spec.seed, i) for i in range(spec.runs)]
    return [{c: values[i] for c, values in columns.items()} for i in range(spec.runs)]


def gust_schedules(amplitude: float, direction_deg: float, start: float, duration: float) -> list[Schedule]:
    """A rectangular gust: ``amplitude`` N along ``direction_deg`` from ``start`` for ``duration`` s."""
    rad = math.radians(direction_deg)
    times = [0.0, start, start + duration]
    return [Schedule(target, times, [0.0, amplitude * f, 0.0])
            for target, f in zip(GUST_TARGETS, (math.cos(rad), math.sin(rad)))]


def run_config(spec: SweepSpec, sample: dict[str, Any]) -> SystemConfig:
    """The SystemConfig of one sample: the base case with the drawn values."""
    params = {role: dict(v) for role, v in spec.base.parameters.items()}
    for column, value in sample.items():
        if column.startswith("gust."):
            continue
        comp, _, name = column.partition(".")
        params.setdefault(comp, {})[name] = value
    schedules = list(spec.base.schedules)
    if spec.gust is not None:
        schedules += gust_schedules(sample["gust.amplitude"], sample["gust.direction"], sample["gust.start"],
                                    sample["gust.duration"])
    return replace(spec.base, parameters=params, schedules=schedules)


def make_tasks(spec: SweepSpec) -> list[Task]:
    """One task per run, validated: the drawn ranges are checked against the known constraints
    between parameters (:mod:`.constraints`), and the first run's system is built by the master
    (names, types, connections, schedules) before any task exists, so either is a ConfigError here."""
    samples = draw_samples(spec)
    check_constraints(spec, samples)
    configs = [run_config(spec, s) for s in samples]
    Master(configs[0])                     # raises ConfigError naming the first problem
    return [Task(index=i, config=cfg, parameters=s, settling=dict(spec.settling))
            for i, (cfg, s) in enumerate(zip(configs, samples))]
