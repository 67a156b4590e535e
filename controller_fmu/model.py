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

A communication step :math:`(t, t + h]` runs the samples whose grid points
:math:`t_0 + j\,T_s` fall in it, with the inputs held from :math:`t`, and outputs the last
one's (:class:`cranefmi.sampling.SampleClock`); a step with no grid point in it holds the
outputs.  At :math:`h = n\,T_s` from a grid point that is :math:`n` samples
(:func:`cranefmi.sampling.samples_in`).

The fused kernel
----------------
The parts above are the readable statement of the law, each tested against the paper's
equations.  They do not run in the FMU: a sample runs every 10 ms of simulated time, so
``ControllerModel.step`` is a *fused kernel*, ``_written_out``, one function that runs the
samples of a communication step with the parts' arithmetic written out on local variables
and the design's numbers in its closure.  It replaces, per sample,
``LoadDisturbance.compute`` (with ``disturbance.load_forces`` and ``cranefmi.drive.coulomb``),
then ``AxisController.update`` of the axes x, y, l and ``SwingObserver.update`` of the swing
axes x, y.  Each value is computed with the parts' floating-point operations in the parts'
order; what the held inputs make the same in every sample of a step (the sines and cosines of
the measured angles, the Coulomb terms of the signs of :math:`v_{ref}`, the rope length's
products with them) is computed once per step.  So its outputs are bit for bit those of the
parts composed plainly: ``tests/controller/test_fused_sample.py`` checks it at random states
and inputs, saturated or not, with reference velocities of either sign and 0, with and
without feedforward, over steps of one and of several samples.
"""
from __future__ import annotations

import math
from typing import Callable, Optional, Sequence

from cranefmi.sampling import SampleClock, samples_in

from .design import AXES, SWING_AXES, ControllerError, ControllerParameters, stable_axis_designs
from .disturbance import LoadDisturbance
from .law import AxisController, SwingObserver
from .variables import INPUTS

__all__ = ["ControllerModel"]

_isfinite = math.isfinite
_sin, _cos = math.sin, math.cos

#: the outputs (``variables.OUTPUTS``) before the first sample
_AT_REST = (0.0,) * 19


def _check_inputs(inputs: Sequence[float]) -> None:
    """ControllerError naming every input that is not finite."""
    bad = [f"{name} = {value!r}" for name, value in zip(INPUTS, inputs) if not _isfinite(value)]
    if bad:
        raise ControllerError("non-finite input refused: " + ", ".join(bad))


def _written_out(model: ControllerModel, constants: tuple, friction: tuple,
                 feedforward: bool) -> tuple[Callable, Callable]:
    """The fused kernel: the functions ``model.step(h, inputs, checked=False)`` and
    ``model.step_at(t, h, inputs, checked=False)``, both ``-> outputs``.

    It runs the samples of a step as ``LoadDisturbance.compute``, ``AxisController.update``
    and ``SwingObserver.update`` would, written out (see the module docstring; bit for bit,
    ``tests/controller/test_fused_sample.py``); the design's numbers are its closure's, so a
    sample reads them as cheaply as its own variables.  The state stays on ``model`` (which
    refers back to the function: the garbage collector frees both).
    """
    (m, g, rx, ry, rl,
     Tx, a1x, b1x, bd1x, k1x, k2x, l1x, l2x, ffvx, ffax, fffx,
     Ty, a1y, b1y, bd1y, k1y, k2y, l1y, l2y, ffvy, ffay, fffy,
     Tl, a1l, b1l, bd1l, k1l, k2l, l1l, l2l, ffvl, ffal, fffl,
     u_max, Tsx, l1sx, l2sx, Tsy, l1sy, l2sy) = constants
    (cpx, cnx), (cpy, cny), (cpl, cnl) = friction
    neg_u_max = -u_max
    T_s = model.T_s

    def step(h: float, inputs: Sequence[float], checked: bool = False) -> tuple:
        """Communication step h = n T_s from a sample point: n samples with the inputs held at
        their t_k values.

        The outputs afterwards are those of the last sample (u and the feedforward of
        sample k+n-1, the estimates predicted for t_k + h).

        Parameters
        ----------
        h : float
            Communication step size [s], a whole multiple of T_s.
        inputs : sequence of float
            All inputs at t_k, in the order of ``variables.INPUTS``.
        checked : bool
            The caller has already refused every input that is not finite (the FMU does, at
            fmi2SetReal and fmi2DoStep): they are not looked at again.

        Returns
        -------
        tuple
            :meth:`ControllerModel.outputs`.

        Raises
        ------
        ControllerError
            If h is not a whole multiple of T_s, or an input (nothing changes) or an output is
            not finite: the outputs returned are always finite.
        """
        if h != model._h:       # the same h as the last step has the same count (NaN equals nothing)
            model._n = samples_in(h, T_s, ControllerError, "the controller")
            model._h = h
        n = model._n
        state = run(n, inputs, checked)
        clock.run(n)
        return state

    def step_at(t: float, h: float, inputs: Sequence[float], checked: bool = False) -> tuple:
        """Communication step (t, t + h], any h > 0: the samples on the grid in it, the inputs
        held at their values at t (``cranefmi.sampling.SampleClock``); no sample: the outputs hold.

        Parameters and outputs as ``step``; ControllerError also if h <= 0 or t is not finite.
        """
        if not checked:
            total = sum(inputs, 0.0)
            if total - total != 0.0:
                _check_inputs(inputs)
        n = advance(t, h)
        if n == 0:
            return model._state
        return run(n, inputs, True)

    def run(n: int, inputs: Sequence[float], checked: bool) -> tuple:
        """n >= 1 samples with the inputs held (the body of ``step`` and ``step_at``)."""
        if not checked:
            # a finite sum proves every input finite (an overflowing one is looked at one by one)
            total = sum(inputs, 0.0)
            if total - total != 0.0:
                _check_inputs(inputs)
        (x_m, y_m, l_m, tx_m, ty_m, x_r, vx_r, y_r, vy_r, l_r, vl_r, ax_c, ay_c, al_c) = inputs
        (ux, uy, ul, thx, omx, thy, omy, dx, vx, dy, vy, dl, vl, uffx, uffy, uffl, fx, fy, fl) = model._state
        if not model.started:
            # the observers start at k = 0 from the measurements, at rest
            dx, vx, dy, vy, dl, vl = x_m, 0.0, y_m, 0.0, l_m, 0.0
            thx, omx, thy, omy = tx_m, 0.0, ty_m, 0.0
            model.started = True
        # (12)-(15): the angles' sines and cosines, and the Coulomb terms by the signs of v_ref
        # (cranefmi.drive.coulomb, written out), the same in every sample of the step
        Sx = _sin(tx_m)
        Cx = _cos(tx_m)
        Sy = _sin(ty_m)
        Cy = _cos(ty_m)
        SxCy = Sx * Cy
        Cy2 = Cy * Cy
        lSxCy, lSy = l_m * SxCy, l_m * Sy
        cfx = cpx if vx_r > 0.0 else (cnx if vx_r < 0.0 else 0.0)
        cfy = cpy if vy_r > 0.0 else (cny if vy_r < 0.0 else 0.0)
        cfl = cpl if vl_r > 0.0 else (cnl if vl_r < 0.0 else 0.0)
        j = 0
        while True:             # n samples (a while: cheaper than a for over a range)
            # f_d_hat(k) = r F + f_cf (12)-(15) with the swing observers' rates xi_hat(k), before
            # they advance: disturbance.load_forces term by term (C_y S_x = S_x C_y exactly)
            wx2, wy2 = omx * omx, omy * omy
            fx = rx * (m * (SxCy * SxCy * ax_c + Sx * Sy * Cy * ay_c + SxCy * al_c
                            - lSxCy * Cy2 * wx2 - lSxCy * wy2 - g * Sx * Cx * Cy2)) + cfx
            fy = ry * (m * (Sy * Sy * ay_c + SxCy * Sy * ax_c + Sy * al_c
                            - lSy * Cy2 * wx2 - lSy * wy2 - g * Cy * Cx * Sy)) + cfy
            fl = rl * (m * (al_c + SxCy * ax_c + Sy * ay_c - l_m * Cy2 * wx2 - l_m * wy2 - g * Cx * Cy)) + cfl
            # per drive axis (law.AxisController.update): feedforward (27), feedback and clip
            # (22), observer (23)
            if feedforward:
                uffx = ffvx * vx_r + ffax * ax_c + fffx * fx
                uffy = ffvy * vy_r + ffay * ay_c + fffy * fy
                uffl = ffvl * vl_r + ffal * al_c + fffl * fl
            else:
                uffx = uffy = uffl = 0.0
            ux = k1x * (x_r - dx) + k2x * (vx_r - vx) + uffx
            ux = u_max if ux > u_max else (neg_u_max if ux < neg_u_max else ux)
            uy = k1y * (y_r - dy) + k2y * (vy_r - vy) + uffy
            uy = u_max if uy > u_max else (neg_u_max if uy < neg_u_max else uy)
            ul = k1l * (l_r - dl) + k2l * (vl_r - vl) + uffl
            ul = u_max if ul > u_max else (neg_u_max if ul < neg_u_max else ul)
            ix, iy, il = x_m - dx, y_m - dy, l_m - dl
            dx, vx = dx + Tx * vx + l1x * ix, a1x * vx + b1x * ux - bd1x * fx + l2x * ix
            dy, vy = dy + Ty * vy + l1y * iy, a1y * vy + b1y * uy - bd1y * fy + l2y * iy
            dl, vl = dl + Tl * vl + l1l * il, a1l * vl + b1l * ul - bd1l * fl + l2l * il
            # per swing axis (law.SwingObserver.update): the high-gain observer (29)-(30)
            ix, iy = tx_m - thx, ty_m - thy
            thx, omx = thx + Tsx * omx + l1sx * ix, omx + l2sx * ix
            thy, omy = thy + Tsy * omy + l1sy * iy, omy + l2sy * iy
            model._state = state = (ux, uy, ul, thx, omx, thy, omy, dx, vx, dy, vy, dl, vl,
                                    uffx, uffy, uffl, fx, fy, fl)
            # finite inputs can still overflow (absurd magnitudes); never hand on a non-finite
            # output (a finite sum proves them all finite)
            total = sum(state, 0.0)
            if total - total != 0.0:
                model._check_state(j)
            j += 1
            if j == n:
                break
        model.samples += n
        return state

    clock = model.clock
    advance = clock.advance
    return step, step_at


class ControllerModel:
    r"""The controller of all three axes and both swing angles.

    Parameters
    ----------
    params : ControllerParameters
    t0 : float
        Start time [s]: the origin of the sampling grid.

    Raises
    ------
    ControllerError
        If the design fails a stability check (``design.stable_axis_designs``).

    Attributes
    ----------
    step : callable
        ``step(h, inputs, checked=False) -> outputs``: a communication step h = n T_s, n
        samples with the inputs held; the fused kernel (see ``_written_out`` for the parameters).
    step_at : callable
        ``step_at(t, h, inputs, checked=False) -> outputs``: a communication step (t, t + h] of
        any h > 0, sample and hold (what the FMU's doStep runs).
    clock : SampleClock
        Where the controller is on its sampling grid.
    designs : dict of AxisDesign
        The drive designs, by axis x, y, l.
    disturbance : LoadDisturbance
        The assumed load, drive ratios and friction.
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
    observers from the measurements.  The state is the outputs of the last sample
    (:meth:`outputs`): the estimates are the observers' predictions for the next one.
    """

    def __init__(self, params: ControllerParameters, t0: float = 0.0):
        p = params
        designs = stable_axis_designs(p)
        self.T_s = float(p.T_s)
        self.designs = designs
        # the parts hold the design's numbers as the law uses them (their constructors work
        # out the feedforward gains); the written-out samples take them from the parts
        axes = [AxisController(designs[a], p.u_max, p.feedforward) for a in AXES]
        swing = [SwingObserver(self.T_s, p.axis("l1_theta", a), p.axis("l2_theta", a)) for a in SWING_AXES]
        self.disturbance = d = LoadDisturbance.from_parameters(p)
        self.feedforward = axes[0].feedforward
        constants = (
            d.m, d.g, *d.r,
            *[value for axis in axes for value in (axis.T_s, axis.a1, axis.b1, axis.bd1, axis.k1, axis.k2,
                                                   axis.l1, axis.l2, axis.ff_v, axis.ff_a, axis.ff_f)],
            axes[0].u_max,
            *[value for s in swing for value in (s.T_s, s.l1, s.l2)],
        )
        # the Coulomb terms of (15) by axis: +alpha1 moving positive, -alpha2 negative
        friction = tuple((d.alpha1[i], -d.alpha2[i]) for i in range(3))
        self._state = _AT_REST
        self.started = False
        self.samples = 0
        #: the last step size accepted, and its sample count
        self._h: Optional[float] = None
        self._n = 0
        self.clock = SampleClock(self.T_s, t0, ControllerError, "the controller")
        #: ``step(h, inputs, checked=False)`` and ``step_at(t, h, inputs, checked=False)`` -> outputs
        self.step, self.step_at = _written_out(self, constants, friction, self.feedforward)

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
        _check_inputs(inputs)
        s = self._state
        # s_hat(0) = [d_meas(0), 0], xi_hat(0) = [theta_meas(0), 0]; u, u_ff and f_hat as they are
        self._state = (s[0], s[1], s[2], inputs[3], 0.0, inputs[4], 0.0,
                       inputs[0], 0.0, inputs[1], 0.0, inputs[2], 0.0, *s[13:])

    def sample(self, x_meas: float, y_meas: float, l_meas: float, theta_x_meas: float, theta_y_meas: float,
               x_ref: float, v_x_ref: float, y_ref: float, v_y_ref: float, l_ref: float, v_l_ref: float,
               a_x_cmd: float, a_y_cmd: float, a_l_cmd: float) -> None:
        """One sampling instant k: u(k) of every axis; observers advance to k+1 (a step of T_s).

        Raises
        ------
        ControllerError
            If an input is not finite (nothing changes), or the state it leads to is not.
        """
        self.step(self.T_s, (x_meas, y_meas, l_meas, theta_x_meas, theta_y_meas, x_ref, v_x_ref, y_ref, v_y_ref,
                             l_ref, v_l_ref, a_x_cmd, a_y_cmd, a_l_cmd))

    def _check_state(self, j: int) -> None:
        """ControllerError if an output after sample ``samples + j`` (already stored) is not finite.

        The estimates, the feedforward and f_hat are the state; u is clipped, so it is NaN only
        if the state is not finite (or becomes NaN through b_1 u at once): checking all the
        outputs refuses exactly the samples that leave a non-finite state.
        """
        if not all(map(_isfinite, self._state)):
            self.samples += j + 1
            raise ControllerError(f"sample {self.samples - 1}: the controller state is no longer finite "
                                  f"(outputs {self.outputs()})")

    # -- outputs -----------------------------------------------------------------------------------
    def outputs(self) -> tuple:
        """All outputs in the order of ``variables.OUTPUTS``."""
        return self._state

    @property
    def f_hat(self) -> tuple:
        r""":math:`\hat f_d` of the last sample [N.m], axes x, y, l."""
        return self._state[16:19]
