"""``crane benchmark [--trajectory fast|slow] [--workers N] [--scheduler ADDR] [--out DIR]``: the whole
benchmark as a function (:func:`run_benchmark`) and its options.

Every file is written under a temporary name and renamed when all are done; only then are an
earlier benchmark's files in the folder removed (a refused or interrupted benchmark leaves them
as they were, beside ``error.txt``), and the folder is locked while a benchmark runs.
"""
from __future__ import annotations

import argparse
import os
import signal
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, TextIO

from orchestration.cosim import interrupts
from orchestration.cosim.errors import ConfigError, RunInterrupted
from orchestration.cosim.master import Master
from orchestration.cosim.progress import Progress
from orchestration.crane.fmus import fmu_paths
from orchestration.crane.scenarios import TRAJECTORIES
from orchestration.store.files import commit_all, remove_temporaries, stage_text
from orchestration.store.folder import RunFolder
from orchestration.studies.benchmark.figures import figure_bars, figure_overlay, figure_robustness
from orchestration.studies.benchmark.robustness import (
    AXES,
    AXIS_LABELS,
    assumed_mass,
    plant_declares,
    robustness_csv,
    robustness_tasks,
)
from orchestration.studies.benchmark.strategies import BY_NAME, FMU_KEYS, Strategy, select, validate
from orchestration.studies.benchmark.table import run_table, table_csv, table_markdown
from orchestration.studies.sweep.cluster import check_cluster_args, execute
from orchestration.studies.sweep.worker import Row, Task

__all__ = ["BenchmarkRun", "OUTPUTS", "run_benchmark", "add_arguments", "run_benchmark_command"]


@dataclass
class BenchmarkRun:
    """What :func:`run_benchmark` returns."""

    table: dict
    robustness: list
    skipped: list
    written: list
    table_s: float
    robustness_s: float            # the robustness sweep, the cluster's start-up included
    workers: int = 0
    cluster_startup_s: float = 0.0


#: what a benchmark writes into its folder (and removes there first, with its figures and temporary files)
OUTPUTS = ("benchmark.csv", "benchmark.md", "robustness.csv", "swing_overlay.png", "benchmark_bars.png")


def _remove_earlier(out: Path) -> None:
    """Remove what an earlier benchmark left in ``out`` (just before this one's files go in)."""
    for name in OUTPUTS + ("error.txt",):
        (out / name).unlink(missing_ok=True)
    for path in out.glob("robustness_*.png"):
        path.unlink()


def _stage_outputs(out: Path, table: dict, rows: list[Row], trajectory: str, l_design: Optional[float],
                   figures: bool, axes: list[str], fmus: dict) -> dict[Path, Path]:
    """Every output under a temporary name: {final path: temporary path}."""
    staged = {out / "benchmark.csv": stage_text(out / "benchmark.csv", table_csv(table, trajectory)),
              out / "benchmark.md": stage_text(out / "benchmark.md", table_markdown(table, trajectory, l_design))}
    if axes:
        staged[out / "robustness.csv"] = stage_text(out / "robustness.csv", robustness_csv(rows))
    if figures:
        staged[out / "swing_overlay.png"] = figure_overlay(table, trajectory, out / "swing_overlay.png")
        staged[out / "benchmark_bars.png"] = figure_bars(table, trajectory, out / "benchmark_bars.png")
        assumed = assumed_mass(fmus)
        for axis in axes:
            name = f"robustness_{axis}.png"
            staged[out / name] = figure_robustness(rows, axis, AXIS_LABELS[axis].format(assumed=assumed), out / name)
    return staged


def _axes(points: int, axes: Optional[list[str]]) -> list[str]:
    """The robustness axes to sweep (all by default); ConfigError for too few points or an unknown axis."""
    if points < 2:
        raise ConfigError(f"--points = {points}: a robustness curve needs at least 2 values")
    chosen = list(AXES if axes is None else axes)
    bad = [a for a in chosen if a not in AXES]
    if bad:
        raise ConfigError(f"unknown robustness axis {', '.join(bad)}; axes are {', '.join(AXES)}")
    return chosen


def _skip_undeclared(axes: list[str], fmus: dict) -> list[str]:
    """Drop the ``l_hook`` axis from ``axes`` if the plant has no such parameter; returns the notes."""
    if "l_hook" not in axes or plant_declares(fmus, "l_hook"):
        return []
    axes.remove("l_hook")
    return [f"robustness axis l_hook skipped: the plant {Path(fmus['plant']).name} declares no "
            "parameter l_hook (the distance from the rope's end to the load's centre of mass)"]


def run_benchmark(trajectory: str = "fast", fmus: Optional[dict] = None, out: Optional[Path] = None,
                  strategies: Optional[list[str]] = None, l_design: Optional[float] = None,
                  workers: Optional[int] = None, scheduler: Optional[str] = None, robustness: bool = True,
                  points: int = 6, axes: Optional[list[str]] = None, figures: bool = True,
                  stream: Optional[TextIO] = None) -> BenchmarkRun:
    """The whole benchmark: validate, run the table, run the robustness sweep, write the files.

    ``fmus`` ({catalogue key: path}) replaces FMUs of the catalogue's (:data:`FMU_KEYS` in
    :func:`~orchestration.crane.fmus.fmu_dir`).

    Raises
    ------
    ConfigError
        At start-up, before any run: an unknown strategy, ``l_design <= 0``, a shaper that does
        not fit the move (the shaping planner refuses it when it initializes) and every other
        configuration problem, in one line; every strategy's system is built and initialized
        once first.
    """
    fmus = {**fmu_paths(FMU_KEYS), **(fmus or {})}
    chosen = select(strategies)
    axes = _axes(points, axes)
    if robustness:
        check_cluster_args(workers, scheduler)
    validate(chosen, trajectory, fmus, l_design)
    skipped = _skip_undeclared(axes, fmus) if robustness else []
    tasks = robustness_tasks(chosen, trajectory, fmus, axes, points, l_design) if robustness else []
    if tasks:
        Master(tasks[0].config)              # a ConfigError names the first problem, before any run
    out = Path(out) if out is not None else Path("results") / f"benchmark-{trajectory}"
    # one run per folder, nothing of an earlier benchmark lost: its files stay until this one's
    # are complete; SIGINT/SIGTERM stop between runs and leave error.txt beside them
    with interrupts.deferred(), RunFolder(out) as folder:
        try:
            return _run_into(folder.path, chosen, trajectory, fmus, l_design, tasks, workers, scheduler,
                             figures, axes, skipped, stream)
        except (KeyboardInterrupt, interrupts.Interrupted, RunInterrupted) as err:
            signum = getattr(err, "signum", signal.SIGINT)
            folder.fail("benchmark interrupted before its files were written")
            raise RunInterrupted(0.0, signum) from None


def _robustness(tasks: list[Task], trajectory: str, workers: Optional[int], scheduler: Optional[str],
                stream: Optional[TextIO]) -> tuple[list[Row], float, int, float]:
    """The robustness runs on Dask: (rows, seconds in all, workers, the cluster's start-up [s])."""
    if not tasks:
        return [], 0.0, 0, 0.0
    if stream is not None:
        where = f"the cluster at {scheduler}" if scheduler else \
            f"a local cluster of {workers or os.cpu_count()} worker processes"
        print(f"benchmark {trajectory}: {len(tasks)} robustness runs on {where}", file=stream, flush=True)
    started = time.perf_counter()
    bar = Progress(f"benchmark {trajectory} robustness", stream=stream, unit="runs") if stream is not None else None
    try:
        run = execute(tasks, workers=workers, scheduler=scheduler, progress=bar, stream=stream)
    finally:
        if bar is not None:
            bar.close()
    if run.interrupted:
        raise KeyboardInterrupt
    return run.rows, time.perf_counter() - started, run.workers, run.startup_s


def _run_into(out: Path, chosen: list[Strategy], trajectory: str, fmus: dict, l_design: Optional[float],
              tasks: list[Task], workers: Optional[int], scheduler: Optional[str], figures: bool, axes: list[str],
              skipped: list[str], stream: Optional[TextIO]) -> BenchmarkRun:
    for message in skipped:
        if stream is not None:
            print(f"crane: note: {message}", file=stream)
    started = time.perf_counter()
    table = run_table(chosen, trajectory, fmus, l_design, stream=stream)
    interrupts.check()
    table_s = time.perf_counter() - started
    rows, robustness_s, n_workers, startup_s = _robustness(tasks, trajectory, workers, scheduler, stream)
    try:
        staged = _stage_outputs(out, table, rows, trajectory, l_design, figures, axes if tasks else [], fmus)
        interrupts.check()
    except BaseException:
        remove_temporaries(out)
        raise
    _remove_earlier(out)
    return BenchmarkRun(table, rows, skipped, commit_all(staged), table_s, robustness_s, n_workers, startup_s)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``crane benchmark``."""
    parser.add_argument("--trajectory", choices=tuple(TRAJECTORIES), default="fast",
                        help="paper trajectory (default fast)")
    parser.add_argument("--workers", type=int, default=None,
                        help="local Dask worker processes of the robustness runs (default: cores)")
    parser.add_argument("--scheduler", help="address of an existing Dask scheduler (instead of a local cluster)")
    parser.add_argument("--out", help="output folder (default results/benchmark-<trajectory>)")
    parser.add_argument("--strategies", metavar="NAMES",
                        help=f"comma-separated subset of {', '.join(BY_NAME)} (default all)")
    parser.add_argument("--l-design", type=float, default=None, metavar="M",
                        help="design rope length of the fixed shapers [m] (default: mean of l_low and l_high)")
    parser.add_argument("--points", type=int, default=6, help="values per robustness axis (default 6)")
    parser.add_argument("--no-robustness", action="store_true", help="only the table, no robustness sweep")
    parser.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    parser.add_argument("--fmu-dir", help="folder of the FMUs (default: ./fmus of the current folder, or $CRANE_FMU_DIR)")


def run_benchmark_command(args: argparse.Namespace) -> int:
    """``crane benchmark``: run, write, print the table and where the files are."""
    names = None if not args.strategies else [n.strip() for n in args.strategies.split(",") if n.strip()]
    fmus = fmu_paths(FMU_KEYS, Path(args.fmu_dir)) if args.fmu_dir else None
    result = run_benchmark(args.trajectory, fmus=fmus, out=Path(args.out) if args.out else None,
                           strategies=names, l_design=args.l_design, workers=args.workers,
                           scheduler=args.scheduler, robustness=not args.no_robustness, points=args.points,
                           figures=not args.no_figures, stream=sys.stderr)
    print(table_markdown(result.table, args.trajectory, args.l_design), end="")
    failed = [r for r in result.robustness if r["status"] != "complete"]
    if result.robustness:
        print(f"robustness: {len(result.robustness)} runs in {result.robustness_s:.1f} s on {result.workers} "
              f"workers (cluster start {result.cluster_startup_s:.1f} s), {len(failed)} failed or crashed")
    for message in result.skipped:
        print(f"note: {message}")
    for path in result.written:
        print(f"  wrote {path}")
    return 0
