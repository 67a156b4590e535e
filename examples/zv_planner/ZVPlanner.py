"""ZVPlanner: trolley references shaped by a zero-vibration (ZV) input shaper, as a pythonfmu FMU.

A third-party planner written against the crane's published contract only.  It moves the
trolley in X and Y together from (x_start, y_start) to (x_goal, y_goal) and back,
``repetitions`` times, each move starting ``t_move + dwell`` after the previous one, and keeps
the rope at the constant length ``l_rope`` (no hoisting: a ZV shaper is tuned to one pendulum
frequency, and a constant rope keeps that frequency exact).

The unshaped move is a linear segment with parabolic blends (LSPB): acceleration for
``t_blend``, constant speed, deceleration for ``t_blend``, ``t_move`` in all.  The reference
is that profile convolved with the ZV shaper, two impulses::

    A1 = 1/(1 + K) at t = 0,   A2 = K/(1 + K) at t = T_d/2,
    K = exp(-zeta*pi/sqrt(1 - zeta^2)),   T_d = 2*pi/(omega*sqrt(1 - zeta^2)),   omega = sqrt(g/l_rope)

With the default ``zeta`` = 0 this is K = 1: half the move now, half of it half a swing
period later, so the swing each acceleration change excites is cancelled by the second half.
Each shaped move lasts ``t_move + T_d/2``, and the planner refuses a ``dwell`` shorter than
T_d/2 so that moves never overlap.  ``shaping`` = false outputs the unshaped LSPB, for
comparison.

Outputs (sample k, written by ``doStep(t_k, h)`` and held over the step; after initialization
they hold the sample of the start time): x_ref, v_x_ref, y_ref, v_y_ref, l_ref, v_l_ref
[m, m/s].  The DefaultExperiment stops at the end of the last dwell of the default plan,
2 * repetitions * (t_move + dwell) = 54 s.

Written for pythonfmu 0.7, which cannot declare units: every variable is in SI units.  A
Python exception escaping a callback would make pythonfmu 0.7 return fmi2Fatal and release
the instance, so every callback that computes anything catches its errors and logs them.
"""
import ctypes
import math

from pythonfmu import Boolean, DefaultExperiment, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real
from pythonfmu.enums import Fmi2Status


def _take_module_reference():
    """Work-around for a pythonfmu 0.7 bug: give back the reference its binary takes away.

    On every fmi2Instantiate, pythonfmu 0.7's findClass releases a reference to this module's
    globals that it never took (the dictionary of PyModule_GetDict is borrowed).  The
    dictionary's reference count then falls one short per instance, and it can be freed while the
    module and its functions still use it.  So every instance takes one reference that nothing
    ever releases: the dictionary lives as long as the process, as a module's does anyway.
    (A reference kept in a Python object would not do: that object releases it again when it
    is freed.)
    """
    try:
        ctypes.pythonapi.Py_IncRef(ctypes.py_object(globals()))
    except Exception:  # no exception may reach pythonfmu; without the fix, a few instances still work
        pass


#: default plan: the moves of the paper's fast trajectory (Table 2), no hoisting
DEFAULTS = {
    "x_start": 0.05, "x_goal": 0.50, "y_start": 0.05, "y_goal": 0.50,   # m
    "l_rope": 0.20,                                                     # m
    "t_blend": 2.0, "t_move": 5.0, "dwell": 4.0,                        # s
    "g": 9.81,                                                          # m/s^2
    "zeta": 0.0,                                                        # -
}
DEFAULT_REPETITIONS = 3
STEP_SIZE = 0.01
STOP_TIME = 2 * DEFAULT_REPETITIONS * (DEFAULTS["t_move"] + DEFAULTS["dwell"])


def lspb(tau, t_blend, t_move):
    """Normalized LSPB from 0 to 1 over [0, t_move]: (position, velocity [1/s]) at time tau."""
    if tau <= 0.0:
        return 0.0, 0.0
    if tau >= t_move:
        return 1.0, 0.0
    v = 1.0 / (t_move - t_blend)           # cruise speed
    a = v / t_blend                        # blend acceleration
    if tau < t_blend:
        return 0.5 * a * tau * tau, a * tau
    if tau <= t_move - t_blend:
        return 0.5 * a * t_blend * t_blend + v * (tau - t_blend), v
    rest = t_move - tau
    return 1.0 - 0.5 * a * rest * rest, a * rest


class ZVPlanner(Fmi2Slave):
    """Forward-and-return trolley moves with ZV input shaping, constant rope length."""

    author = "crane-cosim examples"
    description = ("ZV input-shaped planner for the 3D overhead crane (third-party example): "
                   "LSPB moves between start and goal, convolved with a two-impulse zero-vibration "
                   "shaper tuned to omega = sqrt(g/l_rope); constant rope length")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=STOP_TIME, step_size=STEP_SIZE)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        _take_module_reference()           # pythonfmu 0.7 work-around, see there
        # -- outputs ----------------------------------------------------------------------------
        for name, what in (("x_ref", "reference trolley position X [m]"),
                           ("v_x_ref", "reference trolley velocity X [m/s]"),
                           ("y_ref", "reference trolley position Y [m]"),
                           ("v_y_ref", "reference trolley velocity Y [m/s]"),
                           ("l_ref", "reference rope length [m]"),
                           ("v_l_ref", "reference rope length rate [m/s]")):
            setattr(self, name, 0.0)
            self.register_variable(Real(name, causality=Fmi2Causality.output,
                                        variability=Fmi2Variability.discrete,
                                        description=f"{what}, sample k, held over the step"))
        # -- parameters -------------------------------------------------------------------------
        texts = {
            "x_start": "trolley start X of the forward moves [m]",
            "x_goal": "trolley goal X of the forward moves [m]",
            "y_start": "trolley start Y of the forward moves [m]",
            "y_goal": "trolley goal Y of the forward moves [m]",
            "l_rope": "constant rope length, and the pendulum length the shaper is tuned to [m], > 0",
            "t_blend": "accelerating (and decelerating) time of the unshaped LSPB move [s], "
                       "0 < t_blend <= t_move/2",
            "t_move": "duration of the unshaped move [s], > 0",
            "dwell": "rest after every unshaped move [s]; the shaped move takes T_d/2 of it, "
                     "so it must be >= T_d/2",
            "g": "gravitational acceleration [m/s^2], > 0",
            "zeta": "damping ratio of the swing the shaper is designed for, 0 <= zeta < 1",
        }
        for name, start in DEFAULTS.items():
            setattr(self, name, start)
            self.register_variable(Real(name, causality=Fmi2Causality.parameter,
                                        variability=Fmi2Variability.fixed, description=texts[name]))
        self.repetitions = DEFAULT_REPETITIONS
        self.register_variable(Integer("repetitions", causality=Fmi2Causality.parameter,
                                       variability=Fmi2Variability.fixed,
                                       description="number of (forward, dwell, return, dwell) cycles, >= 1"))
        self.shaping = True
        self.register_variable(Boolean("shaping", causality=Fmi2Causality.parameter,
                                       variability=Fmi2Variability.fixed,
                                       description="ZV shaping on (true) or the plain LSPB moves (false)"))
        # -- internal state -------------------------------------------------------------------
        self._start_time = 0.0
        self._impulses = ((0.0, 1.0),)     # (delay [s], amplitude) of the shaper
        self._problem = None
        self._set_outputs(0.0)             # the start values of the outputs: the default start

    # -- FMI callbacks ------------------------------------------------------------------------------
    def setup_experiment(self, start_time, stop_time, tolerance):
        self._start_time = start_time if math.isfinite(start_time) else 0.0

    def exit_initialization_mode(self):
        try:
            self._problem = self._prepare()
            if self._problem:
                self.log(self._problem, Fmi2Status.error)
            else:
                self._set_outputs(self._start_time)
        except Exception as err:  # never let an exception reach pythonfmu
            self._problem = f"initialization failed: {type(err).__name__}: {err}"
            self.log(self._problem, Fmi2Status.error)

    def do_step(self, current_time, step_size):
        try:
            if self._problem:
                self.log(f"refusing to step: {self._problem}", Fmi2Status.error)
                return False
            if not (math.isfinite(current_time) and math.isfinite(step_size) and step_size > 0.0):
                self.log(f"doStep(t = {current_time!r}, h = {step_size!r}) refused: times must be finite "
                         "and the step size > 0", Fmi2Status.error)
                return False
            self._set_outputs(current_time)
            return True
        except Exception as err:  # never let an exception reach pythonfmu
            self._problem = f"t = {current_time:g} s: {type(err).__name__}: {err}"
            self.log(self._problem, Fmi2Status.error)
            return False

    # -- the plan -----------------------------------------------------------------------------------
    def _prepare(self):
        """Check the parameters and design the shaper; the reason for a refusal, or None."""
        for name in DEFAULTS:
            if not math.isfinite(getattr(self, name)):
                return f"{name} = {getattr(self, name)!r} must be a finite number"
        if not self.l_rope > 0.0:
            return f"l_rope = {self.l_rope!r} m must be > 0"
        if not self.g > 0.0:
            return f"g = {self.g!r} m/s^2 must be > 0"
        if not self.t_move > 0.0:
            return f"t_move = {self.t_move!r} s must be > 0"
        if not 0.0 < self.t_blend <= 0.5 * self.t_move:
            return f"t_blend = {self.t_blend!r} s must be in (0, t_move/2 = {0.5 * self.t_move!r} s]"
        if not 0.0 <= self.zeta < 1.0:
            return f"zeta = {self.zeta!r} must be in [0, 1)"
        if self.repetitions < 1:
            return f"repetitions = {self.repetitions!r} must be >= 1"
        if not self.shaping:
            self._impulses = ((0.0, 1.0),)
        else:
            root = math.sqrt(1.0 - self.zeta * self.zeta)
            omega = math.sqrt(self.g / self.l_rope)
            K = math.exp(-self.zeta * math.pi / root)
            half_period = math.pi / (omega * root)          # T_d / 2
            self._impulses = ((0.0, 1.0 / (1.0 + K)), (half_period, K / (1.0 + K)))
        delay = self._impulses[-1][0]
        if self.dwell < delay:
            return (f"dwell = {self.dwell!r} s is shorter than the shaper's delay T_d/2 = {delay:.4g} s: "
                    "the shaped moves would overlap")
        return None

    def _unshaped(self, t):
        """The unshaped plan at time t (from the start time): normalized (position, velocity).

        Position 0 is the start, 1 the goal; moves alternate forward and return.
        """
        period = self.t_move + self.dwell
        moves = 2 * self.repetitions
        n = min(moves - 1, max(0, int(math.floor(t / period)))) if period > 0.0 else 0
        s, v = lspb(t - n * period, self.t_blend, self.t_move)
        if n % 2 == 0:                       # forward move n: from the start (0) to the goal (1)
            return s, v
        return 1.0 - s, -v                   # return move: from the goal back to the start

    def _set_outputs(self, t):
        s = v = 0.0
        for delay, amplitude in self._impulses:
            si, vi = self._unshaped(t - self._start_time - delay)
            s += amplitude * si
            v += amplitude * vi
        dx, dy = self.x_goal - self.x_start, self.y_goal - self.y_start
        self.x_ref = self.x_start + dx * s
        self.v_x_ref = dx * v
        self.y_ref = self.y_start + dy * s
        self.v_y_ref = dy * v
        self.l_ref = self.l_rope
        self.v_l_ref = 0.0
