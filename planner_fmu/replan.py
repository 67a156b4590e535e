r"""Re-planning of the decelerating zone (paper section 5, Steps 1-3 and Fig. 6), pure core.

At the first sample of a decelerating zone the swing correction has left the reference at
:math:`(x_{rd}, y_{rd})` instead of where the plan put it.  The zone is re-planned so that
the reference model (24)-(25), started from :math:`[x_{rd}, v_{xc}]` and driven by the
constant :math:`u_{c,x} = a_{xc}`, comes to rest exactly at the goal.

Sampled form of Step 1
----------------------
The paper's :math:`v_c = 2\Delta/t_b` is the continuous parabola.  The reference model is
sampled, :math:`d(k+1) = d(k) + T_s v(k)`, :math:`v(k+1) = v(k) + T_s u_c`: over
:math:`n = t_b'/T_s` samples of :math:`u_c = -v_c/t_b'` the velocity reaches exactly 0 and
the position advances by

.. math::  T_s \sum_{j=0}^{n-1} \Big(v_c - j\,T_s \frac{v_c}{t_b'}\Big)
           = v_c\,\frac{t_b' + T_s}{2} ,

so the planner uses

.. math::  v_c = \frac{2\,\Delta}{t_b' + T_s},\qquad a_c = -\frac{v_c}{t_b'},\qquad
           \Delta = d_f - d_{rd},

which tends to the paper's formula as :math:`T_s \to 0`, reproduces the planned cruise
speed exactly when nothing drifted, and puts the reference on the goal (the paper's form
would miss it by :math:`\Delta\,T_s/t_b`, about 0.8 mm for the fast trajectory).

The flowchart
-------------
1. :math:`t_b' = t_b`, :math:`v_{ic} = 2\Delta_i/(t_b' + T_s)`, flag = 0.
2. If :math:`|v_{xc}| > v_{max}` or :math:`|v_{yc}| > v_{max}`: the shortest
   :math:`t_b'` with :math:`2|\Delta_i|/(t_b' + T_s) \le v_{max}` for both axes, i.e.
   :math:`t_b' + T_s \ge 2\max|\Delta_i|/v_{max}`; recompute :math:`v_{ic}`; flag = 1.
3. :math:`a_{ic} = -v_{ic}/t_b'`.
4. If :math:`|a_{xc}| > a_{max}` or :math:`|a_{yc}| > a_{max}`: fall back to the planned
   cruise speeds :math:`v_{ri}`: :math:`t_b' + T_s \ge \max_i 2|\Delta_i|/v_{ri}`, never
   shorter than the :math:`t_b'` of step 2; recompute; flag = 1.  Then
   :math:`|v_{ic}| \le v_{ri}` and, because this :math:`t_b'` exceeds :math:`t_b` (the
   violation implies :math:`|v_{ic}| > a_{max} t_b \ge v_{ri}`),
   :math:`|a_{ic}| \le v_{ri}/t_b' < a_{ri} \le a_{max}`.

An axis with no planned motion (:math:`v_{ri} = 0`) but a drift falls back to
:math:`\min(v_{max}, a_{max} t_b)`, the largest cruise speed a plan with this :math:`t_b`
may have; the same bounds follow.

Every :math:`t_b'` is rounded up to a multiple of :math:`2 T_s`: the hoist's triangular
descent switches at :math:`t_b'/2`, which must fall on a sample for the rope to land exactly
on :math:`l_{low}`.  After rounding, the bounds are re-checked in exact float comparison and
:math:`t_b'` grows by :math:`2 T_s` while one is exceeded by a rounding error; the whole
procedure is constant-time and bounded by the paper's 15 cycles.
"""
from __future__ import annotations

import math
from typing import NamedTuple

from cranefmi.errors import ModelError

from .variables import BRANCH_ACCELERATION, BRANCH_BOTH, BRANCH_NONE, BRANCH_VELOCITY, MULTIPLE_RTOL, REPLAN_MAX_CYCLES

_ceil = math.ceil


class ReplanError(ModelError):
    """The re-planning could not meet the limits (only possible with non-finite input)."""


class Replan(NamedTuple):
    """Result of one re-planning.

    Attributes
    ----------
    n : int
        Samples of the decelerating zone, t_b' = n*T_s (even).
    v_xc, v_yc : float
        Correction velocities [m/s]: the reference velocities at the zone's first sample.
    a_xc, a_yc : float
        Correction accelerations [m/s^2], commanded over the whole zone.
    branch : int
        Branch of Fig. 6 (``variables.BRANCH_*``).
    """

    n: int
    v_xc: float
    v_yc: float
    a_xc: float
    a_yc: float
    branch: int


def even_samples_at_least(q: float) -> int:
    """Smallest even integer n >= q, forgiving q a relative rounding error of MULTIPLE_RTOL.

    The forgiven error can only make n one pair of samples too short for the bound it was
    computed from; the caller re-checks the bound exactly and adds the pair if needed.
    """
    return 2 * _ceil(0.5 * q - MULTIPLE_RTOL * abs(q))


def replan_deceleration(dx: float, dy: float, n_b: int, T_s: float, v_max: float, a_max: float,
                        v_fx: float, v_fy: float) -> Replan:
    """Steps 1-3 / Fig. 6 of the paper in the sampled form (module docstring).

    Parameters
    ----------
    dx, dy : float
        Remaining distance to the goal, Delta = d_f - d_rd [m], per axis.
    n_b : int
        Planned decelerating samples, t_b = n_b*T_s (even).
    T_s : float
        Sampling time [s].
    v_max, a_max : float
        Limits of the trolley speed [m/s] and acceleration [m/s^2].
    v_fx, v_fy : float
        Fallback speeds of step 4 [m/s]: the planned cruise speeds (> 0).

    Returns
    -------
    Replan
    """
    adx, ady = abs(dx), abs(dy)
    n = n_b
    span = (n + 1) * T_s                      # t_b' + T_s
    vx, vy = 2.0 * dx / span, 2.0 * dy / span
    velocity = vx > v_max or -vx > v_max or vy > v_max or -vy > v_max
    if velocity:
        # step 2: t_b' + T_s >= 2 max|Delta| / v_max
        n = max(n, even_samples_at_least(2.0 * max(adx, ady) / (v_max * T_s) - 1.0))
        for _ in range(REPLAN_MAX_CYCLES):
            span = (n + 1) * T_s
            vx, vy = 2.0 * dx / span, 2.0 * dy / span
            if abs(vx) <= v_max and abs(vy) <= v_max:
                break
            n += 2
        else:
            raise ReplanError(f"no decelerating time keeps the speed within v_max = {v_max} m/s "
                              f"(remaining distance {dx!r}, {dy!r} m)")
    t = n * T_s
    ax, ay = -vx / t, -vy / t
    acceleration = abs(ax) > a_max or abs(ay) > a_max
    if acceleration:
        # step 4: back to the planned cruise speeds, t_b' + T_s >= max 2|Delta_i| / v_ri
        need = max(2.0 * adx / (v_fx * T_s), 2.0 * ady / (v_fy * T_s)) - 1.0
        n = max(n, even_samples_at_least(need))
        for _ in range(REPLAN_MAX_CYCLES):
            span = (n + 1) * T_s
            vx, vy = 2.0 * dx / span, 2.0 * dy / span
            t = n * T_s
            ax, ay = -vx / t, -vy / t
            if (abs(vx) <= v_max and abs(vy) <= v_max and abs(ax) <= a_max and abs(ay) <= a_max
                    and abs(vx) <= v_fx and abs(vy) <= v_fy):
                break
            n += 2
        else:
            raise ReplanError(f"no decelerating time keeps the motion within v_max = {v_max} m/s, "
                              f"a_max = {a_max} m/s^2 (remaining distance {dx!r}, {dy!r} m)")
    if velocity:
        branch = BRANCH_BOTH if acceleration else BRANCH_VELOCITY
    else:
        branch = BRANCH_ACCELERATION if acceleration else BRANCH_NONE
    return Replan(n, vx, vy, ax, ay, branch)
