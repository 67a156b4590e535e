r"""Input-shaping planner: the paper's moves, shaped, over the paper's experiment (pure core).

The plan
--------
:func:`make_shaped_plan` resolves and checks the paper's plan with ``planner_fmu.profile.make_plan``
(trajectory selector, overrides, zone times on samples, cruise speed and blend acceleration
against the rig's limits: the refusals are the paper planner's own), samples the paper
planner's hoist profile for one transition with ``planner_fmu.model.Planner`` (swing control
off), designs the shaper and samples one shaped move (``profile``).  Every move of the
experiment is that move, from the start to the goal (forward, odd transitions) or back
(return, even): the hoist profile is the same in both, so is the scheduled shaper.

The experiment
--------------
From the start time: forward move, dwell, return move, dwell, ``repetitions`` times, as the
paper's (section 6.2).  Shaping lengthens every move from :math:`t_f` to ``move_duration``
(:math:`n` samples, ``profile``): the dwell that follows starts when the shaped move is at rest
and lasts ``dwell``, so every later move starts later and the experiment ends at
:math:`t_{end} = t_0 + 2\,\mathrm{repetitions}\,(n + n_w) T_s`.

Timing convention (as ``planner_fmu.model``)
-------------------------------------------
``doStep(t_k, h)`` with :math:`h = m T_s` sets the outputs to sample k + m - 1, the last of
the step (sample k at :math:`h = T_s`), and advances to sample k + m.  Any other step size
is sample and hold (``cranefmi.sampling.SampleClock``): the samples whose grid points fall in
:math:`(t, t + h]` run, and a step with none holds the outputs.  After initialization the
outputs hold sample 0.  ``finished`` is true after the doStep that reaches :math:`t_{end}`.
:math:`h \le 0` and a :math:`t` other than the end of the previous step are refused.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

from cranefmi.sampling import SampleClock, samples_in
from cranefmi.variables import TableParameters
from planner_fmu.model import Planner
from planner_fmu.profile import ExperimentParameters, Plan, PlannerError, PlannerParameters, make_plan
from planner_fmu.variables import STEP_OUTPUTS as PLANNER_OUTPUTS

from .profile import Phase, ShapedMove, fit_problem, shape_move
from .shaper import SHAPER_NAMES, Shaper, by_code
from .variables import FREQUENCY_MODES, L_DESIGN_MEAN, MODE_FIXED, VARIABLES, ZONE_REST

__all__ = ["ShaperError", "ShaperParameters", "ShapedPlan", "ShaperPlanner", "make_shaped_plan"]


class ShaperError(PlannerError):
    """The shaping planner refuses a parameter set, a step or a time; the message says why.

    A subclass of the paper planner's error (a ``cranefmi.errors.ModelError``, which the slave
    turns into fmi2Error): a plan that the paper's planner refuses (raised by
    ``planner_fmu.profile.make_plan``) is refused here with the same message.
    """


@dataclass
class ShaperParameters(ExperimentParameters, TableParameters):
    """Everything the shaping planner is configured with; defaults from ``variables.py``.

    The paper's experiment (:class:`planner_fmu.profile.ExperimentParameters`), then the shaper.
    """

    shaper: int
    frequency_mode: int
    l_design: float
    g: float

    TABLE = VARIABLES
    KIND = "shaper planner"

    def planner_parameters(self) -> PlannerParameters:
        """The paper planner's parameters of the same moves (swing control off)."""
        moves = {f.name: getattr(self, f.name) for f in fields(ExperimentParameters)}
        return PlannerParameters.paper(**moves, swing_control=False)


@dataclass(frozen=True)
class ShapedPlan:
    """The validated, sampled plan of an experiment.

    Attributes
    ----------
    plan : planner_fmu.profile.Plan
        The paper's plan of the same moves.
    shaper : Shaper
    mode : int
        ``frequency_mode``.
    l_design : float
        Design length of a fixed shaper [m] (0 when scheduled).
    move : ShapedMove
        One shaped move, normalized.
    hoist : tuple of (l, v_l, a_l)
        The paper planner's hoist reference for samples 0 .. n_f of a transition (n_f: at rest).
    a_plan : tuple of float
        The paper's unshaped, normalized LSPB acceleration per sample of a transition
        (+-a_r/|d_f| in its blends) [1/s^2].
    shaper_duration : float
        What shaping adds to a move [s] (``variables``).
    n_w, n_cycle, n_total : int
        Samples of the dwell, of a move with its dwell, and of the experiment.
    """

    plan: Plan
    shaper: Shaper
    mode: int
    l_design: float
    move: ShapedMove
    hoist: tuple
    a_plan: tuple
    shaper_duration: float
    n_w: int
    n_cycle: int
    n_total: int

    @property
    def T_s(self) -> float:
        return self.plan.T_s

    @property
    def move_duration(self) -> float:
        return self.move.n * self.plan.T_s

    def outputs(self) -> tuple:
        """Values of ``variables.PLAN_OUTPUTS``."""
        return (self.shaper_duration, self.move_duration, self.l_design)


def _hoist_profile(p: ShaperParameters, plan: Plan) -> tuple:
    """(l_ref, v_l_ref, a_l_cmd) of samples 0 .. n_f of one transition, from the paper's planner."""
    planner = Planner(p.planner_parameters())
    i_l, i_v, i_a = (PLANNER_OUTPUTS.index(n) for n in ("l_ref", "v_l_ref", "a_l_cmd"))
    rows = []
    for _ in range(plan.n_f + 1):
        out = planner.step(1, 0.0, 0.0, 0.0, 0.0)
        rows.append((out[i_l], out[i_v], out[i_a]))
    return tuple(rows)


def make_shaped_plan(p: ShaperParameters) -> ShapedPlan:
    """Check the parameters, design the shaper and sample one shaped move.

    Raises
    ------
    ShaperError
        With a message naming the parameter and why: an unknown ``shaper`` or
        ``frequency_mode``, ``l_design < 0`` (0 is the default: the mean of l_low and l_high),
        a shaper that does not fit the move; and every refusal of the paper planner's
        ``make_plan`` (zone times, limits, rope lengths, ...).
    """
    if p.shaper not in SHAPER_NAMES:
        raise ShaperError(f"shaper = {p.shaper} selects no shaper: 0 = ZV, 1 = ZVD, 2 = EI")
    if p.frequency_mode not in FREQUENCY_MODES:
        raise ShaperError(f"frequency_mode = {p.frequency_mode} selects no mode: 0 = fixed (at l_design), "
                          "1 = scheduled (on the reference rope length)")
    if not (math.isfinite(p.l_design) and p.l_design >= 0.0):
        raise ShaperError(f"l_design = {p.l_design!r} m: the pendulum length of the shaper's design must be a "
                          f"finite length > 0 (or 0, the default: the mean of l_low and l_high)")
    if not (math.isfinite(p.g) and p.g > 0.0):
        raise ShaperError(f"g = {p.g!r} m/s^2 must be a finite number > 0")
    try:
        plan = make_plan(p.planner_parameters())
    except PlannerError as err:
        raise ShaperError(str(err)) from None
    shaper = by_code(p.shaper)
    T_s, t_b, t_f = plan.T_s, plan.t_b, plan.t_f
    hoist = _hoist_profile(p, plan)
    mode = int(p.frequency_mode)
    if mode == MODE_FIXED:
        l_design = 0.5 * (plan.l_low + plan.l_high) if p.l_design == L_DESIGN_MEAN else float(p.l_design)
        phase = Phase.fixed(math.sqrt(p.g / l_design))
        what = f"designed at l_design = {l_design:g} m (T_d = {2.0 * math.pi * math.sqrt(l_design / p.g):.4g} s)"
    else:
        l_design = 0.0
        # the rope length at t = j*T_s of the move is the one output at its sample j (``profile``)
        ropes = [h[0] for h in hoist]
        tail = int(math.ceil(shaper.last_phase * math.sqrt(max(ropes) / p.g) / T_s)) + 3
        lengths = ropes + [ropes[-1]] * tail
        phase = Phase.scheduled(lengths, T_s, p.g)
        what = "scheduled on the reference rope length"
    problem = fit_problem(shaper, phase, t_b, t_f)
    if problem is not None:
        raise ShaperError(f"shaper = {p.shaper} ({shaper.name}) {what} does not fit the move: {problem}; "
                          f"choose a shaper with fewer impulses or a shorter l_design, or lengthen t_f")
    move = shape_move(shaper, phase, t_b, t_f, T_s)
    # the paper's unshaped acceleration per sample of a transition, normalized: a_r/|d_f|
    a_r = 1.0 / ((t_f - t_b) * t_b)
    a_plan = tuple(a_r if k < plan.n_b else (-a_r if k >= plan.n_f - plan.n_b else 0.0) for k in range(plan.n_f))
    n_w = plan.n_w
    n_cycle = move.n + n_w
    return ShapedPlan(plan=plan, shaper=shaper, mode=mode, l_design=l_design, move=move, hoist=hoist,
                      a_plan=a_plan, shaper_duration=move.t_end - t_f, n_w=n_w, n_cycle=n_cycle,
                      n_total=2 * plan.repetitions * n_cycle)


class ShaperPlanner:
    """The shaping planner of one experiment: a table of samples looked up per step.

    Parameters
    ----------
    params : ShaperParameters
    t0 : float
        Start time of the experiment [s].

    Raises
    ------
    ShaperError
        When the plan fails a start-up check (:func:`make_shaped_plan`).
    """

    def __init__(self, params: ShaperParameters, t0: float = 0.0):
        self.shaped = make_shaped_plan(params)
        self.plan = self.shaped.plan
        self.t0 = float(t0)
        self.T_s = self.plan.T_s
        self.k = 0
        self.warnings = ()
        self.clock = SampleClock(self.T_s, self.t0, ShaperError, "the planner", strict=True)
        #: the outputs a step with no sample in it holds
        self._held = self.initial_outputs()

    @property
    def t_end(self) -> float:
        return self.t0 + self.shaped.n_total * self.T_s

    @property
    def done(self) -> bool:
        return self.k >= self.shaped.n_total

    def sample(self, k: int) -> tuple:
        """``variables.STEP_OUTPUTS`` of sample k without ``t_end`` and ``finished``."""
        s, plan = self.shaped, self.plan
        move = s.move
        if k >= s.n_total:
            # after the last return: at rest on the start, in the last transition's dwell
            return (plan.x0, 0.0, plan.y0, 0.0, s.hoist[-1][0], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                    ZONE_REST, 2 * plan.repetitions)
        m, r = divmod(k, s.n_cycle)
        forward = m % 2 == 0
        x_a, x_b = (plan.x0, plan.xf) if forward else (plan.xf, plan.x0)
        y_a, y_b = (plan.y0, plan.yf) if forward else (plan.yf, plan.y0)
        dx, dy = x_b - x_a, y_b - y_a
        if r < len(s.hoist):
            l, vl, al = s.hoist[r]
        else:
            l, vl, al = s.hoist[-1][0], 0.0, 0.0
        a_ref = s.a_plan[r] if r < len(s.a_plan) else 0.0
        if r < move.n:
            P, V, A = move.P[r], move.V[r], move.A[r]
            return (x_a + dx * P, dx * V, y_a + dy * P, dy * V, l, vl, dx * A, dy * A, al,
                    dx * a_ref, dy * a_ref, move.zones[r], m + 1)
        return (x_b, 0.0, y_b, 0.0, l, vl, 0.0, 0.0, al, 0.0, 0.0, ZONE_REST, m + 1)

    def samples_in(self, h: float) -> int:
        """Number of samples n of a step h = n*T_s, or ShaperError."""
        return samples_in(h, self.T_s, ShaperError, "the planner (a discrete-time system)")

    def check_time(self, t: float) -> None:
        """ShaperError unless t is the current communication point: t0 + k*T_s after steps of
        whole samples, else the end of the last step (``SampleClock.check_point``)."""
        self.clock.check_point(t)

    def step(self, n: int) -> tuple:
        """Outputs of sample k + n - 1, the last of n (``variables.STEP_OUTPUTS``); advance to k + n."""
        self.clock.run(n)
        return self._run(n)

    def step_at(self, t: float, h: float) -> tuple:
        """``doStep(t, h)``, any h > 0: :meth:`check_time`, then the samples whose grid points fall
        in (t, t + h] (the last one's outputs); none: the outputs hold."""
        n = self.clock.advance(t, h)        # (a strict clock: it refuses a gap, a repeat, a rollback)
        return self._run(n) if n else self._held

    def _run(self, n: int) -> tuple:
        out = self.sample(self.k + n - 1)
        self.k += n
        self._held = out = out + (self.t_end, self.done)
        return out

    def initial_outputs(self) -> tuple:
        """``variables.STEP_OUTPUTS`` of sample 0 before any step."""
        return self.sample(0) + (self.t_end, self.done)
