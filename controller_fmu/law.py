r"""The per-sample control law (paper eqs. 22-23, 27, 29-30): plain float arithmetic.

Per drive axis, with the design of :class:`controller_fmu.design.AxisDesign`, the
prediction :math:`\hat s(k) = [\hat d, \hat v]^T` and the computed disturbance
:math:`\hat f_d(k)` (:mod:`controller_fmu.disturbance`):

.. math::
    u_{ff}(k) = \frac{1 - a_1}{b_1} v_{ref}(k) + \frac{T_s}{b_1} u_c(k) + \frac{b_{d1}}{b_1} \hat f_d(k)
    \quad (27)

    u(k) = \mathrm{sat}_{u_{max}}\big(K (s_{ref}(k) - \hat s(k)) + u_{ff}(k)\big)            \quad (22)

    \hat s(k+1) = A \hat s(k) + B u(k) + W_d \hat f_d(k) + L (d_{meas}(k) - C \hat s(k))        \quad (23)

The observer integrates the applied, clipped :math:`u`.  :math:`\hat s(k)` is a one-step
prediction, so :math:`u(k)` has no direct feed-through from :math:`d_{meas}(k)`.

Per swing axis :math:`j \in \{x, y\}` the high-gain observer of the angle (29)-(30):

.. math::
    \hat\xi(k+1) = A_O \hat\xi(k) + L_O (\theta_{meas,j}(k) - C_O \hat\xi(k)),\quad
    A_O = \begin{bmatrix}1 & T_s\\ 0 & 1\end{bmatrix},\ L_O = \begin{bmatrix}l_{1\theta}\\ l_{2\theta}\end{bmatrix},\
    C_O = [1\ 0]

Both observers start at :math:`k = 0` from the measurement, at rest (the rig starts at rest).
"""
from __future__ import annotations

from .design import AxisDesign


class AxisController:
    r"""Observer (23), feedback (22), feedforward (27) and clip of one drive axis.

    Parameters
    ----------
    design : AxisDesign
    u_max : float
        Drive limit [V]; the applied, clipped :math:`u` is what the observer is fed.
    feedforward : bool
        False gives :math:`u_{ff} = 0`; the observer keeps its :math:`W_d \hat f_d` term.

    Attributes
    ----------
    d_hat, v_hat : float
        :math:`\hat s(k)` before :meth:`update`, :math:`\hat s(k+1)` after [m, m/s].
    u, u_ff : float
        Applied (clipped) voltage and feedforward of the last sample [V].
    """

    # the design's numbers are copied into slots: the per-sample path reads no properties
    __slots__ = ("T_s", "a1", "b1", "bd1", "k1", "k2", "l1", "l2", "ff_v", "ff_a", "ff_f",
                 "u_max", "feedforward", "d_hat", "v_hat", "u", "u_ff")

    def __init__(self, design: AxisDesign, u_max: float, feedforward: bool):
        self.T_s, self.a1, self.b1, self.bd1 = design.T_s, design.a1, design.b1, design.bd1
        self.k1, self.k2, self.l1, self.l2 = design.k1, design.k2, design.l1, design.l2
        self.ff_v, self.ff_a, self.ff_f = design.ff_velocity, design.ff_acceleration, design.ff_disturbance
        self.u_max = float(u_max)
        self.feedforward = bool(feedforward)
        self.d_hat = 0.0
        self.v_hat = 0.0
        self.u = 0.0
        self.u_ff = 0.0

    def start(self, d_meas: float) -> None:
        r"""Observer start at k = 0: :math:`\hat s(0) = [d_{meas}(0), 0]^T`."""
        self.d_hat = d_meas
        self.v_hat = 0.0

    def update(self, d_meas: float, d_ref: float, v_ref: float, uc: float, f_hat: float) -> float:
        r"""One sample k: return the applied :math:`u(k)` [V] and advance the observer to k+1.

        Parameters
        ----------
        d_meas : float
            Measured position :math:`d_{meas}(k)` [m]; it enters only the observer.
        d_ref, v_ref : float
            Reference :math:`s_{ref}(k)` [m, m/s].
        uc : float
            Commanded reference acceleration :math:`u_c(k)` [m/s^2].
        f_hat : float
            Computed load disturbance :math:`\hat f_d(k)` [N.m].
        """
        d_hat, v_hat = self.d_hat, self.v_hat
        if self.feedforward:
            u_ff = self.ff_v * v_ref + self.ff_a * uc + self.ff_f * f_hat
        else:
            u_ff = 0.0
        u = self.k1 * (d_ref - d_hat) + self.k2 * (v_ref - v_hat) + u_ff
        u_max = self.u_max
        if u > u_max:
            u = u_max
        elif u < -u_max:
            u = -u_max
        innovation = d_meas - d_hat
        # s_hat(k+1) = A s_hat + B u + W_d f_hat + L (d_meas - C s_hat), W_d = [0, -bd1]^T
        self.d_hat = d_hat + self.T_s * v_hat + self.l1 * innovation
        self.v_hat = self.a1 * v_hat + self.b1 * u - self.bd1 * f_hat + self.l2 * innovation
        self.u = u
        self.u_ff = u_ff
        return u


class SwingObserver:
    r"""High-gain observer (29)-(30) of one swing angle: :math:`\hat\xi = [\hat\theta, \hat{\dot\theta}]^T`.

    Parameters
    ----------
    T_s : float
        Sampling time [s].
    l1_theta, l2_theta : float
        Observer gain :math:`L_O = [l_{1\theta}, l_{2\theta}]^T` [-, 1/s].

    Attributes
    ----------
    theta_hat, omega_hat : float
        :math:`\hat\xi(k)` before :meth:`update`, :math:`\hat\xi(k+1)` after [rad, rad/s].
    """

    __slots__ = ("T_s", "l1", "l2", "theta_hat", "omega_hat")

    def __init__(self, T_s: float, l1_theta: float, l2_theta: float):
        self.T_s, self.l1, self.l2 = T_s, l1_theta, l2_theta
        self.theta_hat = 0.0
        self.omega_hat = 0.0

    def start(self, theta_meas: float) -> None:
        r"""Observer start at k = 0: :math:`\hat\xi(0) = [\theta_{meas}(0), 0]^T`."""
        self.theta_hat = theta_meas
        self.omega_hat = 0.0

    def update(self, theta_meas: float) -> None:
        r""":math:`\hat\xi(k+1) = A_O \hat\xi(k) + L_O (\theta_{meas}(k) - C_O \hat\xi(k))`.

        Parameters
        ----------
        theta_meas : float
            Measured swing angle :math:`\theta_{meas}(k)` [rad].
        """
        theta_hat, omega_hat = self.theta_hat, self.omega_hat
        innovation = theta_meas - theta_hat
        self.theta_hat = theta_hat + self.T_s * omega_hat + self.l1 * innovation
        self.omega_hat = omega_hat + self.l2 * innovation
