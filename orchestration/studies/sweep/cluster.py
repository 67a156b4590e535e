"""The Dask executor: every task of a sweep on a cluster, each result as it arrives.

:func:`execute` runs a worker function (default :func:`~orchestration.studies.sweep.worker.run_one`)
on every task, on a ``LocalCluster`` of single-threaded worker processes or on an existing
cluster by its scheduler's address, and returns the rows ordered by run index.  A worker
process that dies makes its run a ``crashed`` row and the rest go on; SIGINT or SIGTERM stops
it between two results (it runs with :func:`orchestration.cosim.interrupts.deferred`), and the
cluster it started is shut down whatever happens.  See ``docs/sweeps.md`` for the cluster's
settings and why.
"""
from __future__ import annotations

import logging
import os
import signal
import sys
import time
import uuid
from dataclasses import dataclass
from typing import Any, Callable, Iterable, Mapping, Optional, TextIO, Union

from orchestration.cosim import interrupts
from orchestration.cosim.errors import ConfigError
from orchestration.studies.sweep.worker import Row, Task, WorkerFunction, crashed_row, run_one

#: seconds to reach an existing scheduler, and to wait for its first worker
SCHEDULER_TIMEOUT_S = 20.0
WORKERS_TIMEOUT_S = 60.0
#: seconds between two looks for a result or a signal while the runs go on
POLL_S = 0.05

#: a run is reported crashed once two workers died while it was theirs; a worker holds only the
#: task it runs; no statistical profiler and less frequent housekeeping in the worker processes:
#: both take the GIL from the run (measured: 5-10 % of a run's time on a 2-core machine)
DASK_SETTINGS = {"distributed.scheduler.allowed-failures": 1, "distributed.scheduler.worker-saturation": 1.0,
                 "distributed.worker.profile.enabled": False, "distributed.admin.tick.interval": "1s",
                 "distributed.admin.tick.limit": "60s", "distributed.admin.system-monitor.interval": "5s",
                 "distributed.worker.memory.monitor-interval": "1s"}


@dataclass
class SweepRun:
    """What :func:`execute` returns: rows by index and how the cluster did."""

    rows: list[Row]
    scheduler: str
    workers: int
    startup_s: float
    run_s: float
    interrupted: bool = False
    #: the signal that stopped it (None: it was not interrupted)
    signum: Optional[int] = None


def check_cluster_args(workers: Optional[int], scheduler: Optional[str]) -> None:
    """ConfigError for ``--workers`` with ``--scheduler``, or fewer than one worker."""
    if scheduler is not None and workers is not None:
        raise ConfigError("--workers sets the size of the local cluster; with --scheduler the cluster's "
                          "own workers run the sweep")
    if workers is not None and workers < 1:
        raise ConfigError(f"--workers must be at least 1; got {workers}")


def _warm_up() -> None:
    """Run once in every worker before the first task: unpickling this function imports this
    module and with it everything a run imports (the worker, the master, the metrics), so that
    the imports count as the cluster's start-up, not as the first run's time."""


def _ignore_sigint():
    """In a local worker process: Ctrl-C on the terminal reaches the whole process group, and the
    driver stops the sweep and shuts its workers down; a worker that died of it would only
    print a trace (and a run in flight would look crashed)."""
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    except ValueError:                      # not the process's main thread
        pass


def _worker_plugin():
    from distributed import WorkerPlugin  # optional dependency (the sweep extra): imported when a cluster starts

    class QuietOnCtrlC(WorkerPlugin):
        """Every local worker, restarted ones too, ignores SIGINT (see :func:`_ignore_sigint`)."""

        name = "crane-sweep-ignore-sigint"

        def setup(self, worker):
            _ignore_sigint()

    return QuietOnCtrlC()


def _cause_of_crash(err) -> str:
    worker = getattr(getattr(err, "last_worker", None), "address", None)
    attempts = getattr(err, "allowed_failures", 0) + 1
    where = f" (the last: {worker})" if worker else ""
    if attempts == 1:
        return f"worker crashed: the worker process running this run died{where}"
    return f"worker crashed: {attempts} worker processes died running this run{where}"


def _connect(scheduler: Optional[str], workers: Optional[int]):
    """(client, cluster or None, number of workers); ConfigError if the cluster cannot be used."""
    from dask.distributed import Client, LocalCluster  # optional dependency (the sweep extra)

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=f"{SCHEDULER_TIMEOUT_S}s")
        except (OSError, TimeoutError) as err:
            raise ConfigError(f"cannot reach the Dask scheduler at {scheduler}: {err}") from None
        try:
            client.wait_for_workers(1, timeout=WORKERS_TIMEOUT_S)
        except TimeoutError:
            client.close()
            raise ConfigError(f"the Dask scheduler at {scheduler} has no workers") from None
        return client, None, len(client.nthreads())
    n_workers = workers or os.cpu_count() or 1
    # no dashboard; the scheduler's HTTP routes on a free port of this host, never a fixed one
    # that another cluster holds
    cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address=None, scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
                           silence_logs=logging.CRITICAL)
    try:
        client = Client(cluster)
        client.register_plugin(_worker_plugin())
    except BaseException:
        cluster.close()
        raise
    return client, cluster, n_workers


def execute(tasks: Iterable[Union[Task, Mapping[str, Any]]], workers: Optional[int] = None,
            scheduler: Optional[str] = None,
            progress: Optional[Callable[[float, float], None]] = None,
            on_row: Optional[Callable[[Row], None]] = None, worker: Optional[WorkerFunction] = None,
            stream: Optional[TextIO] = None) -> SweepRun:
    """Run every task on Dask; returns the rows ordered by run index.

    ``scheduler``: address of an existing cluster; else a LocalCluster of ``workers`` processes
    (default ``os.cpu_count()``) with one thread each.  ``worker``: the function each task runs,
    ``worker(task) -> Row`` (default :func:`~orchestration.studies.sweep.worker.run_one`); the cluster's
    worker processes import it by its module, so it must be importable there.  ``progress(done,
    total)`` and ``on_row(row)`` are called as the rows arrive; a crash is reported on
    ``stream`` (default stderr).  A task whose worker dies is a ``crashed`` row; every other task
    still runs.  SIGINT or SIGTERM stops it between two results: the returned run is then
    ``interrupted``, with the rows so far and the ``signum``.
    """
    import dask  # optional dependency (the sweep extra): the rest of the package works without it
    from dask.distributed import as_completed  # the same
    from distributed.scheduler import KilledWorker  # the same

    check_cluster_args(workers, scheduler)
    todo = [Task.of(t) for t in tasks]
    worker = worker or run_one
    stream = stream if stream is not None else sys.stderr
    started = time.perf_counter()
    rows: dict[int, Row] = {}
    run_s = 0.0
    signum: Optional[int] = None
    with interrupts.deferred(), dask.config.set(DASK_SETTINGS):
        try:
            client, cluster, n_workers = _connect(scheduler, workers)
        except Exception:
            # Ctrl-C on a terminal while the local workers start reaches them too, before they
            # ignore it: the cluster fails to start because the sweep was interrupted
            signum = interrupts.pending()
            if signum is None:
                raise
            return SweepRun([], scheduler or "", 0, time.perf_counter() - started, 0.0, interrupted=True,
                            signum=signum)
        try:
            address = client.scheduler.address
            try:
                client.run(_warm_up)        # imports in every worker: part of the start-up, not of run 0
            except Exception as err:
                if interrupts.pending() is None:
                    raise ConfigError(f"the Dask workers at {address} cannot load this package "
                                      f"({type(err).__name__}: {err}); install crane-cosim in their "
                                      "environment") from None
            startup = time.perf_counter() - started
            t0 = time.perf_counter()
            signum = interrupts.pending()
            if signum is None:
                if progress is not None:
                    progress(0, len(todo))
                signum = _gather(client, todo, worker, rows, progress, on_row, stream, as_completed, KilledWorker)
            run_s = time.perf_counter() - t0
        finally:
            try:
                client.close()
            finally:
                if cluster is not None:
                    cluster.close()
    return SweepRun([rows[i] for i in sorted(rows)], address, n_workers, startup, run_s,
                    interrupted=signum is not None, signum=signum)


def _gather(client, tasks: list[Task], worker, rows: dict[int, Row], progress, on_row, stream, as_completed,
            KilledWorker) -> Optional[int]:
    """Submit every task and take the results as they come; returns the signal that stopped it."""
    token = uuid.uuid4().hex[:10]
    # one graph update for all tasks: the scheduler sees one large group of independent
    # tasks and queues them (with worker-saturation 1.0, a worker holds only the task it runs)
    futures = client.map(worker, tasks, key=[f"crane-sweep-{token}-{t.index}" for t in tasks], pure=False,
                         retries=0)
    by_key = {f.key: task for f, task in zip(futures, tasks)}
    pending = as_completed(futures)
    done: set = set()
    try:
        while not pending.is_empty():
            signum = interrupts.pending()
            if signum is not None:
                return signum
            if not pending.has_ready():
                time.sleep(POLL_S)
                continue
            future = next(pending)
            done.add(future.key)
            task = by_key[future.key]
            try:
                row = future.result()
            except KilledWorker as err:
                row = crashed_row(task, _cause_of_crash(err))
            except Exception as err:    # lost connection, cancelled, unpicklable result ...
                row = crashed_row(task, f"{type(err).__name__}: {err}")
            finally:
                future.release()
            rows[row.index] = row
            if row.status == "crashed":
                _message(stream, progress, f"crane: sweep: run {row.index}: {row.cause}; the other runs go on")
            if on_row is not None:
                on_row(row)
            if progress is not None:
                progress(len(rows), len(tasks))
        return interrupts.pending()
    except KeyboardInterrupt:               # raised by a callback: the deferral keeps SIGINT from raising it
        return signal.SIGINT
    finally:
        left = [f for f in futures if f.key not in done]
        if left:
            client.cancel(left)


def _message(stream, progress, line: str) -> None:
    """One line on ``stream``, after the progress bar's line if it is showing."""
    if getattr(progress, "shown", False):
        stream.write("\n")
        progress.shown = False
    stream.write(line + "\n")
    stream.flush()
