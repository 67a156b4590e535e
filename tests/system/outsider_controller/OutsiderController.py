"""OutsiderController: a PD crane controller written with its own names for every signal.

A controller the way someone who never read this project's code would write it: a plain
pythonfmu 0.7 script, importing nothing of the project, with short names of its own for
every input and output:

=========  ====================================  =========
name       what it is                            contract
=========  ====================================  =========
xm ym lm   measured trolley x, y, rope length    x_meas ...
xr yr lr   set-point of the same                 x_ref ...
vxr ...    set-point velocities                  v_x_ref ...
ux uy ul   drive voltages                        u_x ...
=========  ====================================  =========

Nothing connects until both directions are mapped (``--rename controller.xm=x_meas`` ...).
The law per axis is ``u = clip(kp*(r - m) + kd*(vr - dm/dt), +-umax)`` with a filtered
difference for dm/dt.  pythonfmu 0.7 declares no units, so the descriptions carry them.
"""
import ctypes
import math

from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Real
from pythonfmu.enums import Fmi2Status

#: (input name, start value, description) of the measurements and set-points
SENSED = (
    ("xm", 0.05, "measured trolley position x [m]"),
    ("ym", 0.05, "measured trolley position y [m]"),
    ("lm", 0.5, "measured rope length [m]"),
)
WANTED = (
    ("xr", 0.05, "trolley position x set-point [m]"),
    ("vxr", 0.0, "trolley velocity x set-point [m/s]"),
    ("yr", 0.05, "trolley position y set-point [m]"),
    ("vyr", 0.0, "trolley velocity y set-point [m/s]"),
    ("lr", 0.5, "rope length set-point [m]"),
    ("vlr", 0.0, "rope length rate set-point [m/s]"),
)
DRIVES = (
    ("ux", "travelling motor voltage [V]"),
    ("uy", "traversing motor voltage [V]"),
    ("ul", "hoist motor voltage [V]"),
)
#: axis -> (measurement, set-point, set-point velocity, voltage)
AXES = {"x": ("xm", "xr", "vxr", "ux"), "y": ("ym", "yr", "vyr", "uy"), "l": ("lm", "lr", "vlr", "ul")}
GAINS = {
    "kpx": (2500.0, "position gain x [V/m]"), "kdx": (60.0, "velocity gain x [V.s/m]"),
    "kpy": (2500.0, "position gain y [V/m]"), "kdy": (60.0, "velocity gain y [V.s/m]"),
    "kpl": (3000.0, "position gain of the hoist [V/m]"), "kdl": (0.0, "velocity gain of the hoist [V.s/m]"),
    "umax": (24.0, "voltage limit [V]"), "tf": (0.02, "velocity filter time constant [s]"),
}


def _keep_globals():
    """pythonfmu 0.7 drops a reference to this module's globals on every instantiation; take one."""
    try:
        ctypes.pythonapi.Py_IncRef(ctypes.py_object(globals()))
    except Exception:  # nothing may escape into pythonfmu
        pass


class OutsiderController(Fmi2Slave):
    """PD control of the three drives, under the controller's own names."""

    author = "an outsider"
    description = "PD crane controller with its own names for every signal (xm, xr, ..., ux)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        _keep_globals()
        for name, start, text in SENSED + WANTED:
            setattr(self, name, start)
            self.register_variable(Real(name, causality=Fmi2Causality.input,
                                        variability=Fmi2Variability.continuous, description=text))
        for name, text in DRIVES:
            setattr(self, name, 0.0)
            self.register_variable(Real(name, causality=Fmi2Causality.output,
                                        variability=Fmi2Variability.discrete, initial=Fmi2Initial.exact,
                                        description=text))
        for name, (start, text) in GAINS.items():
            setattr(self, name, start)
            self.register_variable(Real(name, causality=Fmi2Causality.parameter,
                                        variability=Fmi2Variability.fixed, description=text))
        self._last = {}
        self._rate = {}
        self._broken = False

    def exit_initialization_mode(self):
        self._last, self._rate = {}, {}

    def do_step(self, current_time, step_size):
        try:
            if self._broken or not (math.isfinite(step_size) and step_size > 0.0):
                self.log(f"t = {current_time:g} s: cannot step (h = {step_size!r})", Fmi2Status.error)
                self._broken = True
                return False
            for axis, (m, r, vr, u) in AXES.items():
                setattr(self, u, self._law(axis, getattr(self, m), getattr(self, r), getattr(self, vr),
                                           step_size))
            return True
        except Exception as err:  # never let an exception reach pythonfmu
            self._broken = True
            self.log(f"t = {current_time:g} s: {type(err).__name__}: {err}", Fmi2Status.error)
            return False

    def _law(self, axis, measured, wanted, wanted_rate, h):
        if not all(math.isfinite(v) for v in (measured, wanted, wanted_rate)):
            raise ValueError(f"axis {axis}: an input is not a finite number")
        if axis in self._last:
            raw = (measured - self._last[axis]) / h
            self._rate[axis] += h / (self.tf + h) * (raw - self._rate[axis])
        else:
            self._rate[axis] = 0.0
        self._last[axis] = measured
        kp, kd = getattr(self, f"kp{axis}"), getattr(self, f"kd{axis}")
        u = kp * (wanted - measured) + kd * (wanted_rate - self._rate[axis])
        return max(-self.umax, min(self.umax, u))
