"""RenamedController: a PD crane controller whose voltage outputs use its own names, as a pythonfmu FMU.

A third-party controller that follows the crane's contract in substance but not in naming:
it calls the three armature voltages ``voltage_x``, ``voltage_y`` and ``voltage_l`` where the
contract says ``u_x``, ``u_y`` and ``u_l``.  A scenario file maps the names
(``scenario.toml`` next to this script, table ``[rename.controller]``).  Its inputs use the
contract's names.

The control law is a PD position loop per axis i in {x, y, l}::

    voltage_i(k) = clip(kp_i*(d_ref - d_meas) + kd_i*(v_ref - v_est) + bias_i, +-u_max)

with ``v_est`` a low-pass filtered backward difference of the measured position and
``bias_l`` a constant hoist voltage (0 by default: the hoist's friction holds the load).

Written for pythonfmu 0.7, which cannot declare units: every variable is in SI units
(m, m/s, V).  A Python exception escaping a callback would make pythonfmu 0.7 return
fmi2Fatal and release the instance, so the step catches its own errors and logs them.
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


class _Axis:
    """PD loop of one drive with its own velocity estimate."""

    def __init__(self):
        self.previous = None
        self.velocity = 0.0

    def voltage(self, measured, reference, reference_rate, kp, kd, bias, u_max, h, tau):
        if self.previous is not None:
            raw = (measured - self.previous) / h
            self.velocity += h / (tau + h) * (raw - self.velocity)
        self.previous = measured
        u = kp * (reference - measured) + kd * (reference_rate - self.velocity) + bias
        return max(-u_max, min(u_max, u))


class RenamedController(Fmi2Slave):
    """PD control of the crane's three drives; outputs voltage_x, voltage_y, voltage_l."""

    author = "crane-cosim examples"
    description = ("PD crane controller (third-party example) whose voltage outputs are named "
                   "voltage_x, voltage_y, voltage_l instead of the contract's u_x, u_y, u_l")

    INPUTS = ("x_meas", "y_meas", "l_meas", "x_ref", "v_x_ref", "y_ref", "v_y_ref", "l_ref", "v_l_ref")
    OUTPUTS = ("voltage_x", "voltage_y", "voltage_l")
    #: name -> (start, description); gains in V/m and V.s/m, voltages in V, times in s
    PARAMETERS = {
        "kp_x": (2000.0, "position gain of the X drive [V/m]"),
        "kd_x": (40.0, "velocity gain of the X drive [V.s/m]"),
        "kp_y": (2000.0, "position gain of the Y drive [V/m]"),
        "kd_y": (40.0, "velocity gain of the Y drive [V.s/m]"),
        "kp_l": (3000.0, "position gain of the hoist [V/m]"),
        "kd_l": (0.0, "velocity gain of the hoist [V.s/m]"),
        "bias_l": (0.0, "constant hoist voltage [V]; the hoist's friction holds the 0.8 kg load, "
                        "so none is needed (-0.98 V would carry its weight alone)"),
        "u_max": (24.0, "voltage limit of every drive [V]"),
        "tau_v": (0.02, "time constant of the velocity estimate's low-pass filter [s]"),
    }

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        _take_module_reference()           # pythonfmu 0.7 work-around, see there
        for name in self.INPUTS:
            setattr(self, name, 0.0)
            self.register_variable(Real(name, causality=Fmi2Causality.input,
                                        variability=Fmi2Variability.continuous,
                                        description=f"contract input {name} (m or m/s)"))
        for name in self.OUTPUTS:            # 0 V until the first step: an exact initial value
            setattr(self, name, 0.0)
            self.register_variable(Real(name, causality=Fmi2Causality.output,
                                        variability=Fmi2Variability.discrete, initial=Fmi2Initial.exact,
                                        description=f"armature voltage of the {name[-1]} drive [V] "
                                                    f"(the contract's u_{name[-1]})"))
        for name, (start, text) in self.PARAMETERS.items():
            setattr(self, name, start)
            self.register_variable(Real(name, causality=Fmi2Causality.parameter,
                                        variability=Fmi2Variability.fixed, description=text))
        self._axes = {a: _Axis() for a in "xyl"}
        self._failed = False

    def exit_initialization_mode(self):
        self._axes = {a: _Axis() for a in "xyl"}

    def do_step(self, current_time, step_size):
        try:
            if self._failed:
                self.log("the controller stopped after an earlier error", Fmi2Status.error)
                return False
            problem = self._check(step_size)
            if problem:
                self._failed = True
                self.log(f"t = {current_time:g} s: {problem}", Fmi2Status.error)
                return False
            for a in "xyl":
                u = self._axes[a].voltage(
                    getattr(self, f"{a}_meas"), getattr(self, f"{a}_ref"), getattr(self, f"v_{a}_ref"),
                    getattr(self, f"kp_{a}"), getattr(self, f"kd_{a}"),
                    self.bias_l if a == "l" else 0.0, self.u_max, step_size, self.tau_v)
                setattr(self, f"voltage_{a}", u)
            return True
        except Exception as err:  # never let an exception reach pythonfmu
            self._failed = True
            self.log(f"t = {current_time:g} s: {type(err).__name__}: {err}", Fmi2Status.error)
            return False

    def _check(self, h):
        """Why this step cannot be taken, or None."""
        if not (math.isfinite(h) and h > 0.0):
            return f"step size {h!r} s must be a finite number > 0"
        for name in self.INPUTS:
            if not math.isfinite(getattr(self, name)):
                return f"input {name} = {getattr(self, name)!r} is not a finite number"
        for name in self.PARAMETERS:
            value = getattr(self, name)
            if not math.isfinite(value):
                return f"parameter {name} = {value!r} is not a finite number"
            if name.startswith("k") and value < 0.0:
                return f"parameter {name} = {value!r} must be >= 0"
        if not self.u_max > 0.0:
            return f"parameter u_max = {self.u_max!r} V must be > 0"
        if not self.tau_v >= 0.0:
            return f"parameter tau_v = {self.tau_v!r} s must be >= 0"
        return None
