r"""Whole samples: what a discrete-time core accepts as a communication step and point.

A core that runs at the sampling time :math:`T_s` (the controller, the planner) can only
advance by whole samples.  A communication step :math:`h` is accepted as

.. math::  h = n\,T_s,\qquad n = \mathrm{round}(h/T_s) \ge 1,\qquad
           |h - n\,T_s| \le \epsilon\,|h|,

with the relative tolerance :math:`\epsilon` = :data:`MULTIPLE_RTOL` (a master's
``0.01 + 0.01 + 0.01`` is three samples of 0.01 s), and a core that keeps a sample counter
:math:`k` accepts only the communication point

.. math::  |t - (t_0 + k\,T_s)| \le \epsilon \max(|t|,\ |t_0 + k\,T_s|,\ T_s).

Both helpers raise the calling core's own error class (a subclass of
:class:`cranefmi.errors.ModelError`), so the core's callers and tests see one error type.

Any communication step: sample and hold
---------------------------------------
A host may step a discrete-time core by any :math:`h > 0` (FMI 2.0's
``canHandleVariableCommunicationStepSize``).  :class:`SampleClock` says which samples a
step runs: the grid points :math:`t_0 + j\,T_s` in :math:`(t, t + h]`, each with the inputs
held from :math:`t`; the outputs are the last sample's, and a step with no grid point in it
only holds them.  A time within :math:`\epsilon T_s` (:data:`GRID_RTOL`) of a grid point is
that grid point, so a host that adds up time (``t += h``) runs the same samples as one that
multiplies; the leftover step such a host ends with (:math:`h < \epsilon T_s`, at a grid
point) is a no-op, noted once.  At :math:`h = n\,T_s` from a grid point a step runs exactly
:math:`n` samples, as :func:`samples_in` counts them.

Pure Python: no pythonfmu, no numpy.
"""
from __future__ import annotations

import math
from typing import Callable, Optional

from .errors import ModelError

#: relative tolerance of "h is a whole multiple of T_s" and of "t is t_0 + k T_s"
MULTIPLE_RTOL = 1e-9
#: a time within GRID_RTOL * T_s of a grid point t_0 + j T_s is that grid point
GRID_RTOL = 1e-9
#: largest number of samples of one doStep (an absurd step size is refused, not run for hours)
MAX_SAMPLES_PER_STEP = 1_000_000

_isfinite = math.isfinite


def samples_in(h: float, T_s: float, error: type[ModelError] = ModelError,
               system: str = "a discrete-time model") -> int:
    r"""Number :math:`n \ge 1` of samples in a communication step :math:`h = n\,T_s`.

    Parameters
    ----------
    h : float
        Communication step size [s].
    T_s : float
        Sampling time [s], > 0.
    error : type of ModelError
        Exception class raised on refusal (the core's own).
    system : str
        Who runs the samples, for the message ("the controller").

    Returns
    -------
    int
        :math:`n = \mathrm{round}(h/T_s)`.

    Raises
    ------
    ModelError
        (as ``error``) if :math:`h/T_s` is not finite, :math:`n < 1`, :math:`|h - n T_s| >`
        :data:`MULTIPLE_RTOL` :math:`|h|`, or :math:`n >` :data:`MAX_SAMPLES_PER_STEP`.
    """
    ratio = h / T_s
    n = round(ratio) if _isfinite(ratio) else 0
    if n < 1 or abs(h - n * T_s) > MULTIPLE_RTOL * abs(h):
        raise error(f"step size h = {h!r} s is not a whole multiple of the sampling time T_s = {T_s!r} s "
                    f"(h/T_s = {ratio:.12g}, relative tolerance {MULTIPLE_RTOL:g}); "
                    f"{system} runs whole samples only")
    if n > MAX_SAMPLES_PER_STEP:
        raise error(f"step size h = {h!r} s is {n} samples of T_s = {T_s!r} s; "
                    f"at most {MAX_SAMPLES_PER_STEP} per doStep")
    return n


def check_sample_time(t: float, t0: float, k: int, T_s: float, error: type[ModelError] = ModelError,
                      system: str = "the model") -> None:
    r"""Refuse a communication point other than the time :math:`t_0 + k\,T_s` of sample k.

    A core that cannot restore an earlier state refuses a gap, a repeat or a rollback.

    Parameters
    ----------
    t : float
        Communication point of the doStep [s].
    t0 : float
        Time of sample 0 [s].
    k : int
        The core's current sample.
    T_s : float
        Sampling time [s].
    error : type of ModelError
        Exception class raised on refusal (the core's own).
    system : str
        Whose sample k it is, for the message ("the planner").

    Raises
    ------
    ModelError
        (as ``error``) if :math:`t` is not finite or :math:`|t - (t_0 + k T_s)| >`
        :data:`MULTIPLE_RTOL` :math:`\max(|t|, |t_0 + k T_s|, T_s)`.
    """
    expected = t0 + k * T_s
    # a non-finite t is refused too (inf would pass the comparison against a tolerance of inf)
    if not (_isfinite(t) and abs(t - expected) <= MULTIPLE_RTOL * max(abs(t), abs(expected), T_s)):
        raise error(f"doStep at t = {t!r} s, but {system} is at sample {k} (t = {expected!r} s): "
                    "communication points must follow each other without gaps or repeats (t_next = t + h)")


def step_size_problem(h: float) -> Optional[str]:
    """Why the communication step size ``h`` [s] is refused (None: it is a finite number > 0)."""
    if _isfinite(h) and h > 0.0:
        return None
    return f"step size h = {h!r} s refused: step size must be > 0 (a finite number of seconds)"


def refuse_step_size(h: float, error: type[ModelError] = ModelError) -> None:
    """Raise ``error`` unless the communication step size ``h`` is a finite number > 0 [s]."""
    problem = step_size_problem(h)
    if problem is not None:
        raise error(problem)


class SampleClock:
    r"""Which samples of the grid :math:`t_0 + j\,T_s` each communication step runs.

    Parameters
    ----------
    T_s : float
        Sampling time [s], > 0.
    t0 : float
        Start time [s]: the grid's origin and the first communication point.
    error : type of ModelError
        Exception class raised on refusal (the core's own).
    system : str
        Who runs the samples, for messages ("the planner").
    strict : bool
        Refuse a step that does not start where the last one ended (:meth:`check_point`): for a
        core that cannot restore an earlier state.

    Attributes
    ----------
    index : int
        Grid points passed so far: samples :math:`j = 1 \ldots` ``index`` have run.
    end : float
        The last communication point reached [s] (:math:`t_0` before any step).
    notify : callable or None
        Called once with a message the first time a leftover step is a no-op (the FMU logs it).
    """

    __slots__ = ("T_s", "t0", "tol", "error", "system", "strict", "index", "end", "notify", "noted",
                 "_h", "_n", "_lo", "_hi")

    def __init__(self, T_s: float, t0: float = 0.0, error: type[ModelError] = ModelError,
                 system: str = "a discrete-time model", strict: bool = False):
        self.T_s, self.t0 = float(T_s), float(t0)
        self.tol = GRID_RTOL * self.T_s
        self.error, self.system, self.strict = error, system, strict
        self.index = 0
        self.end = self.t0
        self.notify: Optional[Callable[[str], None]] = None
        self.noted = False
        # the fast path: a step size of n whole samples, and the communication points it takes
        # (within a quarter of the tolerance of grid point ``index``: the step then ends within
        # the tolerance of grid point ``index + n``, as the full count would find)
        self._h: Optional[float] = None
        self._n = 0
        self._lo = self._hi = math.nan

    def grid_index(self, t: float) -> int:
        r"""Number of grid points :math:`t_0 + j T_s`, :math:`j \ge 1`, at or before ``t`` [s]
        (a time within the tolerance of a grid point counts as that point)."""
        x = (t - self.t0) / self.T_s
        j = round(x)
        if abs(t - (self.t0 + j * self.T_s)) <= self.tol:
            return j
        return math.floor(x)

    def check_point(self, t: float) -> None:
        r"""Refuse a communication point other than the last one reached (:attr:`end`).

        For a core that cannot restore an earlier state: a gap, a repeat or a rollback is
        refused, within :data:`MULTIPLE_RTOL` of :math:`\max(|t|, |end|, T_s)`.
        """
        end = self.end
        if t != end and not (_isfinite(t) and abs(t - end) <= MULTIPLE_RTOL * max(abs(t), abs(end), self.T_s)):
            raise self.error(f"doStep at t = {t!r} s, but {self.system} is at t = {end!r} s (sample {self.index}): "
                             "communication points must follow each other without gaps or repeats "
                             "(t_next = t + h)")

    def advance(self, t: float, h: float) -> int:
        r"""The number of samples the step :math:`(t, t + h]` runs (0: it only holds); moves the clock.

        Raises
        ------
        ModelError
            (as ``error``) if :math:`h \le 0`, :math:`h` or :math:`t` is not finite, the step
            holds more than :data:`MAX_SAMPLES_PER_STEP` samples, or (``strict``) it does not
            start at :attr:`end`; the clock does not move.
        """
        if h == self._h and self._lo <= t <= self._hi:
            # a run of steps of n whole samples from grid point to grid point
            n = self._n
            self.index = index = self.index + n
            grid = self.t0 + index * self.T_s
            quarter = 0.25 * self.tol
            self._lo, self._hi = grid - quarter, grid + quarter
            self.end = t + h
            return n
        return self._advance(t, h)

    def _advance(self, t: float, h: float) -> int:
        """:meth:`advance` worked out in full."""
        refuse_step_size(h, self.error)
        if self.strict:
            self.check_point(t)
        if not _isfinite(t):
            raise self.error(f"communication point t = {t!r} s refused: not a finite time")
        T_s, tol = self.T_s, self.tol
        if not h / T_s <= MAX_SAMPLES_PER_STEP + 1 or not _isfinite((t + h - self.t0) / T_s):
            raise self.error(f"step size h = {h!r} s holds about {h / T_s:.3g} samples of T_s = {T_s!r} s; "
                             f"at most {MAX_SAMPLES_PER_STEP} per doStep")
        first = self.index if abs(t - self.end) <= tol else self.grid_index(t)
        last = self.grid_index(t + h)
        n = max(last - first, 0)
        if n > MAX_SAMPLES_PER_STEP:
            raise self.error(f"step size h = {h!r} s holds {n} samples of T_s = {T_s!r} s; "
                             f"at most {MAX_SAMPLES_PER_STEP} per doStep")
        grid = self.t0 + last * T_s
        quarter = 0.25 * tol
        if (n >= 1 and abs(h - n * T_s) <= quarter and abs(t - (self.t0 + first * T_s)) <= quarter
                and abs(t + h - grid) <= quarter):
            self._h, self._n, self._lo, self._hi = h, n, grid - quarter, grid + quarter
        else:
            self._h, self._n, self._lo, self._hi = None, 0, math.nan, math.nan
        if n == 0 and h <= tol and abs(t - grid) <= tol and not self.noted:
            self.noted = True
            if self.notify is not None:
                self.notify(f"t = {t!r} s: a step of h = {h!r} s, below {GRID_RTOL:g} T_s, ends on the sample "
                            f"point t = {grid!r} s: {self.system} holds its outputs (such steps are not "
                            "logged again)")
        self.index, self.end = last, t + h
        return n

    def run(self, n: int) -> None:
        """Move the clock by ``n`` whole samples from a grid point (a core stepped by sample counts)."""
        self.index += n
        self.end = grid = self.t0 + self.index * self.T_s
        quarter = 0.25 * self.tol
        self._h, self._lo, self._hi = None, grid - quarter, grid + quarter
