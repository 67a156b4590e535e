"""PDController: a plain PD position controller for the 3D overhead crane, as a pythonfmu FMU.

A third-party controller written against the crane's published contract only: it reads the
plant's encoder positions and the planner's references, and drives the three motors.  It has
no swing observer (it outputs no swing estimates) and takes no commanded accelerations.

Per axis i in {x, y, l}, at every communication point t_k::

    v_est(k) = v_est(k-1) + a * ((d_meas(k) - d_meas(k-1)) / h - v_est(k-1)),  a = h / (tau_v + h)
    u_i(k)   = clip(kp_i * (d_ref(k) - d_meas(k)) + kd_i * (v_ref(k) - v_est(k)) + u_hold_i, +-u_max)

``u_hold_l`` is a constant hoist voltage for the load's weight (u_hold_x = u_hold_y = 0;
the default u_hold_l is 0 too, see ``DEFAULT_U_HOLD_L``).  The voltage of sample k is held
over the step [t_k, t_k + h].

Written for pythonfmu 0.7, which cannot declare units: every variable is in SI units
(m, m/s, V, V/m, V.s/m, s), as the contract states.  A Python exception escaping a callback
would make pythonfmu 0.7 return fmi2Fatal and release the instance, so every callback that
computes anything catches its errors, logs them and reports a failed step instead.
"""
import ctypes
import math

from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Real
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


AXES = ("x", "y", "l")

#: default gains per axis: (kp [V/m], kd [V.s/m]).  The trolley drives are a ~15 kg (x) and
#: ~8 kg (y) equivalent mass with strong viscous damping; the hoist is heavily damped.
DEFAULT_GAINS = {"x": (2000.0, 40.0), "y": (2000.0, 40.0), "l": (3000.0, 0.0)}

#: hoist holding voltage [V].  Carrying the weight alone would take -m*g*r_g*R_p/K_e = -0.98 V
#: for the rig's 0.8 kg load (Table 1), but the hoist's Coulomb friction (7.4 N lowering, 8.0 N
#: hoisting, at the rope) nearly holds the 7.85 N weight by itself, and kp_l takes the rest with
#: 0.02 mm of error.  With -0.98 V the load ends 0.26 mm high after every lowering, with 0 V
#: 0.06 mm low, so the default is 0; set it for a heavier load.
DEFAULT_U_HOLD_L = 0.0


class PDController(Fmi2Slave):
    """PD position control of trolley X, trolley Y and hoist, clipped to +-u_max."""

    author = "crane-cosim examples"
    description = ("PD position controller for the 3D overhead crane (third-party example): "
                   "u = kp*(d_ref - d_meas) + kd*(v_ref - v_est) + hold, clipped to +-u_max; "
                   "no swing estimates, no commanded accelerations")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        _take_module_reference()           # pythonfmu 0.7 work-around, see there
        # -- inputs: measurements and references (units: m, m/s) --------------------------
        for axis in AXES:
            self._add(f"{axis}_meas", 0.0, Fmi2Causality.input, Fmi2Variability.continuous,
                      f"measured position of axis {axis} at t_k [m]")
        for axis in AXES:
            self._add(f"{axis}_ref", 0.0, Fmi2Causality.input, Fmi2Variability.continuous,
                      f"reference position of axis {axis}, sample k [m]")
            self._add(f"v_{axis}_ref", 0.0, Fmi2Causality.input, Fmi2Variability.continuous,
                      f"reference velocity of axis {axis}, sample k [m/s]")
        # -- outputs: armature voltages [V]; 0 V until the first step computes them, so their
        #    initial value is exact and known before initialization --------------------------
        for axis in AXES:
            self._add(f"u_{axis}", 0.0, Fmi2Causality.output, Fmi2Variability.discrete,
                      f"armature voltage of the {axis} drive, held over the step [V]", Fmi2Initial.exact)
        # -- parameters -------------------------------------------------------------------------
        for axis in AXES:
            kp, kd = DEFAULT_GAINS[axis]
            self._add(f"kp_{axis}", kp, Fmi2Causality.parameter, Fmi2Variability.fixed,
                      f"proportional gain of axis {axis} [V/m], >= 0")
            self._add(f"kd_{axis}", kd, Fmi2Causality.parameter, Fmi2Variability.fixed,
                      f"derivative gain of axis {axis} on the velocity error [V.s/m], >= 0")
        self._add("u_hold_l", DEFAULT_U_HOLD_L, Fmi2Causality.parameter, Fmi2Variability.fixed,
                  "constant hoist voltage for the load's weight [V] (-0.98 V carries 0.8 kg alone; "
                  "0 by default: the hoist's friction holds the rig's load)")
        self._add("u_max", 24.0, Fmi2Causality.parameter, Fmi2Variability.fixed,
                  "drive limit: every voltage is clipped to +-u_max [V], > 0")
        self._add("tau_v", 0.02, Fmi2Causality.parameter, Fmi2Variability.fixed,
                  "time constant of the low-pass filter on the differenced positions [s], >= 0")
        # -- internal state -------------------------------------------------------------------
        self._previous = None          # measured positions of the previous sample
        self._velocity = [0.0, 0.0, 0.0]
        self._problem = None           # why the controller refuses to step, once known

    def _add(self, name, start, causality, variability, description, initial=None):
        setattr(self, name, start)
        self.register_variable(Real(name, causality=causality, variability=variability,
                                    initial=initial, description=description))

    # -- FMI callbacks ------------------------------------------------------------------------------
    def exit_initialization_mode(self):
        try:
            self._problem = self._check_parameters()
            self._previous = None
            self._velocity = [0.0, 0.0, 0.0]
            if self._problem:
                self.log(self._problem, Fmi2Status.error)
        except Exception as err:  # never let an exception reach pythonfmu
            self._problem = f"initialization failed: {type(err).__name__}: {err}"

    def do_step(self, current_time, step_size):
        try:
            return self._step(step_size)
        except Exception as err:  # never let an exception reach pythonfmu
            self._problem = f"t = {current_time:g} s: {type(err).__name__}: {err}"
            self.log(self._problem, Fmi2Status.error)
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
            self.log(f"refusing to step: {self._problem}", Fmi2Status.error)
            return False
        if not (math.isfinite(h) and h > 0.0):
            self.log(f"step size {h!r} s refused: it must be a finite number > 0", Fmi2Status.error)
            return False
        meas = [self.x_meas, self.y_meas, self.l_meas]
        ref = [self.x_ref, self.y_ref, self.l_ref]
        vref = [self.v_x_ref, self.v_y_ref, self.v_l_ref]
        names = ("x_meas", "y_meas", "l_meas", "x_ref", "y_ref", "l_ref", "v_x_ref", "v_y_ref", "v_l_ref")
        for name, value in zip(names, meas + ref + vref):
            if not math.isfinite(value):
                self.log(f"input {name} = {value!r} is not a finite number; outputs held", Fmi2Status.error)
                return False
        # velocity estimate: filtered backward difference of the measured positions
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
