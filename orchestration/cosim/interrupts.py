"""SIGINT and SIGTERM, deferred to the points where a run can stop cleanly.

An FMU written with pythonfmu runs its Python code in this interpreter.  Python's default
SIGINT handler raises KeyboardInterrupt at the next bytecode, which can be inside an FMU's
``do_step``: pythonfmu answers it with fmi2Fatal and frees the instance, and the next call on
it crashes the process.  So while a run is active the two signals are only *recorded*; the
master checks between steps (:func:`check`) and stops there (``interrupted at t = 12.34 s``).
A signal after the last step finds the run complete: its results are kept, and what follows
them (metrics, figures) is stopped at the next check (``interrupted after the run completed at
t = 54.00 s``).  A second signal while the partial results are written changes nothing: they
are written to the end.

Handlers can only be installed from the main thread; elsewhere (a Dask worker thread)
:class:`deferred` does nothing and the host's own handling applies.
"""
from __future__ import annotations

import signal
import threading
from typing import Optional

from orchestration.cosim.errors import EXIT_CODES, Interrupted, RunInterrupted

#: the signals deferred
SIGNALS = (signal.SIGINT, signal.SIGTERM)


class _State:
    depth = 0
    pending: Optional[int] = None
    previous: dict = {}


def _record(signum, _frame):
    if _State.pending is None:
        _State.pending = signum


class deferred:
    """Context in which SIGINT/SIGTERM are recorded instead of raised (nestable)."""

    def __enter__(self) -> "deferred":
        self.active = threading.current_thread() is threading.main_thread()
        if not self.active:
            return self
        if _State.depth == 0:
            _State.pending = None
            _State.previous = {s: signal.signal(s, _record) for s in SIGNALS}
        _State.depth += 1
        return self

    def __exit__(self, *exc) -> None:
        if not self.active:
            return
        _State.depth -= 1
        if _State.depth == 0:
            for s, handler in _State.previous.items():
                signal.signal(s, handler)
            _State.previous = {}


def pending() -> Optional[int]:
    """The first signal recorded since the outermost :class:`deferred` began, or None."""
    return _State.pending


def check() -> None:
    """Raise :class:`Interrupted` if a signal has been recorded."""
    if _State.pending is not None:
        raise Interrupted(_State.pending)


__all__ = ["SIGNALS", "EXIT_CODES", "Interrupted", "RunInterrupted", "deferred", "pending", "check"]
