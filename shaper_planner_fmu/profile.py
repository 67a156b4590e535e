r"""One shaped move: the paper's LSPB convolved with a shaper's impulses, sampled (pure core).

The unshaped move
-----------------
The paper's trolley reference of one transition is the LSPB of ``planner_fmu.profile``,
normalized here to a unit displacement: with :math:`v_r = 1/(t_f - t_b)`, its velocity is

.. math::  \dot p(s) = \begin{cases} v_r\,s/t_b & 0 \le s \le t_b\\ v_r & t_b \le s \le t_f - t_b\\
                       v_r\,(t_f - s)/t_b & t_f - t_b \le s \le t_f\\ 0 & \text{otherwise}\end{cases}

and a move from :math:`d_0` to :math:`d_1` is :math:`d_0 + (d_1 - d_0)\,p`.  The hoist is not
shaped: its reference is the paper planner's own (``planner_fmu.model.Planner``, sampled for
one transition).

Convolution with the impulses, fixed and scheduled
--------------------------------------------------
A shaper (``shaper``) is amplitudes :math:`A_i` at pendulum phases :math:`\theta_i` (0, pi,
2 pi).  Let :math:`\varphi(t)` be the phase the pendulum accumulates from the start of the
move, :math:`s_i(t) = \varphi^{-1}(\varphi(t) - \theta_i)` the time whose phase lies
:math:`\theta_i` behind :math:`t` (none while :math:`\varphi(t) < \theta_i`: the copy has not
started), and :math:`\sigma_i(s) = \varphi^{-1}(\varphi(s) + \theta_i)` its inverse, the time at
which copy i replays the input time s.  The shaped velocity is

.. math::  v_s(t) = c \sum_i A_i\, \dot p(s_i(t)) .

* **Fixed** (``frequency_mode = 0``): :math:`\varphi(t) = \omega_d t`, :math:`\omega_d =
  \sqrt{g/l_{design}}`; then :math:`s_i(t) = t - \theta_i/\omega_d`, :math:`c = 1`, and
  :math:`v_s` is the ordinary convolution of :math:`\dot p` with :math:`\sum_i A_i\delta(t - t_i)`.
* **Scheduled** (``frequency_mode = 1``): :math:`\varphi(t) = \int_0^t \sqrt{g/l(\tau)}\,d\tau`
  with :math:`l` the reference rope length.  Copy :math:`i` is the unshaped *velocity*,
  time-warped: it replays the unshaped move with a delay that is, at every moment, the time
  the pendulum of the current rope length needs to turn by :math:`\theta_i`.  Warping the
  velocity makes the convolution exact in the pendulum's phase: the acceleration of copy i is
  :math:`\ddot p(s_i)\,\dot s_i`, so :math:`\int a_i(t)\,e^{-j\varphi(t)}dt =
  e^{-j\theta_i}\int \ddot p(s)\,e^{-j\varphi(s)}ds` -- each copy excites the swing exactly
  like the unshaped move, turned by :math:`\theta_i`, and the copies cancel as the impulses
  do at a constant frequency.  (What it neglects is the slow change of the swing's amplitude
  with the rope length, which a lowering rope damps and a lifting one excites.)  Every copy
  starts and ends at rest and cruises at the speed of the unshaped move, but the warp changes
  the distance it covers by :math:`-\int \ddot p(s)\,(\sigma_i(s) - s)\,ds` (the delay at the
  decelerating blend against the one at the accelerating blend).  The common factor
  :math:`c` (0.988 to 1 for the paper's moves) scales the whole shaped velocity so that
  the move covers exactly its distance; a common factor does not change the cancellation.
  With a constant rope the scheduled shaper is the fixed one.

  :math:`l(\tau)` is the reference rope length the FMU outputs, linearly interpolated between
  samples, :math:`l_{low}` before and after the hoist profile.  Over one sample interval with
  :math:`l` going linearly from :math:`l_a` to :math:`l_b` the phase grows by
  :math:`2 T_s\sqrt g/(\sqrt{l_a} + \sqrt{l_b})`, and a phase :math:`\Delta\varphi` into the
  interval is reached after :math:`u = \Delta\varphi\sqrt{l_a/g} + (l_b - l_a)\Delta\varphi^2/(4 g T_s)`:
  both in closed form, so :math:`\varphi^{-1}` is exact.

Sampling: the references obey the reference model (24)-(25)
----------------------------------------------------------
The FMU outputs, at sample k of the move (k = 0 its first, at :math:`t = kT_s`),

.. math::  V(k) = v_s(kT_s),\quad P(k+1) = P(k) + T_s V(k),\ P(0) = 0,\quad
           A(k) = \frac{V(k+1) - V(k)}{T_s}

(times the displacement): the paper's reference model, forward Euler, as its own planner
integrates it, so a controller that integrates the commanded acceleration (the feedforward
(27)) sees consistent references.  :math:`A(k)` is the shaped acceleration averaged over the
sample.  The scale :math:`c` is computed on these samples,
:math:`c = 1/(T_s\sum_k \sum_i A_i \dot p(s_i(kT_s)))`, so the sampled move ends exactly on
the goal (for the fixed shaper that sum is exactly :math:`1/v_r \cdot v_r = 1` to rounding,
as for the paper's own LSPB).  With the identity shaper this is sample for sample the paper
planner's trolley reference.  The move is at rest (and exactly at the goal) from sample
:math:`n = \lceil t_e/T_s\rceil` on, :math:`t_e = \sigma_N(t_f)` the end of the last copy.

Zones of sample k, by its time :math:`kT_s`: 1 until the last copy of the accelerating blend
has ended (:math:`t_a = \sigma_N(t_b)`), 2 until the decelerating blend's first copy starts
(:math:`t_f - t_b`), then 3 until the move is at rest.  A shaper fits a move when
:math:`t_a \le t_f - t_b`: its copies of the accelerating blend have all ended before the
decelerating blend starts, so the shaped move still reaches its cruise speed (its
constant-velocity zone may be empty).  One that does not fit is refused.

Everything here runs once, at initialization (plain floats, no numpy).
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from typing import Optional, Sequence

from .shaper import Shaper

#: tolerance of "a time is a whole number of samples" (relative to T_s)
_SAMPLE_TOL = 1e-9


def lspb_velocity(s: float, t_b: float, t_f: float) -> float:
    """Normalized LSPB velocity dp/ds [1/s] (module docstring): 0 outside [0, t_f]."""
    if s <= 0.0 or s >= t_f:
        return 0.0
    v_r = 1.0 / (t_f - t_b)
    if s < t_b:
        return v_r * s / t_b
    if s <= t_f - t_b:
        return v_r
    return v_r * (t_f - s) / t_b


class Phase:
    r"""The pendulum's phase :math:`\varphi(t)` from the start of a move, and its inverse.

    Fixed: ``Phase.fixed(omega)``.  Scheduled: ``Phase.scheduled(lengths, T_s, g)`` with
    ``lengths[j]`` the rope length at :math:`t = jT_s` (linear in between, the last value
    after the end).
    """

    def __init__(self, omega: float = 0.0, lengths: Optional[Sequence[float]] = None, T_s: float = 0.0,
                 g: float = 0.0):
        self.omega = omega
        self._fixed = lengths is None
        self.lengths: list[float] = [] if lengths is None else list(lengths)
        self.T_s, self.g = T_s, g
        if lengths is not None:
            root_g = math.sqrt(g)
            grid = [0.0]
            for la, lb in zip(lengths, lengths[1:]):
                grid.append(grid[-1] + 2.0 * T_s * root_g / (math.sqrt(la) + math.sqrt(lb)))
            self.grid = grid
            self.omega_end = math.sqrt(g / lengths[-1])

    @classmethod
    def fixed(cls, omega: float) -> "Phase":
        return cls(omega=omega)

    @classmethod
    def scheduled(cls, lengths: Sequence[float], T_s: float, g: float) -> "Phase":
        return cls(lengths=lengths, T_s=T_s, g=g)

    @property
    def is_fixed(self) -> bool:
        return self._fixed

    def at(self, t: float) -> float:
        """:math:`\\varphi(t)` [rad] for t >= 0."""
        if self.is_fixed:
            return self.omega * t
        T = self.T_s
        j = int(t / T)
        if j >= len(self.grid) - 1:
            return self.grid[-1] + (t - (len(self.grid) - 1) * T) * self.omega_end
        u = t - j * T
        la, lb = self.lengths[j], self.lengths[j + 1]
        slope = (lb - la) / T
        # integral of sqrt(g/(la + slope*tau)) over [0, u]
        return self.grid[j] + 2.0 * math.sqrt(self.g) * u / (math.sqrt(la) + math.sqrt(la + slope * u))

    def inverse(self, phase: float) -> float:
        """The time t >= 0 with :math:`\\varphi(t)` = ``phase`` (``phase`` >= 0)."""
        if self.is_fixed:
            return phase / self.omega
        grid, T, g = self.grid, self.T_s, self.g
        if phase >= grid[-1]:
            return (len(grid) - 1) * T + (phase - grid[-1]) / self.omega_end
        j = bisect.bisect_right(grid, phase) - 1
        d = phase - grid[j]
        la, lb = self.lengths[j], self.lengths[j + 1]
        u = d * math.sqrt(la / g) + (lb - la) * d * d / (4.0 * g * T)
        return j * T + min(max(u, 0.0), T)

    def copy_time(self, t: float, theta: float) -> float:
        """:math:`s_i(t) = \\varphi^{-1}(\\varphi(t) - \\theta)`: the input time a copy delayed by
        the phase ``theta`` replays at ``t`` (-inf while :math:`\\varphi(t) < \\theta`)."""
        if theta == 0.0:
            return t
        if self.is_fixed:
            return t - theta / self.omega
        if t <= 0.0:
            return -math.inf
        phase = self.at(t) - theta
        return -math.inf if phase < 0.0 else self.inverse(phase)

    def delayed(self, s: float, theta: float) -> float:
        """:math:`\\sigma(s) = \\varphi^{-1}(\\varphi(s) + \\theta)`: when a copy delayed by ``theta``
        replays the input time ``s`` (s >= 0)."""
        if self.is_fixed:
            return s + theta / self.omega
        return self.inverse(self.at(s) + theta)


def shaped_velocity(t: float, shaper: Shaper, phase: Phase, t_b: float, t_f: float) -> float:
    """:math:`\\sum_i A_i\\, \\dot p(s_i(t))` (before the scale c), normalized."""
    total = 0.0
    for a, theta in zip(shaper.amplitudes, shaper.phases):
        s = phase.copy_time(t, theta)
        if s > 0.0:
            total += a * lspb_velocity(s, t_b, t_f)
    return total


def _ceil_samples(t: float, T_s: float) -> int:
    """ceil(t/T_s), with a time within _SAMPLE_TOL samples of a whole number taken as that number."""
    x = t / T_s
    n = round(x)
    return n if abs(x - n) <= _SAMPLE_TOL else math.ceil(x)


@dataclass(frozen=True)
class ShapedMove:
    """One shaped move, sampled: normalized position, velocity, acceleration and zones.

    Attributes
    ----------
    P, V, A : tuple of float
        Per sample k = 0 .. n - 1 of the move: normalized position [-], velocity [1/s] and
        acceleration [1/s^2] (multiply by the displacement).  From sample n on the move is at
        rest at 1.
    zones : tuple of int
        Zone of every sample k < n (1, 2, 3).
    n : int
        Samples of the move (the first sample at rest is n).
    t_accel_end : float
        :math:`t_a`: end of the last copy of the accelerating blend [s, from the move's start].
    t_end : float
        :math:`t_e`: end of the last copy of the move (continuous time) [s].
    scale : float
        :math:`c`: the cruise speed of the shaped move over the paper's :math:`v_r` (1 for a fixed
        shaper, to rounding).
    """

    P: tuple
    V: tuple
    A: tuple
    zones: tuple
    n: int
    t_accel_end: float
    t_end: float
    scale: float


def shape_move(shaper: Shaper, phase: Phase, t_b: float, t_f: float, T_s: float) -> ShapedMove:
    """Sample the shaped move (module docstring); no fit check (see :func:`fit_problem`)."""
    last = shaper.last_phase
    t_a = phase.delayed(t_b, last)
    t_e = phase.delayed(t_f, last)
    n = _ceil_samples(t_e, T_s)
    raw = [shaped_velocity(k * T_s, shaper, phase, t_b, t_f) for k in range(n)]
    scale = 1.0 / (T_s * math.fsum(raw))
    V = [scale * v for v in raw] + [0.0]                              # V[n] = 0: at rest
    A = [(V[k + 1] - V[k]) / T_s for k in range(n)]
    P = [0.0]
    for k in range(n - 1):
        P.append(P[-1] + T_s * V[k])
    decel = t_f - t_b
    tol = _SAMPLE_TOL * T_s
    zones = tuple(1 if k * T_s < t_a - tol else (2 if k * T_s < decel - tol else 3) for k in range(n))
    return ShapedMove(P=tuple(P), V=tuple(V[:n]), A=tuple(A), zones=zones, n=n, t_accel_end=t_a,
                      t_end=t_e, scale=scale)


def fit_problem(shaper: Shaper, phase: Phase, t_b: float, t_f: float) -> str | None:
    """Why ``shaper`` does not fit the move (None if it fits): its copies of the accelerating
    blend must have ended before the decelerating blend starts, :math:`\\sigma_N(t_b) \\le t_f - t_b`."""
    t_a = phase.delayed(t_b, shaper.last_phase)
    spare = t_f - 2.0 * t_b
    if t_a - t_b > spare + _SAMPLE_TOL * max(1.0, t_f):
        return (f"it lasts {t_a - t_b:.4g} s after the accelerating blend, longer than the constant-velocity "
                f"zone t_f - 2*t_b = {spare:.4g} s: the shaped accelerating zone would not end before the "
                f"decelerating zone starts (the move would never reach its cruise speed)")
    return None
