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
Pure Python: no pythonfmu, no numpy.
"""
from __future__ import annotations

import math

from .errors import ModelError

#: relative tolerance of "h is a whole multiple of T_s" and of "t is t_0 + k T_s"
MULTIPLE_RTOL = 1e-9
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
