"""Figures drawn side by side in forked worker processes.

Matplotlib draws on one core; a run's nine figures are independent of each other, so on a
machine with several cores each is drawn by one of a few worker processes forked once the data
are in memory (they share them, copy on write, and nothing is pickled but the tasks and the
staged paths).  The parent hands out the tasks one at a time, heaviest first, so that a
slow figure does not leave a worker idle, and commits nothing itself: it only collects what
each worker staged.

Where the ``fork`` start method does not exist, in a daemonic process (which may not have
children), in a process with other threads (a fork would copy their locks without them), on
one core or for a single task the tasks run in the calling process.  The
workers ignore SIGINT, which the parent answers: on Ctrl-C, on an error in a worker or in the
parent, every worker still alive is terminated and every one is joined, so none is left behind
as a zombie.
"""
from __future__ import annotations

import multiprocessing
import os
import signal
import sys
import threading
from collections.abc import Callable, Hashable, Sequence
from multiprocessing.connection import Connection, wait
from pathlib import Path
from typing import Any, Optional, TypeVar

__all__ = ["worker_count", "run_tasks"]

K = TypeVar("K", bound=Hashable)


def _cores() -> int:
    """Cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:           # no affinity on this platform
        return os.cpu_count() or 1


def worker_count(tasks: int, wanted: Optional[int] = None) -> int:
    """Worker processes for ``tasks`` tasks: ``wanted`` (default: the cores this process may use),
    at most one per task; 1 (draw in this process) where forking is unavailable, not allowed
    (a daemonic process) or unsafe (a process with other threads, a Dask worker's)."""
    if tasks < 2 or "fork" not in multiprocessing.get_all_start_methods():
        return 1
    if multiprocessing.current_process().daemon:
        return 1
    if _other_threads():
        return 1
    return max(1, min(tasks, _cores() if wanted is None else wanted))


def _other_threads() -> bool:
    """True if threads besides this one run here: a fork copies their locks, held or not, without them."""
    return threading.active_count() > 1


def _serve(conn: Connection, job: Callable[[K], Path]) -> None:
    """A worker's loop: receive a task, run it, send back ``(task, staged path, error)``; None ends it."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)       # the parent decides what a Ctrl-C stops
    signal.signal(signal.SIGTERM, signal.SIG_DFL)      # terminate() ends a worker whatever it inherited
    while True:
        task = conn.recv()
        if task is None:
            break
        try:
            conn.send((task, job(task), None))
        except Exception as err:  # sent back to the parent, which raises it
            try:
                conn.send((task, None, err))
            except Exception:  # an exception that does not pickle: its text
                conn.send((task, None, RuntimeError(f"{type(err).__name__}: {err}")))
    conn.close()


def _serial(tasks: Sequence[K], job: Callable[[K], Path], done: Callable[[K, Path], None]) -> None:
    for task in tasks:
        done(task, job(task))


def run_tasks(tasks: Sequence[K], job: Callable[[K], Path], done: Callable[[K, Path], None],
              workers: int) -> None:
    """Run ``job(task)`` for every task, in ``workers`` forked processes (in this one for 1), and
    call ``done(task, result)`` in this process as each result arrives (in no fixed order for
    several workers).  ``tasks`` are handed out in their order: the heaviest first balances best.

    An exception raised by a job is raised here; so is a worker's death (RuntimeError).  Either,
    or a KeyboardInterrupt, terminates and joins every worker before it propagates."""
    if workers <= 1 or len(tasks) < 2:
        _serial(tasks, job, done)
        return
    context = multiprocessing.get_context("fork")
    queue = list(reversed(tasks))
    procs: dict[Connection, Any] = {}     # the fork context's processes
    current: dict[Connection, K] = {}
    sys.stdout.flush()          # else a worker would write the parent's buffered output again at its exit
    sys.stderr.flush()
    finished = False
    try:
        for _ in range(min(workers, len(tasks))):
            ours, theirs = context.Pipe()
            proc = context.Process(target=_serve, args=(theirs, job), daemon=True, name="crane-figures")
            proc.start()
            theirs.close()
            procs[ours] = proc
            current[ours] = queue.pop()
            ours.send(current[ours])
        while current:
            for conn in wait(list(current)):
                assert isinstance(conn, Connection)
                try:
                    task, result, err = conn.recv()
                except EOFError:
                    procs[conn].join()
                    raise RuntimeError(f"a figure worker ended (exit code {procs[conn].exitcode}) while drawing "
                                       f"{current[conn]}") from None
                if err is not None:
                    raise err
                done(task, result)
                if queue:
                    current[conn] = queue.pop()
                    conn.send(current[conn])
                else:
                    del current[conn]
                    conn.send(None)
        finished = True
    finally:
        for conn, proc in procs.items():
            if not finished and proc.is_alive():
                proc.terminate()
            proc.join()
            conn.close()
