r"""The plan of one experiment: parameters, start-up checks, and the LSPB/hoist profile (pure core).

One **transition** (paper section 4.1, Table 2) moves the trolley from :math:`(x_0, y_0)` to
:math:`(x_f, y_f)` in :math:`t_f` with parabolic blends of :math:`t_b`, and lifts the rope
from :math:`l_{low}` to :math:`l_{high}` in the accelerating zone and lowers it back in the
decelerating zone.  Per trolley axis, with :math:`d_f` the signed distance,

.. math::  v_r = \frac{|d_f|}{t_f - t_b},\qquad a_r = \frac{v_r}{t_b},\qquad
           a_{ref}(\tau) = \begin{cases} +a_r\,\mathrm{sign}(d_f) & 0 \le \tau < t_b\\
                                          0 & t_b \le \tau < t_f - t_b\\
                                          -a_r\,\mathrm{sign}(d_f) & t_f - t_b \le \tau < t_f\end{cases}

and for the hoist, :math:`\Delta l = l_{low} - l_{high}`, :math:`a_{lr} = 4\Delta l/t_b^2`:
:math:`-a_{lr}` then :math:`+a_{lr}` over the two halves of the accelerating zone, and
:math:`+a_{lr}` then :math:`-a_{lr}` over the decelerating zone (peak speed
:math:`v_{lr} = 2|\Delta l|/t_b`).

The profile in the sampled reference model
------------------------------------------
The reference model (24)-(25) is forward Euler, :math:`d(k+1) = d(k) + T_s v(k)`,
:math:`v(k+1) = v(k) + T_s u_c(k)`.  With :math:`n_b = t_b/T_s` samples of :math:`a_r` the
velocity reaches :math:`v_r` exactly, and the position after sample :math:`n` of the
accelerating zone is :math:`d_0 + a_r T_s^2\,n(n-1)/2`: at :math:`t_b` the reference lags
the continuous parabola by :math:`a_r t_b T_s/2 = v_r T_s/2` (it runs half a sample late
through the constant zone).  The decelerating zone gains exactly that back, so every
transition still covers :math:`v_r (t_f - t_b) = |d_f|` and ends at rest on the goal.  The
hoist's two symmetric halves of :math:`n_b/2` samples each cover :math:`a_{lr} T_s^2
(n_b/2)^2 = \Delta l` exactly, which is why :math:`t_b/2` (and every re-planned
:math:`t_b'/2`) must be a multiple of :math:`T_s`.

Everything here runs once, at initialization.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from cranefmi.errors import ModelError
from cranefmi.variables import TableParameters

from .variables import EQ43_FACTOR, FROM_TRAJECTORY, MULTIPLE_RTOL, TABLE_2, TRAJECTORIES, VARIABLES


class PlannerError(ModelError):
    """The planner refuses a parameter set, a step or an input; the message says why."""


@dataclass
class ExperimentParameters:
    """The experiment's fields of a planner's parameter dataclass (the paper planner's and the
    shaping planner's).

    ``trajectory`` (0 slow, 1 fast) selects the row of Table 2; ``t_b``, ``t_f`` [s],
    ``l_low``, ``l_high`` [m] override it when not 0; ``x0, y0, xf, yf`` [m] start and goal;
    ``repetitions``, ``dwell`` [s]; the sampling time ``T_s`` [s].
    """

    trajectory: int
    t_b: float
    t_f: float
    l_low: float
    l_high: float
    x0: float
    y0: float
    xf: float
    yf: float
    repetitions: int
    dwell: float
    T_s: float


@dataclass
class PlannerParameters(ExperimentParameters, TableParameters):
    """Everything the planner is configured with; defaults are the paper's (``variables.py``).

    The experiment (:class:`ExperimentParameters`), then ``swing_control``, ``k_theta_x``,
    ``k_theta_y`` [m/(s.rad)], ``enforce_eq43`` and the limits ``v_max`` [m/s], ``a_max`` [m/s^2].
    """

    swing_control: bool
    k_theta_x: float
    k_theta_y: float
    enforce_eq43: bool
    v_max: float
    a_max: float

    TABLE = VARIABLES
    KIND = "planner"


def samples(name: str, value: float, T_s: float, multiple: int = 1, why: str = "") -> int:
    """``value/T_s`` as an integer multiple of ``multiple``, or PlannerError.

    Parameters
    ----------
    name : str
        What ``value`` is, for the message.
    value, T_s : float
        A duration and the sampling time [s].
    multiple : int
        The sample count must be a multiple of this (2 for t_b: its half is a boundary too).
    why : str
        Reason for the requirement, appended to the message.
    """
    unit = multiple * T_s
    if not math.isfinite(value / unit):
        raise PlannerError(f"{name} = {value!r} s is {value / unit!r} samples of T_s = {T_s!r} s: "
                           "not a countable number of samples")
    n = round(value / unit)
    if abs(value - n * unit) > MULTIPLE_RTOL * max(abs(value), unit):
        what = "T_s" if multiple == 1 else f"{multiple}*T_s"
        raise PlannerError(f"{name} = {value!r} s is not a whole multiple of {what} = {unit!r} s "
                           f"(relative tolerance {MULTIPLE_RTOL:g}){why}")
    return n * multiple


@dataclass(frozen=True)
class Plan:
    """The validated plan of an experiment; every duration is a sample count.

    Attributes
    ----------
    T_s : float
        Sampling time [s].
    n_b, n_f, n_c, n_w : int
        Samples of t_b, t_f, of the constant zone t_f - 2*t_b and of the dwell.
    repetitions : int
    x0, y0, xf, yf : float
        Forward start and goal [m].
    l_low, l_high, dl : float
        Rope lengths and the lift dl = l_low - l_high [m].
    a_x, a_y : float
        Signed blend accelerations of the forward transition, a_r*sign(d_f) [m/s^2].
    v_rx, v_ry, a_rx, a_ry : float
        Cruise speeds [m/s] and blend accelerations [m/s^2] (magnitudes).
    a_lr, v_lr : float
        Signed hoist acceleration 4*dl/t_b^2 [m/s^2] (the accelerating zone starts with
        -a_lr) and the peak hoisting speed 2*|dl|/t_b [m/s].
    v_fx, v_fy : float
        Fallback speeds of the re-planning's step 4 [m/s] (``replan`` module).
    swing_control : bool
    k_x, k_y : float
        Swing gains [m/(s.rad)].
    v_max, a_max : float
    warnings : tuple of str
        Checks the user chose to run despite (eq. 43 with ``enforce_eq43`` false).
    """

    T_s: float
    n_b: int
    n_f: int
    n_c: int
    n_w: int
    repetitions: int
    x0: float
    y0: float
    xf: float
    yf: float
    l_low: float
    l_high: float
    dl: float
    a_x: float
    a_y: float
    v_rx: float
    v_ry: float
    a_rx: float
    a_ry: float
    a_lr: float
    v_lr: float
    v_fx: float
    v_fy: float
    swing_control: bool
    k_x: float
    k_y: float
    v_max: float
    a_max: float
    warnings: tuple = ()

    @property
    def t_b(self) -> float:
        return self.n_b * self.T_s

    @property
    def t_f(self) -> float:
        return self.n_f * self.T_s

    @property
    def n_total(self) -> int:
        """Samples of the whole experiment as planned (before any re-planning)."""
        return self.repetitions * 2 * (self.n_f + self.n_w)

    def outputs(self) -> tuple:
        """Values of ``variables.PLAN_OUTPUTS``."""
        return (self.t_b, self.t_f, self.l_low, self.l_high, self.v_rx, self.v_ry,
                self.a_rx, self.a_ry, self.v_lr, abs(self.a_lr))


def _check_values(p: PlannerParameters, T_s: float, t_b: float, t_f: float, l_low: float, l_high: float) -> None:
    """The plan's scalar values: positive times and limits, non-negative gains, a positive rope."""
    for name, value in (("T_s", T_s), ("t_b", t_b), ("t_f", t_f), ("v_max", p.v_max), ("a_max", p.a_max)):
        if not (math.isfinite(value) and value > 0.0):
            raise PlannerError(f"{name} = {value!r} must be a finite number > 0")
    for name, value in (("dwell", p.dwell), ("k_theta_x", p.k_theta_x), ("k_theta_y", p.k_theta_y)):
        if not (math.isfinite(value) and value >= 0.0):
            raise PlannerError(f"{name} = {value!r} must be a finite number >= 0")
    if p.repetitions < 1:
        raise PlannerError(f"repetitions = {p.repetitions} must be at least 1")
    # the triangular hoist profile is monotone between l_low and l_high
    for name, value in (("l_low", l_low), ("l_high", l_high)):
        if not math.isfinite(value) or value <= 0.0:
            raise PlannerError(
                f"the hoist profile would take the rope to l = {name} = {value!r} m <= 0 (the load "
                f"would reach or pass the trolley); l_low and l_high must be > 0")


def _zone_samples(p: PlannerParameters, T_s: float, t_b: float, t_f: float) -> tuple[int, int, int]:
    """Samples of t_b, t_f and the dwell: every zone boundary falls on a sample."""
    n_b = samples("t_b", t_b, T_s, 2, why=": the hoist profile switches at t_b/2, which must fall on a "
                  "sample like every zone boundary")
    n_f = samples("t_f", t_f, T_s, why=": every zone boundary must fall on a sample")
    n_w = samples("dwell", float(p.dwell), T_s, why=": every transition must start on a sample")
    if n_b < 2:
        raise PlannerError(f"t_b = {t_b!r} s gives no sample in the accelerating zone (T_s = {T_s!r} s)")
    if n_f < 2 * n_b:
        raise PlannerError(f"t_f = {t_f!r} s < 2*t_b = {2 * t_b!r} s: the accelerating and decelerating "
                           f"zones would overlap")
    return n_b, n_f, n_w


def _trolley_axis(p: PlannerParameters, axis: str, d0: float, d1: float, t_b: float, t_f: float
                  ) -> tuple[float, float, float]:
    """(signed blend acceleration, cruise speed v_r, blend acceleration a_r) of one trolley axis,
    checked against the rig's limits."""
    for name, value in ((f"{axis}0", d0), (f"{axis}f", d1)):
        if not math.isfinite(value):
            raise PlannerError(f"{name} = {value!r} is not a finite position")
    df = float(d1) - float(d0)
    v_r = abs(df) / (t_f - t_b)
    a_r = v_r / t_b
    if v_r > p.v_max:
        raise PlannerError(
            f"{axis}: cruise speed v_r = |{axis}f - {axis}0|/(t_f - t_b) = {abs(df):g}/{t_f - t_b:g} = "
            f"{v_r:g} m/s exceeds v_max = {p.v_max:g} m/s; lengthen t_f or shorten the move")
    if a_r > p.a_max:
        raise PlannerError(
            f"{axis}: blend acceleration a_r = v_r/t_b = {v_r:g}/{t_b:g} = {a_r:g} m/s^2 exceeds "
            f"a_max = {p.a_max:g} m/s^2; lengthen t_b or t_f")
    return (math.copysign(a_r, df) if df != 0.0 else 0.0, v_r, a_r)


def _eq43_warnings(p: PlannerParameters, v_lr: float) -> list[str]:
    """Eq. (43) under load swing control: refused, or warnings when ``enforce_eq43`` is false."""
    warnings: list[str] = []
    if not p.swing_control:
        return warnings
    bound = EQ43_FACTOR * v_lr
    for name, k in (("k_theta_x", p.k_theta_x), ("k_theta_y", p.k_theta_y)):
        if k < bound:
            message = (f"{name} = {k:g} m/(s.rad) < {EQ43_FACTOR:g}*|l_dot|max = {EQ43_FACTOR:g}*"
                       f"{v_lr:g} = {bound:g} m/s (eq. 43): with this hoisting speed the swing "
                       f"dynamics under load swing control are not shown output strictly passive "
                       f"(no finite-gain L2 stability); raise the gain, hoist more slowly "
                       f"(|l_dot|max = 2*|l_low - l_high|/t_b) or turn swing_control off")
            if p.enforce_eq43:
                raise PlannerError(message)
            warnings.append(message + "; running anyway because enforce_eq43 is false")
    return warnings


def make_plan(p: PlannerParameters) -> Plan:
    """Resolve the trajectory selector and overrides, check the plan, quantize it.

    Raises
    ------
    PlannerError
        With a message naming the value and the rule it breaks: a cruise speed or blend
        acceleration above v_max/a_max, a zone time that is not a multiple of T_s (t_b/2,
        t_f, dwell), t_f < 2*t_b, swing gains that break eq. (43), a rope length l <= 0.
    """
    if not 0 <= p.trajectory < len(TRAJECTORIES):
        raise PlannerError(f"trajectory = {p.trajectory} selects no row of Table 2 "
                           f"(0 = slow, 1 = fast)")
    row = TABLE_2[TRAJECTORIES[p.trajectory]]
    chosen = {name: (row[name] if getattr(p, name) == FROM_TRAJECTORY else float(getattr(p, name)))
              for name in ("t_b", "t_f", "l_low", "l_high")}
    t_b, t_f, l_low, l_high = chosen["t_b"], chosen["t_f"], chosen["l_low"], chosen["l_high"]
    T_s = float(p.T_s)
    _check_values(p, T_s, t_b, t_f, l_low, l_high)
    n_b, n_f, n_w = _zone_samples(p, T_s, t_b, t_f)
    t_b, t_f = n_b * T_s, n_f * T_s
    axes = {axis: _trolley_axis(p, axis, d0, d1, t_b, t_f) for axis, d0, d1 in (("x", p.x0, p.xf), ("y", p.y0, p.yf))}
    # the re-planning's step 4 falls back to the cruise speed; an axis that is not planned to
    # move gets the largest cruise speed a plan with this t_b may have
    v_fallback = min(p.v_max, p.a_max * t_b)
    # -- hoist and eq. (43) -------------------------------------------------------------------------
    dl = l_low - l_high
    a_lr = 4.0 * dl / (t_b * t_b)
    v_lr = 2.0 * abs(dl) / t_b
    warnings = _eq43_warnings(p, v_lr)
    return Plan(
        T_s=T_s, n_b=n_b, n_f=n_f, n_c=n_f - 2 * n_b, n_w=n_w, repetitions=int(p.repetitions),
        x0=float(p.x0), y0=float(p.y0), xf=float(p.xf), yf=float(p.yf),
        l_low=l_low, l_high=l_high, dl=dl,
        a_x=axes["x"][0], a_y=axes["y"][0],
        v_rx=axes["x"][1], v_ry=axes["y"][1], a_rx=axes["x"][2], a_ry=axes["y"][2],
        a_lr=a_lr, v_lr=v_lr,
        v_fx=axes["x"][1] if axes["x"][1] > 0.0 else v_fallback,
        v_fy=axes["y"][1] if axes["y"][1] > 0.0 else v_fallback,
        swing_control=bool(p.swing_control), k_x=float(p.k_theta_x), k_y=float(p.k_theta_y),
        v_max=float(p.v_max), a_max=float(p.a_max), warnings=tuple(warnings),
    )
