r"""Motion planner, reference generator and load swing control of Khatamianfar & Savkin (2019), pure core.

Reference model (eqs. 24-25)
----------------------------
Per axis :math:`i \in \{x, y, l\}` the reference :math:`[d_{ref}, v_{ref}]` integrates the
commanded acceleration :math:`u_c`:

.. math::  d_{ref}(k+1) = d_{ref}(k) + T_s\,v_{ref}(k),\qquad
           v_{ref}(k+1) = v_{ref}(k) + T_s\,u_{c,i}(k)

with :math:`u_{c,x} = a_{x,ref} + a_{x,corr}`, :math:`u_{c,y} = a_{y,ref} + a_{y,corr}` in
the accelerating and constant zones, the re-planned :math:`a_{xc}, a_{yc}` in the
decelerating zone (``replan``), and :math:`u_{c,l}` the hoist's triangular profile
(``profile``), its descent re-planned over :math:`t_b'`.

Load swing control (eqs. 31-43)
-------------------------------
.. math::  \begin{bmatrix}a_{x,corr}\\ a_{y,corr}\end{bmatrix} = K_\theta H_\theta^{-1}\dot\theta,
           \quad H_\theta^{-1} = \frac{1}{C_x C_y^2}\begin{bmatrix}C_y & 0\\ S_x S_y & C_x C_y\end{bmatrix}

i.e. :math:`a_{x,corr} = k_{\theta x}\dot\theta_x/(C_x C_y)`,
:math:`a_{y,corr} = k_{\theta y}(S_x S_y \dot\theta_x + C_x C_y \dot\theta_y)/(C_x C_y^2)`
-- the exact inverse, not its small-angle form -- evaluated with the controller's swing
estimates :math:`\hat\theta, \hat{\dot\theta}` at :math:`t_k`, in the accelerating and
constant-velocity zones only (:math:`K_\theta = 0` in the decelerating zone and at rest).

Experiment
----------
From the start time (the load at rest at :math:`(x_0, y_0, l_{low})`): forward transition,
dwell, return transition, dwell, ``repetitions`` times.  The planner is a state machine over
the zones with integer sample counters; a re-planned decelerating zone of :math:`n_b'`
samples instead of :math:`n_b` shifts every later event by :math:`t_b' - t_b` simply by
lasting longer.  When the plan brings an axis to rest (the hoist at the end of a lift,
every axis at the end of a transition) its velocity is set to exactly 0: the float residual
is a few ulp, but the controller selects its friction term by the sign of
:math:`v_{ref}` (with :math:`f_{cf} = 0` at :math:`v_{ref} = 0`), so "at rest" must be
exactly 0.  Positions are never reset; the largest residual removed is kept in
:attr:`Planner.rest_residual` for the tests.

Timing convention (which sample the outputs hold)
-------------------------------------------------
The planner's state before ``doStep(t_k, h)`` is sample k: :math:`s_{ref}(k)` and the zone
counters.  ``doStep(t_k, h)`` with :math:`h = n T_s`

1. samples the inputs :math:`\hat\theta(k), \hat{\dot\theta}(k)` (the controller's
   predictions for :math:`t_k`, output by its ``doStep(t_{k-1})``),
2. computes :math:`u_c(k)` (running the re-planning first if k starts a decelerating zone,
   which resets :math:`v_{ref}(k)` to :math:`v_c`),
3. advances the state to sample k + 1, and so on for the n samples (the inputs held),
4. sets the outputs to **the last sample, k + n - 1**: :math:`s_{ref}`, :math:`u_c`, zone, ...

Any other step size is sample and hold (``cranefmi.sampling.SampleClock``): ``doStep(t, h)``
runs the samples whose grid points :math:`t_0 + j T_s` fall in :math:`(t, t + h]`, the
inputs held from :math:`t`, and outputs the last one; a step with no grid point in it holds
the outputs.  ``doStep`` refuses (fmi2Error) :math:`h \le 0` and a :math:`t` other than the
end of the previous step (a gap, a repeat or a rollback: the planner cannot restore an
earlier state), within a relative tolerance of 1e-9.

So after ``doStep(t_k, h)`` the outputs hold sample k, valid over :math:`[t_k, t_k + h)`;
a Gauss-Seidel master (planner, then controller, then plant at every :math:`t_k`) hands the
controller :math:`s_{ref}(k), u_c(k)` for its own ``doStep(t_k)``, the paper's loop with no
delay.  After initialization, before any ``doStep``, the outputs already hold sample 0
(computed with the input values at exitInitializationMode); ``doStep(t_0)`` recomputes
sample 0 with the inputs at :math:`t_0`.  A Jacobi master reads sample k only at
:math:`t_{k+1}`: one step of delay.  The exceptions to
"sample k" are ``finished`` and ``t_end``, which describe the step: ``finished`` is true after
the ``doStep`` with :math:`t_k + h \ge t_{end}`, so a master that stops when it reads it has
simulated exactly up to :math:`t_{end}`.

Everything per sample is plain float arithmetic (no numpy).
"""
from __future__ import annotations

import math
from typing import Optional, Sequence

from cranefmi.sampling import MAX_SAMPLES_PER_STEP, SampleClock, samples_in

from .profile import Plan, PlannerError, PlannerParameters, make_plan
from .replan import Replan, replan_deceleration
from .variables import BRANCH_NOT_YET, ZONE_ACCELERATING, ZONE_CONSTANT, ZONE_DECELERATING, ZONE_REST

# MAX_SAMPLES_PER_STEP (from cranefmi.sampling) is re-exported for existing imports
__all__ = ["Planner", "PlannerError", "PlannerParameters", "Plan", "make_plan", "swing_correction",
           "MAX_SAMPLES_PER_STEP"]

_sin, _cos = math.sin, math.cos

#: ``length`` of the final rest phase: never reached by the counter
_FOREVER = -1


def swing_correction(k_x: float, k_y: float, theta_x: float, omega_x: float,
                     theta_y: float, omega_y: float) -> tuple[float, float]:
    r"""Load swing control correction :math:`K_\theta H_\theta^{-1}\dot\theta` [m/s^2].

    Parameters
    ----------
    k_x, k_y : float
        Gains :math:`k_{\theta x}, k_{\theta y}` [m/(s.rad)].
    theta_x, theta_y : float
        Swing angles [rad], :math:`|\theta| < \pi/2`.
    omega_x, omega_y : float
        Swing rates [rad/s].

    Returns
    -------
    (a_x_corr, a_y_corr) : tuple of float
        :math:`k_{\theta x}\dot\theta_x/(C_x C_y)` and
        :math:`k_{\theta y}(S_x S_y\dot\theta_x + C_x C_y\dot\theta_y)/(C_x C_y^2)`.
    """
    cx, cy = _cos(theta_x), _cos(theta_y)
    cxcy = cx * cy
    return (k_x * omega_x / cxcy,
            k_y * (_sin(theta_x) * _sin(theta_y) * omega_x + cxcy * omega_y) / (cxcy * cy))


class Planner:
    """The planner of one experiment: reference model, zones, swing control, re-planning.

    Parameters
    ----------
    params : PlannerParameters
    t0 : float
        Start time of the experiment [s] (the FMU's start time).

    Raises
    ------
    PlannerError
        When the plan fails a start-up check (``profile.make_plan``).

    Notes
    -----
    Use :meth:`step` (what the FMU calls), or :meth:`sample` and :meth:`advance` for one
    sample at a time.  The state is sample :attr:`k`.
    """

    # slots: a sample reads and writes a dozen of these (and calls methods), each lookup the
    # cheaper for it
    __slots__ = ("plan", "warnings", "t0", "T_s", "k", "x", "vx", "y", "vy", "l", "vl", "transition", "k_end",
                 "done", "branch", "replan_count", "t_b_replan", "rest_residual", "replans", "_uc", "_h", "_n",
                 "goal_x", "goal_y", "a_x", "a_y", "zone", "count", "length", "half", "replanned", "a_xc",
                 "a_yc", "a_ld", "clock", "_held")

    def __init__(self, params: PlannerParameters, t0: float = 0.0):
        plan = make_plan(params)
        self.plan = plan
        self.warnings = plan.warnings
        self.t0 = float(t0)
        self.T_s = plan.T_s
        self.k = 0
        # reference model state: the load at rest at (x0, y0, l_low)
        self.x, self.vx = plan.x0, 0.0
        self.y, self.vy = plan.y0, 0.0
        self.l, self.vl = plan.l_low, 0.0
        # experiment bookkeeping
        self.transition = 0
        self.k_end = plan.n_total
        self.done = False
        self.branch = BRANCH_NOT_YET
        self.replan_count = 0
        self.t_b_replan = plan.t_b
        self.rest_residual = 0.0
        self.replans: list[tuple[int, Replan]] = []   # (k, Replan) of every re-planning, for logging and tests
        self._uc = (0.0, 0.0, 0.0)
        #: the last step size accepted, and its sample count
        self._h: Optional[float] = None
        self._n = 0
        self.clock = SampleClock(self.T_s, self.t0, PlannerError, "the planner", strict=True)
        self._start_transition()
        #: the outputs a step with no sample in it holds
        self._held = self.initial_outputs()

    # -- experiment state machine ------------------------------------------------------------
    def _start_transition(self):
        """Enter the accelerating zone of the next transition (odd: forward, even: return)."""
        plan = self.plan
        self.transition += 1
        forward = self.transition % 2 == 1
        self.goal_x = plan.xf if forward else plan.x0
        self.goal_y = plan.yf if forward else plan.y0
        self.a_x = plan.a_x if forward else -plan.a_x
        self.a_y = plan.a_y if forward else -plan.a_y
        self.zone, self.count, self.length = ZONE_ACCELERATING, 0, plan.n_b
        self.half = plan.n_b // 2
        self.replanned = False
        self.a_xc = self.a_yc = 0.0
        self.a_ld = plan.a_lr

    def _rest(self, velocity: float) -> float:
        """Exactly 0 in place of a velocity the plan brings to rest; remember the residual."""
        residual = abs(velocity)
        if residual > self.rest_residual:
            self.rest_residual = residual
        return 0.0

    def _next_phase(self):
        """The counter reached the end of the current zone: enter the next one."""
        plan = self.plan
        zone = self.zone
        self.count = 0
        if zone == ZONE_ACCELERATING:
            self.vl = self._rest(self.vl)      # the hoist has reached l_high
            if plan.n_c > 0:
                self.zone, self.length = ZONE_CONSTANT, plan.n_c
            else:
                self.zone, self.length = ZONE_DECELERATING, plan.n_b
        elif zone == ZONE_CONSTANT:
            self.zone, self.length = ZONE_DECELERATING, plan.n_b   # re-planned at its first sample
        elif zone == ZONE_DECELERATING:
            self.vx, self.vy, self.vl = self._rest(self.vx), self._rest(self.vy), self._rest(self.vl)
            if plan.n_w > 0:
                self.zone, self.length = ZONE_REST, plan.n_w
            else:
                self._after_dwell()
        else:
            self._after_dwell()

    def _after_dwell(self):
        if self.transition < 2 * self.plan.repetitions:
            self._start_transition()
        else:
            self.zone, self.length, self.done = ZONE_REST, _FOREVER, True

    def _replan(self):
        """Steps 1-3 / Fig. 6 at the first sample of the decelerating zone (``replan``)."""
        plan = self.plan
        r = replan_deceleration(self.goal_x - self.x, self.goal_y - self.y, plan.n_b, plan.T_s,
                                plan.v_max, plan.a_max, plan.v_fx, plan.v_fy)
        # Step 3: restart the reference model from the drifted position with v_c
        self.vx, self.vy = r.v_xc, r.v_yc
        self.a_xc, self.a_yc = r.a_xc, r.a_yc
        self.length, self.half = r.n, r.n // 2
        t = r.n * plan.T_s
        # the hoist descent over t_b' (same triangular profile, a_l' = 4*dl/t_b'^2)
        self.a_ld = 4.0 * plan.dl / (t * t)
        if r.n != plan.n_b:
            self.replan_count += 1
            self.k_end += r.n - plan.n_b   # every later event shifts by t_b' - t_b
        self.branch = r.branch
        self.t_b_replan = t
        self.replanned = True
        self.replans.append((self.k, r))

    # -- one sample ---------------------------------------------------------------------------------
    def sample(self, theta_x: float, omega_x: float, theta_y: float, omega_y: float) -> tuple:
        """Compute sample k from the swing estimates at t_k; idempotent until :meth:`advance`.

        Returns
        -------
        tuple
            ``variables.STEP_OUTPUTS`` of sample k without the last two (``t_end``,
            ``finished``, which describe the step).
        """
        zone = self.zone
        if zone == ZONE_ACCELERATING or zone == ZONE_CONSTANT:
            if zone == ZONE_ACCELERATING:
                ax, ay = self.a_x, self.a_y
                al = -self.plan.a_lr if self.count < self.half else self.plan.a_lr
            else:
                ax = ay = al = 0.0
            plan = self.plan
            if plan.swing_control:
                # K_theta H_theta^-1 theta_dot, inlined (see swing_correction)
                cx, cy = _cos(theta_x), _cos(theta_y)
                cxcy = cx * cy
                cor_x = plan.k_x * omega_x / cxcy
                cor_y = plan.k_y * (_sin(theta_x) * _sin(theta_y) * omega_x + cxcy * omega_y) / (cxcy * cy)
            else:
                cor_x = cor_y = 0.0
            ucx, ucy = ax + cor_x, ay + cor_y
        elif zone == ZONE_DECELERATING:
            if not self.replanned:
                self._replan()
            # the planned profile for comparison: -a_r over the planned t_b, then at rest
            if self.count < self.plan.n_b:
                ax, ay = -self.a_x, -self.a_y
            else:
                ax = ay = 0.0
            ucx, ucy = self.a_xc, self.a_yc
            cor_x = cor_y = 0.0
            al = self.a_ld if self.count < self.half else -self.a_ld
        else:
            ax = ay = al = ucx = ucy = cor_x = cor_y = 0.0
        self._uc = (ucx, ucy, al)
        return (self.x, self.vx, self.y, self.vy, self.l, self.vl, ucx, ucy, al, ax, ay, cor_x, cor_y,
                self.t_b_replan, zone, self.transition, self.branch, self.replan_count)

    def advance(self) -> None:
        """Advance the reference model (24)-(25) and the zone counter from sample k to k + 1."""
        T_s = self.T_s
        ucx, ucy, ucl = self._uc
        # positions first: d(k+1) uses v(k)
        self.x += T_s * self.vx
        self.y += T_s * self.vy
        self.l += T_s * self.vl
        self.vx += T_s * ucx
        self.vy += T_s * ucy
        self.vl += T_s * ucl
        self.k += 1
        self.count += 1
        if self.count == self.length:
            self._next_phase()

    # -- one communication step ------------------------------------------------------------------------
    def samples_in(self, h: float) -> int:
        """Number of samples n of a step h = n*T_s, or PlannerError (``cranefmi.sampling.samples_in``)."""
        if h != self._h:      # the same h as the last step has the same count (NaN equals nothing)
            self._n = samples_in(h, self.T_s, PlannerError, "the planner")
            self._h = h
        return self._n

    def check_time(self, t: float) -> None:
        """PlannerError unless t is the current communication point: t0 + k*T_s after steps of
        whole samples, else the end of the last step (``SampleClock.check_point``)."""
        self.clock.check_point(t)

    def step_at(self, t: float, h: float, inputs: Sequence[float]) -> tuple:
        """``doStep(t, h)`` for any h > 0: :meth:`check_time` (t), then the samples whose grid points
        fall in (t, t + h] (``SampleClock.advance``) as :meth:`step` runs them; none: the outputs hold.

        ``inputs`` are ``theta_x, omega_x, theta_y, omega_y``.  The same calls, with the checks'
        fast paths and the last sample's :meth:`advance` written out on the outputs it just
        computed (they hold the state of sample k and u_c(k)).
        """
        n = self.clock.advance(t, h)        # (a strict clock: it refuses a gap, a repeat, a rollback)
        if n == 0:
            return self._held
        theta_x, omega_x, theta_y, omega_y = inputs
        if n > 1:
            for _ in range(n - 1):
                self.sample(theta_x, omega_x, theta_y, omega_y)
                self.advance()
        out = self.sample(theta_x, omega_x, theta_y, omega_y)
        # advance(): the reference model (24)-(25), positions first (d(k+1) uses v(k)), and the counter
        T_s = self.T_s
        x, vx, y, vy, l, vl, ucx, ucy, ucl = out[:9]
        self.x = x + T_s * vx
        self.y = y + T_s * vy
        self.l = l + T_s * vl
        self.vx = vx + T_s * ucx
        self.vy = vy + T_s * ucy
        self.vl = vl + T_s * ucl
        self.k += 1
        self.count += 1
        if self.count == self.length:
            self._next_phase()
        self._held = out = out + (self.t0 + self.k_end * T_s, self.done)      # t_end and done after the step
        return out

    def step(self, n: int, theta_x: float, omega_x: float, theta_y: float, omega_y: float) -> tuple:
        """n samples with the inputs held; the outputs of the last (``variables.STEP_OUTPUTS``).

        Parameters
        ----------
        n : int
            Samples in the step (h = n*T_s), >= 1; the inputs are held over them.
        theta_x, omega_x, theta_y, omega_y : float
            Swing estimates at t_k [rad, rad/s].

        Returns
        -------
        tuple
            Sample k + n - 1, then ``t_end`` and ``finished`` after the step; the state is then
            sample k + n.
        """
        for _ in range(n):
            out = self.sample(theta_x, omega_x, theta_y, omega_y)
            self.advance()
        self.clock.run(n)
        self._held = out = out + (self.t0 + self.k_end * self.T_s, self.done)      # t_end and done after the step
        return out

    def initial_outputs(self, theta_x: float = 0.0, omega_x: float = 0.0, theta_y: float = 0.0,
                        omega_y: float = 0.0) -> tuple:
        """``variables.STEP_OUTPUTS`` of sample 0 before any step (what a master reads after init)."""
        self._held = out = self.sample(theta_x, omega_x, theta_y, omega_y) + (self.t_end, self.done)
        return out

    @property
    def t_end(self) -> float:
        """End of the experiment [s], after the last dwell, with every extension so far."""
        return self.t0 + self.k_end * self.T_s

    @property
    def t(self) -> float:
        """Time of the current sample k [s]."""
        return self.t0 + self.k * self.T_s
