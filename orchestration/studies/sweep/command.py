"""``crane sweep --config FILE [--runs N] [--workers N] [--scheduler ADDRESS] [--out DIR]``.

:func:`run_sweep` is the whole command as a function, with the rules of ``crane run``
(``docs/sweeps.md``):

1. the options, the sweep file and the first run's system are checked, and the output folder
   is locked (:class:`~orchestration.studies.sweep.reports.SweepFolder`), before anything in it
   changes; a refusal is a ConfigError (exit code 2) and leaves the folder byte-identical;
2. the runs go on the cluster with SIGINT/SIGTERM deferred (:mod:`orchestration.cosim.interrupts`);
   the driver checks for a signal between two results, and an interrupt leaves
   ``runs.partial.csv`` and ``error.txt`` beside the earlier complete sweep's files, shuts the
   cluster down and raises :class:`SweepInterrupted` (exit code 130 or 143);
3. every output is staged under a temporary name, with a check for a signal after each; then
   they are committed at once, the earlier sweep's files removed first.

A second signal while the partial results are written changes nothing: they are written to
the end.  No temporary file is ever left.
"""
from __future__ import annotations

import os
import sys
from dataclasses import replace
from pathlib import Path
from typing import Callable, Optional, TextIO, Union

from orchestration.cosim import interrupts
from orchestration.cosim.errors import ConfigError
from orchestration.cosim.progress import Progress
from orchestration.studies.experiments import PostProcessingError
from orchestration.studies.sweep.cluster import check_cluster_args, execute
from orchestration.studies.sweep.figures import LABELS, SUMMARISED
from orchestration.studies.sweep.reports import SweepFolder, flat_rows, stage_outputs, summarize
from orchestration.studies.sweep.sampling import make_tasks
from orchestration.studies.sweep.spec import load_sweep_file
from orchestration.studies.sweep.worker import Row, WorkerFunction

DEFAULT_OUT = Path("results")


class SweepInterrupted(interrupts.Interrupted):
    """A sweep stopped by SIGINT or SIGTERM; its partial results are in its folder."""

    def __init__(self, signum: int, message: str):
        super().__init__(signum)
        self.message = message

    def __str__(self) -> str:
        return self.message


def default_out(name: str) -> Path:
    """The output folder of sweep ``name`` when ``--out`` is not given."""
    return DEFAULT_OUT / f"sweep-{name}"


def run_sweep(config: Union[str, Path], workers: Optional[int] = None, scheduler: Optional[str] = None,
              out: Union[str, Path, None] = None, *, worker: Optional[WorkerFunction] = None,
              stream: Optional[TextIO] = None,
              on_row: Optional[Callable[[Row], None]] = None,
              on_output: Optional[Callable[[Path], None]] = None, runs: Optional[int] = None) -> int:
    """Run the sweep file ``config`` into ``out`` (default ``results/sweep-<name>``); returns 0.

    ``runs`` replaces the file's number of runs: a draw of that many samples from the file's seed
    (not the first samples of the file's own draw: each column is drawn ``runs`` values at a time).

    Prints the summary on stdout, the start and the crashes on ``stream`` (default stderr).
    ``worker`` replaces the function each task runs (tests inject a crashing one);
    ``on_row(row)`` is called as each result arrives and ``on_output(path)`` as each output is
    staged.

    Raises ConfigError (a refused sweep or a busy folder, exit code 2), :class:`SweepInterrupted`
    (exit code 130 / 143) and :class:`~orchestration.studies.experiments.PostProcessingError` (the outputs
    could not be written; the rows are in ``runs.partial.csv``, exit code 1).
    """
    stream = stream if stream is not None else sys.stderr
    with interrupts.deferred():
        check_cluster_args(workers, scheduler)
        if runs is not None and runs < 1:
            raise ConfigError(f"--runs must be at least 1; got {runs}")
        spec = load_sweep_file(config)
        if runs is not None:
            spec = replace(spec, runs=runs)
        tasks = make_tasks(spec)
        interrupts.check()                       # nothing has started: nothing to leave
        folder_path = Path(out) if out is not None else default_out(spec.name)
        with SweepFolder(folder_path) as folder:
            where = f"the cluster at {scheduler}" if scheduler else \
                f"a local cluster of {workers or os.cpu_count()} worker processes"
            print(f"sweep {spec.name}: {spec.runs} runs on {where}", file=stream, flush=True)
            progress = Progress(f"sweep {spec.name}", stream=stream, unit="runs")
            try:
                run = execute(tasks, workers=workers, scheduler=scheduler, progress=progress, on_row=on_row,
                              worker=worker, stream=stream)
            finally:
                progress.close()
            signum = run.signum if run.interrupted else interrupts.pending()
            if signum is not None:
                message = f"interrupted after {len(run.rows)} of {spec.runs} runs"
                folder.fail_sweep(spec, run.rows, message)
                raise SweepInterrupted(signum, message)
            try:
                staged = stage_outputs(spec, run.rows, folder.path, run, on_output=on_output, check=interrupts.check)
                interrupts.check()
            except interrupts.Interrupted as stop:
                message = f"interrupted while writing the outputs of all {spec.runs} runs"
                folder.fail_sweep(spec, run.rows, message)
                raise SweepInterrupted(stop.signum, message) from None
            except Exception as err:
                message = (f"writing the outputs failed ({type(err).__name__}: {err}); the rows of all "
                           f"{spec.runs} runs are in runs.partial.csv")
                folder.fail_sweep(spec, run.rows, message)
                raise PostProcessingError(message) from None
            written = folder.commit(staged)
    summary = summarize(spec, flat_rows(spec, run.rows)[1], run)
    c = summary["counts"]
    print(f"sweep {spec.name}: {c['runs']} runs in {run.run_s:.1f} s on {run.workers} workers "
          f"({summary['cluster']['runs_per_s']} runs/s; cluster start {run.startup_s:.1f} s): "
          f"{c['complete']} complete, {c['failed']} failed, {c['crashed']} crashed, "
          f"{c['missed_bounds']} missed a bound, {c['not_settled']} not settled")
    for m in SUMMARISED:
        p = summary["metrics"][m]
        if p["n"]:
            print(f"  {LABELS[m]:<30} p50 {p['p50']:9.4g}  p95 {p['p95']:9.4g}  max {p['max']:9.4g}  (n = {p['n']})")
    for path in written:
        print(f"  wrote {path}")
    return 0
