"""Worker functions the sweep tests inject into the executor (``execute(..., worker=...)``).

The Dask worker processes import them by this module's name, ``tests.sweep.crashing``: local
workers are spawned with the driver's ``sys.path``, which holds the checkout (pytest puts it
there, and a ``python -m`` run from the checkout has it as its first entry).
"""
from __future__ import annotations

import os
import signal
from dataclasses import dataclass

from orchestration.studies.sweep import Row, Task, run_one


@dataclass(frozen=True)
class CrashOn:
    """Runs a task as the real worker does, except that for the runs in ``runs`` the worker
    process dies at once (``os._exit(1)``, as a crash in native code would end it)."""

    runs: frozenset

    def __call__(self, task: Task) -> Row:
        if task.index in self.runs:
            os._exit(1)
        return run_one(task)


def sigint_disposition(task: Task) -> Row:
    """No run: a row whose cause names what SIGINT does in the worker process."""
    handler = signal.getsignal(signal.SIGINT)
    name = {signal.SIG_IGN: "ignored", signal.SIG_DFL: "default"}.get(handler, "handled")
    return Row(index=task.index, status="complete", cause=name, parameters=dict(task.parameters))
