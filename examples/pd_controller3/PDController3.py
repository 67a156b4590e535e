"""PDController3: a PD position controller for the 3D overhead crane, as a pythonfmu3 FMU (FMI 3.0).

A third-party controller written against the crane's published contract only, with pythonfmu3:
it reads the plant's encoder positions and the planner's references, and drives the three
motors.  It has no swing observer (no swing estimates) and takes no commanded accelerations.

Per axis i in {x, y, l}, at every communication point t_k::

    v_est(k) = v_est(k-1) + a * ((d_meas(k) - d_meas(k-1)) / h - v_est(k-1)),  a = h / (tau_v + h)
    u_i(k)   = clip(kp_i * (d_ref(k) - d_meas(k)) + kd_i * (v_ref(k) - v_est(k)) + u_hold_i, +-u_max)

with u_hold_x = u_hold_y = 0.  The voltage of sample k is held over the step [t_k, t_k + h].

No units are declared: every variable is in SI units (m, m/s, V, V/m, V.s/m, s), as the
contract states.  An exception escaping a pythonfmu3 callback makes its binary answer fmi3Fatal,
so every callback that computes anything catches its errors, logs them and fails the step
(do_step returns False, which the binary reports as fmi3Discard).
"""
import math

from pythonfmu3 import Float64, Fmi3Causality, Fmi3Slave, Fmi3Variability
from pythonfmu3.enums import Fmi3Initial, Fmi3Status

AXES = ("x", "y", "l")

#: default gains per axis: (kp [V/m], kd [V.s/m])
DEFAULT_GAINS = {"x": (2000.0, 40.0), "y": (2000.0, 40.0), "l": (3000.0, 0.0)}


class PDController3(Fmi3Slave):
    """PD position control of trolley X, trolley Y and hoist, clipped to +-u_max."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.author = "crane-cosim examples"
        self.description = ("PD position controller for the 3D overhead crane (third-party FMI 3.0 example): "
                            "u = kp*(d_ref - d_meas) + kd*(v_ref - v_est) + hold, clipped to +-u_max; "
                            "no swing estimates, no commanded accelerations")
        # FMI 3.0 wants one independent variable
        self.time = 0.0
        self.register_variable(Float64("time", causality=Fmi3Causality.independent,
                                       variability=Fmi3Variability.continuous,
                                       description="simulation time [s]"))
        # -- inputs: measurements and references (m, m/s) -------------------------------------
        for axis in AXES:
            self._add(f"{axis}_meas", 0.0, Fmi3Causality.input, Fmi3Variability.continuous,
                      f"measured position of axis {axis} at t_k [m]")
        for axis in AXES:
            self._add(f"{axis}_ref", 0.0, Fmi3Causality.input, Fmi3Variability.continuous,
                      f"reference position of axis {axis}, sample k [m]")
            self._add(f"v_{axis}_ref", 0.0, Fmi3Causality.input, Fmi3Variability.continuous,
                      f"reference velocity of axis {axis}, sample k [m/s]")
        # -- outputs: armature voltages [V], 0 V until the first step -------------------------
        for axis in AXES:
            self._add(f"u_{axis}", 0.0, Fmi3Causality.output, Fmi3Variability.discrete,
                      f"armature voltage of the {axis} drive, held over the step [V]", Fmi3Initial.exact)
        # -- parameters --------------------------------------------------------------------------
        for axis in AXES:
            kp, kd = DEFAULT_GAINS[axis]
            self._add(f"kp_{axis}", kp, Fmi3Causality.parameter, Fmi3Variability.fixed,
                      f"proportional gain of axis {axis} [V/m], >= 0")
            self._add(f"kd_{axis}", kd, Fmi3Causality.parameter, Fmi3Variability.fixed,
                      f"derivative gain of axis {axis} on the velocity error [V.s/m], >= 0")
        self._add("u_hold_l", 0.0, Fmi3Causality.parameter, Fmi3Variability.fixed,
                  "constant hoist voltage for the load's weight [V]")
        self._add("u_max", 24.0, Fmi3Causality.parameter, Fmi3Variability.fixed,
                  "drive limit: every voltage is clipped to +-u_max [V], > 0")
        self._add("tau_v", 0.02, Fmi3Causality.parameter, Fmi3Variability.fixed,
                  "time constant of the low-pass filter on the differenced positions [s], >= 0")
        self._previous = None
        self._velocity = [0.0, 0.0, 0.0]
        self._problem = None

    def _add(self, name, start, causality, variability, description, initial=None):
        setattr(self, name, start)
        self.register_variable(Float64(name, start=start, causality=causality, variability=variability,
                                       initial=initial, description=description))

    # -- FMI callbacks ------------------------------------------------------------------------------
    def exit_initialization_mode(self):
        try:
            self._problem = self._check_parameters()
            self._previous = None
            self._velocity = [0.0, 0.0, 0.0]
            if self._problem:
                self.log(self._problem, Fmi3Status.error)
        except Exception as err:  # never let an exception reach pythonfmu3
            self._problem = f"initialization failed: {type(err).__name__}: {err}"

    def do_step(self, current_time, step_size):
        try:
            return self._step(step_size)
        except Exception as err:  # never let an exception reach pythonfmu3
            self._problem = f"t = {current_time:g} s: {type(err).__name__}: {err}"
            self.log(self._problem, Fmi3Status.error)
            return False

    # -- the control law ----------------------------------------------------------------------------
    def _check_parameters(self):
        for axis in AXES:
            for name in (f"kp_{axis}", f"kd_{axis}"):
                value = getattr(self, name)
                if not (math.isfinite(value) and value >= 0.0):
                    return f"{name} = {value!r} must be a finite number >= 0"
        if not (math.isfinite(self.u_max) and self.u_max > 0.0):
            return f"u_max = {self.u_max!r} V must be a finite number > 0"
        if not (math.isfinite(self.tau_v) and self.tau_v >= 0.0):
            return f"tau_v = {self.tau_v!r} s must be a finite number >= 0"
        if not math.isfinite(self.u_hold_l):
            return f"u_hold_l = {self.u_hold_l!r} V must be a finite number"
        return None

    def _step(self, h):
        if self._problem:
            self.log(f"refusing to step: {self._problem}", Fmi3Status.error)
            return False
        if not (math.isfinite(h) and h > 0.0):
            self.log(f"step size {h!r} s refused: it must be a finite number > 0", Fmi3Status.error)
            return False
        meas = [self.x_meas, self.y_meas, self.l_meas]
        ref = [self.x_ref, self.y_ref, self.l_ref]
        vref = [self.v_x_ref, self.v_y_ref, self.v_l_ref]
        names = ("x_meas", "y_meas", "l_meas", "x_ref", "y_ref", "l_ref", "v_x_ref", "v_y_ref", "v_l_ref")
        for name, value in zip(names, meas + ref + vref):
            if not math.isfinite(value):
                self.log(f"input {name} = {value!r} is not a finite number; outputs held", Fmi3Status.error)
                return False
        if self._previous is not None:
            a = h / (self.tau_v + h)
            for i in range(3):
                raw = (meas[i] - self._previous[i]) / h
                self._velocity[i] += a * (raw - self._velocity[i])
        self._previous = meas
        hold = (0.0, 0.0, self.u_hold_l)
        u = []
        for i, axis in enumerate(AXES):
            kp, kd = getattr(self, f"kp_{axis}"), getattr(self, f"kd_{axis}")
            value = kp * (ref[i] - meas[i]) + kd * (vref[i] - self._velocity[i]) + hold[i]
            u.append(min(self.u_max, max(-self.u_max, value)))
        self.u_x, self.u_y, self.u_l = u
        return True
