r"""Input shapers for an undamped pendulum: ZV, ZVD and EI (pure core).

A shaper is a train of impulses :math:`A_i\,\delta(t - t_i)`.  Convolving a reference with it
replaces every change of the reference by the same change split into parts, each delayed by
:math:`t_i`.  For a linear oscillator of natural frequency :math:`\omega` and damping
:math:`\zeta` the residual vibration after the last impulse, relative to one unit impulse, is

.. math::  V(\omega) = e^{-\zeta\omega t_N}\,
           \Big|\sum_i A_i\, e^{\zeta\omega t_i}\, e^{\,j\omega\sqrt{1-\zeta^2}\,t_i}\Big| .

The crane's pendulum has no damping, :math:`\zeta = 0`, so :math:`K = e^{-\zeta\pi/\sqrt{1-\zeta^2}} = 1`
and the damped period is :math:`T_d = 2\pi/\omega`.  The impulses of the three shapers are

=====  ======================================  ==========================
shaper amplitudes                              times
=====  ======================================  ==========================
ZV     :math:`[1, K]/(1+K) = [1/2, 1/2]`       :math:`[0, T_d/2]`
ZVD    :math:`[1, 2K, K^2]/(1+K)^2 = [1/4, 1/2, 1/4]`  :math:`[0, T_d/2, T_d]`
EI     :math:`[(1+V)/4, (1-V)/2, (1+V)/4]`      :math:`[0, T_d/2, T_d]`
=====  ======================================  ==========================

The EI (extra-insensitive) amplitudes for zero damping: three impulses at
:math:`[0, T_d/2, T_d]`, symmetric (:math:`A_1 = A_3`, which makes the residual's slope zero at
the design frequency), summing to 1, whose residual at the design frequency is the tolerated
:math:`V_{tol}` instead of 0, :math:`A_1 - A_2 + A_3 = V_{tol}`.  The residual at a frequency
ratio :math:`r = \omega/\omega_d` is :math:`|A_2 + 2 A_1\cos(\pi r)|`; with :math:`A_2 = 1 - 2A_1`,
:math:`2A_1 - (1 - 2A_1) = V_{tol}` gives :math:`A_1 = (1 + V_{tol})/4`, :math:`A_2 = (1 - V_{tol})/2`.
The residual is then :math:`V_{tol}` at :math:`r = 1` (a local maximum) and zero at
:math:`\cos(\pi r) = -(1 - V_{tol})/(1 + V_{tol})`, i.e. :math:`r = 1 \pm 0.1400` for
:math:`V_{tol} = 5\,\%`: the EI gives up exact cancellation at the design frequency for a
much wider band of small residual.

The residual curves (:func:`residual`) of the three, against the frequency ratio r, are
:math:`|\cos(\pi r/2)|` (ZV), :math:`\cos^2(\pi r/2)` (ZVD) and
:math:`|(1 - V)/2 + (1 + V)/2\,\cos(\pi r)|` (EI).

The impulse times are stored as *phases* :math:`\theta_i = \omega t_i` of the pendulum (0, pi,
2 pi): a shaper is designed for a frequency by dividing them by it, and the scheduled mode of
the planner (``profile``) places them where the pendulum's phase has advanced by
:math:`\theta_i` while its frequency changes.
"""
from __future__ import annotations

import cmath
import math
from dataclasses import dataclass

#: the pendulum's damping ratio the shapers are designed for (the crane's swing is undamped)
ZETA = 0.0
#: the EI shaper's tolerated residual vibration at the design frequency
V_TOL = 0.05


@dataclass(frozen=True)
class Shaper:
    """One input shaper: impulse amplitudes and the pendulum phases at which they act.

    Attributes
    ----------
    name : str
        "ZV", "ZVD" or "EI".
    amplitudes : tuple of float
        :math:`A_i`, positive, summing to 1.
    phases : tuple of float
        :math:`\\theta_i = \\omega t_i` [rad], increasing, the first 0.
    """

    name: str
    amplitudes: tuple
    phases: tuple

    @property
    def last_phase(self) -> float:
        """Phase of the last impulse [rad]: the shaper lasts ``last_phase/omega``."""
        return self.phases[-1]

    def times(self, omega: float) -> tuple:
        """Impulse times [s] for the natural frequency ``omega`` [rad/s]."""
        return tuple(p / omega for p in self.phases)

    def duration(self, omega: float) -> float:
        """Time from the first to the last impulse [s] at ``omega`` [rad/s]."""
        return self.last_phase / omega


def _k(zeta: float) -> float:
    """K = exp(-zeta*pi/sqrt(1 - zeta^2)): the ratio of successive half-period peaks."""
    return math.exp(-zeta * math.pi / math.sqrt(1.0 - zeta * zeta))


def zv(zeta: float = ZETA) -> Shaper:
    """Zero vibration: [1, K]/(1 + K) at [0, T_d/2]."""
    k = _k(zeta)
    return Shaper("ZV", (1.0 / (1.0 + k), k / (1.0 + k)), (0.0, math.pi))


def zvd(zeta: float = ZETA) -> Shaper:
    """Zero vibration and derivative: [1, 2K, K^2]/(1 + K)^2 at [0, T_d/2, T_d]."""
    k = _k(zeta)
    s = (1.0 + k) ** 2
    return Shaper("ZVD", (1.0 / s, 2.0 * k / s, k * k / s), (0.0, math.pi, 2.0 * math.pi))


def ei(v_tol: float = V_TOL) -> Shaper:
    """Extra insensitive for zero damping: [(1+V)/4, (1-V)/2, (1+V)/4] at [0, T_d/2, T_d]."""
    a1 = (1.0 + v_tol) / 4.0
    return Shaper("EI", (a1, (1.0 - v_tol) / 2.0, a1), (0.0, math.pi, 2.0 * math.pi))


#: values of the ``shaper`` parameter
SHAPERS = {0: zv, 1: zvd, 2: ei}
SHAPER_NAMES = {0: "ZV", 1: "ZVD", 2: "EI"}


def by_code(code: int) -> Shaper:
    """The shaper of a ``shaper`` parameter value (KeyError if there is none)."""
    return SHAPERS[code]()


def residual(shaper: Shaper, ratio: float) -> float:
    """Residual vibration of ``shaper`` (designed for omega_d, undamped) on an oscillator of
    frequency ``ratio * omega_d``, relative to the unshaped one: :math:`|\\sum_i A_i e^{j r \\theta_i}|`."""
    return abs(sum(a * cmath.exp(1j * ratio * p) for a, p in zip(shaper.amplitudes, shaper.phases)))


def residual_analytic(name: str, ratio: float, v_tol: float = V_TOL) -> float:
    """The closed forms of the module docstring: ZV |cos(pi r/2)|, ZVD cos^2(pi r/2), EI."""
    c = math.cos(math.pi * ratio / 2.0)
    if name == "ZV":
        return abs(c)
    if name == "ZVD":
        return c * c
    if name == "EI":
        return abs((1.0 - v_tol) / 2.0 + (1.0 + v_tol) / 2.0 * math.cos(math.pi * ratio))
    raise KeyError(name)
