r"""Discrete-time crane controller of Khatamianfar & Savkin (2019), pure core: the composition.

:class:`ControllerModel` puts together, at every sampling instant :math:`k`,

1. the computed load disturbance :math:`\hat f_d(k)` of eqs. 12-15
   (:mod:`controller_fmu.disturbance`), from the measured angles and rope length, the swing
   observers' rates :math:`\hat{\dot\theta}(k)`, the commanded accelerations :math:`u_c(k)`
   and the signs of :math:`v_{ref}(k)`;
2. per drive axis the feedforward (27), feedback and clip (22) and the state observer (23)
   (:class:`controller_fmu.law.AxisController`), designed once from the parameters
   (:mod:`controller_fmu.design`: ZOH model of eqs. 16-21, gains, stability checks);
3. per swing axis the high-gain observer (29)-(30) (:class:`controller_fmu.law.SwingObserver`).

A communication step :math:`h = n\,T_s` runs :math:`n` samples with the inputs held
(:func:`cranefmi.sampling.samples_in`).
"""
from __future__ import annotations

import math
from typing import Sequence

from cranefmi.sampling import samples_in

from .design import (
    AXES,
    SWING_AXES,
    AxisDesign,
    ControllerError,
    ControllerParameters,
    axis_designs,
    stability_problems,
    stable_axis_designs,
)
from .disturbance import LoadDisturbance, coulomb, load_forces
from .law import AxisController, SwingObserver
from .variables import INPUTS

# ``ControllerModel``, its parameters and its error, and the names that lived here before the
# core was split (re-exported for existing imports)
__all__ = ["ControllerModel", "ControllerParameters", "ControllerError",
           "AXES", "SWING_AXES", "AxisDesign", "axis_designs", "stability_problems",
           "LoadDisturbance", "load_forces", "coulomb", "AxisController", "SwingObserver"]

_isfinite = math.isfinite


class ControllerModel:
    r"""The controller of all three axes and both swing angles.

    Parameters
    ----------
    params : ControllerParameters

    Raises
    ------
    ControllerError
        If the design fails a stability check (``design.stable_axis_designs``).

    Attributes
    ----------
    axes : tuple of AxisController
        The drive axes x, y, l.
    swing : tuple of SwingObserver
        The swing axes x, y.
    f_hat : tuple of float
        :math:`\hat f_d` of the last sample [N.m], axes x, y, l.
    samples : int
        Samples run so far.

    Notes
    -----
    :meth:`sample` is one sampling instant k.  Its inputs are, in the order of
    ``variables.INPUTS``: the measurements ``x_meas, y_meas, l_meas`` [m], ``theta_x_meas,
    theta_y_meas`` [rad] and the planner's ``x_ref, v_x_ref, y_ref, v_y_ref, l_ref, v_l_ref``
    [m, m/s] and ``a_x_cmd, a_y_cmd, a_l_cmd`` [m/s^2].  The first sample starts the
    observers from the measurements.
    """

    def __init__(self, params: ControllerParameters):
        p = params
        designs = stable_axis_designs(p)
        self.T_s = float(p.T_s)
        self.axes = tuple(AxisController(designs[a], p.u_max, p.feedforward) for a in AXES)
        self.swing = tuple(SwingObserver(self.T_s, p.axis("l1_theta", a), p.axis("l2_theta", a))
                           for a in SWING_AXES)
        self.disturbance = LoadDisturbance.from_parameters(p)
        self.f_hat = (0.0, 0.0, 0.0)
        self.started = False
        self.samples = 0

    # -- life cycle -------------------------------------------------------------------------------
    def prime(self, inputs: Sequence[float]) -> None:
        """Show, before the first sample, the estimates the observers will start from.

        The first :meth:`sample` starts them again from its own measurements, so a master
        that changes the inputs after initialization gets exactly the k = 0 start.

        Parameters
        ----------
        inputs : sequence of float
            All inputs, in the order of ``variables.INPUTS``.
        """
        self._check_inputs(inputs)
        self._start(inputs)

    def _start(self, inputs: Sequence[float]) -> None:
        for i, axis in enumerate(self.axes):
            axis.start(inputs[i])
        self.swing[0].start(inputs[3])
        self.swing[1].start(inputs[4])

    def step(self, h: float, inputs: Sequence[float]) -> None:
        """Communication step h = n T_s: n samples with the inputs held at their t_k values.

        The outputs afterwards are those of the last sample (u and the feedforward of
        sample k+n-1, the estimates predicted for t_k + h).

        Parameters
        ----------
        h : float
            Communication step size [s], a whole multiple of T_s.
        inputs : sequence of float
            All inputs at t_k, in the order of ``variables.INPUTS``.

        Raises
        ------
        ControllerError
            If h is not a whole multiple of T_s, or an input or the state is not finite.
        """
        n = samples_in(h, self.T_s, ControllerError, "the controller")
        sample = self.sample
        for _ in range(n):
            sample(*inputs)

    # -- one sample ---------------------------------------------------------------------------------
    def sample(self, x_meas: float, y_meas: float, l_meas: float, theta_x_meas: float, theta_y_meas: float,
               x_ref: float, v_x_ref: float, y_ref: float, v_y_ref: float, l_ref: float, v_l_ref: float,
               a_x_cmd: float, a_y_cmd: float, a_l_cmd: float) -> None:
        """One sampling instant k: u(k) of every axis; observers advance to k+1.

        Raises
        ------
        ControllerError
            If an input is not finite (nothing changes), or the state it leads to is not.
        """
        # 0*v is 0 for a finite v and NaN for NaN or +-inf: one comparison checks all 14
        # inputs, including those a clip (max/min) or a sign test could otherwise hide
        if (0.0 * x_meas + 0.0 * y_meas + 0.0 * l_meas + 0.0 * theta_x_meas + 0.0 * theta_y_meas
                + 0.0 * x_ref + 0.0 * v_x_ref + 0.0 * y_ref + 0.0 * v_y_ref + 0.0 * l_ref + 0.0 * v_l_ref
                + 0.0 * a_x_cmd + 0.0 * a_y_cmd + 0.0 * a_l_cmd) != 0.0:
            self._check_inputs((x_meas, y_meas, l_meas, theta_x_meas, theta_y_meas, x_ref, v_x_ref,
                                y_ref, v_y_ref, l_ref, v_l_ref, a_x_cmd, a_y_cmd, a_l_cmd))
        ax, ay, al = self.axes
        sx, sy = self.swing
        if not self.started:
            self._start((x_meas, y_meas, l_meas, theta_x_meas, theta_y_meas))
            self.started = True
        # f_d_hat(k) with the swing observers' rates xi_hat(k), before they advance
        fx, fy, fl = self.f_hat = self.disturbance.compute(
            theta_x_meas, theta_y_meas, sx.omega_hat, sy.omega_hat, l_meas,
            a_x_cmd, a_y_cmd, a_l_cmd, v_x_ref, v_y_ref, v_l_ref)
        ax.update(x_meas, x_ref, v_x_ref, a_x_cmd, fx)
        ay.update(y_meas, y_ref, v_y_ref, a_y_cmd, fy)
        al.update(l_meas, l_ref, v_l_ref, a_l_cmd, fl)
        sx.update(theta_x_meas)
        sy.update(theta_y_meas)
        self.samples += 1
        # finite inputs can still overflow (absurd magnitudes); never hand on a non-finite state
        if (0.0 * ax.d_hat + 0.0 * ax.v_hat + 0.0 * ay.d_hat + 0.0 * ay.v_hat + 0.0 * al.d_hat
                + 0.0 * al.v_hat + 0.0 * sx.theta_hat + 0.0 * sx.omega_hat + 0.0 * sy.theta_hat
                + 0.0 * sy.omega_hat + 0.0 * ax.u_ff + 0.0 * ay.u_ff + 0.0 * al.u_ff
                + 0.0 * fx + 0.0 * fy + 0.0 * fl) != 0.0:
            raise ControllerError(f"sample {self.samples - 1}: the controller state is no longer finite "
                                  f"(outputs {self.outputs()})")

    @staticmethod
    def _check_inputs(inputs: Sequence[float]) -> None:
        bad = [f"{name} = {value!r}" for name, value in zip(INPUTS, inputs) if not _isfinite(value)]
        if bad:
            raise ControllerError("non-finite input refused: " + ", ".join(bad))

    # -- outputs -----------------------------------------------------------------------------------
    def outputs(self) -> tuple:
        """All outputs in the order of ``variables.OUTPUTS``."""
        ax, ay, al = self.axes
        sx, sy = self.swing
        fx, fy, fl = self.f_hat
        return (ax.u, ay.u, al.u,
                sx.theta_hat, sx.omega_hat, sy.theta_hat, sy.omega_hat,
                ax.d_hat, ax.v_hat, ay.d_hat, ay.v_hat, al.d_hat, al.v_hat,
                ax.u_ff, ay.u_ff, al.u_ff, fx, fy, fl)
