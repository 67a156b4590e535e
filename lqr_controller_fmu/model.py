r"""Gain-scheduled discrete LQR anti-sway controller, pure core (numpy and scipy run at start-up only).

Per trolley axis :math:`i \in \{x, y\}`, at every sample k:

1. **Swing observer** -- the controller's own swing estimate from :math:`\theta_{meas}` alone: a
   tracker of the encoder angle on the kinematic model :math:`\theta(k+1) = \theta + T_s\omega`,
   :math:`\omega(k+1) = \omega`, in *current-estimate* form (the estimate of sample k uses the
   reading of sample k, so the LQR acts without a sample of delay):

   .. math::  \epsilon = \theta_{meas}(k) - \hat\theta^-(k),\quad
              \hat\theta(k) = \hat\theta^- + (1 - p^2)\,\epsilon,\quad
              \hat\omega(k) = \hat\omega^- + \frac{(1 - p)^2}{T_s}\,\epsilon,\quad
              \hat\theta^-(k+1) = \hat\theta + T_s\hat\omega,\ \hat\omega^-(k+1) = \hat\omega

   whose error dynamics have the double pole p (``swing_pole``; 0.5 gives the paper's Table 3
   observer, l1 = 1, l2 = 25 1/s, as a predictor).  It knows nothing of the rope length or the
   load, so a wrong model (mass, pendulum length) cannot bias it.  The outputs
   ``theta_*_est``, ``omega_*_est`` are its predictions for :math:`t_{k+1}`, as the contract asks.
2. **LQR**: with the drive observer's prediction :math:`\hat d, \hat v` (step 4) and the gain
   :math:`K(l_{meas}) = [k_d, k_v, k_\theta, k_\omega]` interpolated in the gain table (``design``),

   .. math::  u_{fb} = -k_d(\hat d - d_{ref}) - k_v(\hat v - v_{ref}) - k_\theta(\hat\theta - \theta_{ref})
                       - k_\omega\hat\omega,\qquad \theta_{ref} = -u_c/g

   where :math:`\theta_{ref}` is the quasi-static lean of the load under the commanded
   acceleration (``quasi_static_swing``; 0 when false): the load leaning into a blend is what
   the move needs, not a swing to damp, and an LQR regulating it to 0 would fight the move
   (it lags the reference by millimetres).  What the LQR damps is the oscillation about it.
3. **Voltage**: :math:`u = \mathrm{sat}_{u_{max}}(u_{ff} + u_{fb})` with the paper's feedforward (27)
   with only the Coulomb friction as its disturbance (the rope's pull is in the LQR's model),

   .. math::  u_{ff} = \frac{(1 - a_1)\,v_{ref} + T_s u_c + b_{d1} f_{cf}}{b_1},\qquad
              f_{cf} = \alpha_1, -\alpha_2\ \text{by the sign of}\ v_{ref}

   (:func:`cranefmi.drive.coulomb`).

   At rest (:math:`v_{ref} = 0`) the reference gives no sign, and a stuck trolley cannot damp
   the swing that the end of a move leaves: there, while the swing amplitude estimate
   :math:`\sqrt{\hat\theta^2 + \hat\omega^2 l/g}` reaches ``rest_swing`` (0.003 rad, two counts of
   the angle encoder), :math:`f_{cf} = \rho\,\alpha_{1|2}` with :math:`\rho =
   \mathrm{sat}_1(u_{fb}/\delta)`, the sign of the feedback ramped over :math:`\pm\delta`
   (``rest_friction_band``; 0 turns it off).  Below it the encoder can hardly tell a swing from
   its own quantization (one count, 0.088 deg, is 1.4 V of swing feedback), and a trolley freed
   from its stiction would chase the counts in a stick-slip limit cycle.  ``feedforward`` false
   gives :math:`u_{ff} = 0`.
4. **Drive observer** (the paper's (23) with the linearized load): :math:`\hat s = [\hat d, \hat v]`,

   .. math::  \hat s(k+1) = A\hat s(k) + B u(k) + W_d \hat f(k) + L(d_{meas}(k) - \hat d(k)),\qquad
              \hat f = f_{cf} - r m g\,\theta_{meas}

   (the paper's ZOH drive model :math:`A = [[1, T_s], [0, a_1]]`, :math:`B = [0, b_1]^T`,
   :math:`W_d = [0, -b_{d1}]^T`, :func:`cranefmi.drive.zoh`, and its Table 3 gains :math:`L`).

The design checks the closed loop of the linearized axis with the LQR *and these observers*
(``design.observer_loop``), not only :math:`\Phi - \Gamma K`: the observers are not a full-order
Kalman filter of the LQR's model, so the separation principle does not make that loop stable
by itself (too small an ``r_u`` makes it unstable at the long ropes).

The hoist is the paper's loop, eqs. (22), (23), (27): observer, state feedback
:math:`K_l = [k_{1l}, k_{2l}]` of Table 3 and the computed-torque feedforward with
:math:`\hat f_{dl} = r_l F_l + f_{cfl}` of (14)-(15), evaluated with the measured angles, the
swing observer's rates and the commanded accelerations.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

from cranefmi.drive import coulomb, zoh
from cranefmi.errors import ModelError
from cranefmi.rig import RigParameters
from cranefmi.sampling import SampleClock, samples_in
from cranefmi.variables import TableParameters

# imported here, not when the design runs: an FMU's package folder may be gone by then (a host
# that unpacked an earlier instance of the FMU and removed its files after freeing it)
from .design import DesignError, Drive, gain_table, interpolate, weight_matrices
from .variables import INPUTS, VARIABLES

_sin, _cos, _isfinite = math.sin, math.cos, math.isfinite

AXES = ("x", "y", "l")
TROLLEY_AXES = ("x", "y")


class LqrError(ModelError):
    """The controller refuses a parameter set, a step size or an input; the message says why
    (a ``cranefmi.errors.ModelError``: the slave turns it into fmi2Error)."""


@dataclass
class LqrParameters(RigParameters, TableParameters):
    """Everything the controller is configured with; defaults in ``variables.py``."""

    T_s: float
    feedforward: bool
    q_d: float
    q_v: float
    q_theta: float
    q_omega: float
    q_d_theta: float
    r_u: float
    l_min: float
    l_max: float
    n_grid: int
    quasi_static_swing: bool
    rest_friction_band: float
    rest_swing: float
    swing_pole: float
    l1_x: float
    l2_x: float
    l1_y: float
    l2_y: float
    k1_l: float
    k2_l: float
    l1_l: float
    l2_l: float

    TABLE = VARIABLES
    KIND = "LQR controller"

    def drive(self, axis: str, name: str) -> float:
        """Per-axis parameter: ``drive("x", "J_e")`` -> ``J_ex``, ``drive("x", "l1")`` -> ``l1_x``."""
        return getattr(self, f"{name}{axis}" if name in ("J_e", "B_e", "K_e", "r_g", "R_p") else f"{name}_{axis}")


def swing_gains(pole: float, T_s: float) -> tuple:
    """(m_theta, m_omega) of the swing observer with the double pole ``pole``."""
    return 1.0 - pole * pole, (1.0 - pole) ** 2 / T_s


def design(p: LqrParameters) -> dict:
    """Check the parameters and design the gain tables: {axis: design.GainTable}.

    Raises
    ------
    LqrError
        Weights that are not positive (semi)definite, a gain table range or size that is not
        one, a swing pole outside [0, 1), a negative friction band, a closed loop that is not
        stable.
    """
    if not (_isfinite(p.swing_pole) and 0.0 <= p.swing_pole < 1.0):
        raise LqrError(f"swing_pole = {p.swing_pole!r}: the swing observer's double pole must be in [0, 1) "
                       "(0 dead-beat, closer to 1 slower)")
    if not (_isfinite(p.rest_friction_band) and p.rest_friction_band >= 0.0):
        raise LqrError(f"rest_friction_band = {p.rest_friction_band!r} V must be a finite voltage >= 0 (0: off)")
    if not (_isfinite(p.rest_swing) and p.rest_swing >= 0.0):
        raise LqrError(f"rest_swing = {p.rest_swing!r} rad must be a finite angle >= 0")
    try:
        Q, R = weight_matrices(p.q_d, p.q_v, p.q_theta, p.q_omega, p.q_d_theta, p.r_u)
        tables = {}
        for axis in TROLLEY_AXES:
            drive = Drive(J_e=p.drive(axis, "J_e"), B_e=p.drive(axis, "B_e"), K_e=p.drive(axis, "K_e"),
                          r=p.drive(axis, "r_g") * p.drive(axis, "R_p"), m=p.m, g=p.g)
            tables[axis] = gain_table(drive, p.T_s, Q, R, p.l_min, p.l_max, int(p.n_grid), axis,
                                      observer=(p.drive(axis, "l1"), p.drive(axis, "l2"),
                                                *swing_gains(p.swing_pole, p.T_s)))
    except DesignError as err:
        raise LqrError(str(err)) from None
    return tables


class _Axis:
    """Swing observer, LQR and drive observer of one trolley axis (plain floats)."""

    __slots__ = ("T", "a1", "b1", "bd1", "alpha1", "alpha2", "rmg", "l1", "l2", "m_theta", "m_omega",
                 "lengths", "gains", "inv_g", "quasi_static", "band", "rest_swing2", "feedforward", "u_max",
                 "d_hat", "v_hat", "theta_hat", "omega_hat", "u", "u_ff", "k")

    def __init__(self, p: LqrParameters, axis: str, table, T: float):
        z = zoh(p.drive(axis, "J_e"), p.drive(axis, "B_e"), p.drive(axis, "K_e"), T)
        self.T, self.a1, self.b1, self.bd1 = T, z.a1, z.b1, z.bd1
        self.alpha1, self.alpha2 = p.drive(axis, "alpha1"), p.drive(axis, "alpha2")
        self.rmg = p.drive(axis, "r_g") * p.drive(axis, "R_p") * p.m * p.g
        self.l1, self.l2 = p.drive(axis, "l1"), p.drive(axis, "l2")
        self.m_theta, self.m_omega = swing_gains(p.swing_pole, T)
        self.lengths, self.gains = table.lengths, table.gains
        self.inv_g = 1.0 / p.g
        self.quasi_static, self.band = bool(p.quasi_static_swing), float(p.rest_friction_band)
        self.rest_swing2 = float(p.rest_swing) ** 2
        self.feedforward, self.u_max = bool(p.feedforward), float(p.u_max)
        self.d_hat = self.v_hat = self.theta_hat = self.omega_hat = 0.0
        self.u = self.u_ff = 0.0
        self.k = table.gains[0]

    def start(self, d_meas: float, theta_meas: float, l_meas: float) -> None:
        self.d_hat, self.v_hat = d_meas, 0.0
        self.theta_hat, self.omega_hat = theta_meas, 0.0
        self.k = interpolate(self.lengths, self.gains, l_meas)

    def update(self, d_meas, theta_meas, l_meas, d_ref, v_ref, uc) -> None:
        T = self.T
        # 1. swing observer: current estimate from this sample's reading, then the prediction
        eps = theta_meas - self.theta_hat
        theta = self.theta_hat + self.m_theta * eps
        omega = self.omega_hat + self.m_omega * eps
        self.theta_hat = theta + T * omega
        self.omega_hat = omega
        # 2. LQR on the drive observer's prediction and the swing estimate
        k_d, k_v, k_t, k_w = self.k = interpolate(self.lengths, self.gains, l_meas)
        d_hat, v_hat = self.d_hat, self.v_hat
        theta_ref = -uc * self.inv_g if self.quasi_static else 0.0
        u_fb = -(k_d * (d_hat - d_ref) + k_v * (v_hat - v_ref) + k_t * (theta - theta_ref) + k_w * omega)
        # 3. feedforward with the friction of the reference's direction (15), at rest of the feedback's
        f_cf = coulomb(v_ref, self.alpha1, self.alpha2)
        if v_ref == 0.0 and self.band > 0.0 and theta * theta + omega * omega * l_meas * self.inv_g >= self.rest_swing2:
            rho = u_fb / self.band
            f_cf = (rho if rho < 1.0 else 1.0) * self.alpha1 if rho > 0.0 else (rho if rho > -1.0 else -1.0) * self.alpha2
        u_ff = ((1.0 - self.a1) * v_ref + T * uc + self.bd1 * f_cf) / self.b1 if self.feedforward else 0.0
        u = u_ff + u_fb
        um = self.u_max
        u = um if u > um else (-um if u < -um else u)
        # 4. drive observer, the rope's pull r*m*g*theta in its disturbance
        innovation = d_meas - d_hat
        self.d_hat = d_hat + T * v_hat + self.l1 * innovation
        self.v_hat = self.a1 * v_hat + self.b1 * u - self.bd1 * (f_cf - self.rmg * theta_meas) + self.l2 * innovation
        self.u, self.u_ff = u, u_ff


class _Hoist:
    """The paper's hoist loop: observer (23), state feedback (22), feedforward (27) with (14)-(15)."""

    __slots__ = ("T", "a1", "b1", "bd1", "alpha1", "alpha2", "r", "m", "g", "k1", "k2", "l1", "l2",
                 "feedforward", "u_max", "d_hat", "v_hat", "u", "u_ff")

    def __init__(self, p: LqrParameters, T: float):
        z = zoh(p.J_el, p.B_el, p.K_el, T)
        self.T, self.a1, self.b1, self.bd1 = T, z.a1, z.b1, z.bd1
        self.alpha1, self.alpha2 = p.alpha1_l, p.alpha2_l
        self.r, self.m, self.g = p.r_gl * p.R_pl, float(p.m), float(p.g)
        self.k1, self.k2, self.l1, self.l2 = p.k1_l, p.k2_l, p.l1_l, p.l2_l
        self.feedforward, self.u_max = bool(p.feedforward), float(p.u_max)
        self.d_hat = self.v_hat = self.u = self.u_ff = 0.0

    def start(self, l_meas: float) -> None:
        self.d_hat, self.v_hat = l_meas, 0.0

    def update(self, l_meas, theta_x, theta_y, omega_x, omega_y, l_ref, v_ref, uc, acc_x, acc_y) -> None:
        T = self.T
        Sx, Cx, Sy, Cy = _sin(theta_x), _cos(theta_x), _sin(theta_y), _cos(theta_y)
        F_l = self.m * (uc + Sx * Cy * acc_x + Sy * acc_y - l_meas * Cy * Cy * omega_x * omega_x
                        - l_meas * omega_y * omega_y - self.g * Cx * Cy)
        f_hat = self.r * F_l + coulomb(v_ref, self.alpha1, self.alpha2)
        d_hat, v_hat = self.d_hat, self.v_hat
        u_ff = ((1.0 - self.a1) * v_ref + T * uc + self.bd1 * f_hat) / self.b1 if self.feedforward else 0.0
        u = self.k1 * (l_ref - d_hat) + self.k2 * (v_ref - v_hat) + u_ff
        um = self.u_max
        u = um if u > um else (-um if u < -um else u)
        innovation = l_meas - d_hat
        self.d_hat = d_hat + T * v_hat + self.l1 * innovation
        self.v_hat = self.a1 * v_hat + self.b1 * u - self.bd1 * f_hat + self.l2 * innovation
        self.u, self.u_ff = u, u_ff


class LqrController:
    """The controller of both trolley axes (LQR) and the hoist (the paper's loop).

    Parameters
    ----------
    params : LqrParameters
    t0 : float
        Start time [s]: the origin of the sampling grid (:attr:`clock`).

    Raises
    ------
    LqrError
        When the design refuses the parameters (:func:`design`).

    Notes
    -----
    :meth:`sample` is one sampling instant k, its inputs in the order of ``variables.INPUTS``.
    The first sample starts the observers from the measurements (at rest).
    """

    def __init__(self, params: LqrParameters, t0: float = 0.0):
        self.p = params
        self.tables = design(params)
        self.T_s = T = float(params.T_s)
        self.x = _Axis(params, "x", self.tables["x"], T)
        self.y = _Axis(params, "y", self.tables["y"], T)
        self.hoist = _Hoist(params, T)
        self.started = False
        self.samples = 0
        self.clock = SampleClock(T, t0, LqrError, "the controller")

    # -- life cycle ---------------------------------------------------------------------------------
    def start(self, inputs: Sequence[float]) -> None:
        """Observers at k = 0: positions and angles from the measurements, rates 0 (at rest)."""
        self._check(inputs)
        x, y, l, tx, ty = inputs[:5]
        self.x.start(x, tx, l)
        self.y.start(y, ty, l)
        self.hoist.start(l)

    def samples_in(self, h: float) -> int:
        """Number n of samples in a communication step h = n T_s [s]; refuse anything else."""
        return samples_in(h, self.T_s, LqrError, "a discrete controller")

    def step(self, h: float, inputs: Sequence[float]) -> None:
        """Communication step h = n T_s from a sample point: n samples with the inputs held."""
        n = self.samples_in(h)
        self._run(n, inputs)
        self.clock.run(n)

    def step_at(self, t: float, h: float, inputs: Sequence[float]) -> None:
        """Communication step (t, t + h], any h > 0: the samples whose grid points fall in it, with
        the inputs held at their values at t; none: the outputs hold (``cranefmi.sampling.SampleClock``)."""
        total = sum(inputs, 0.0)
        if total - total != 0.0:        # a non-finite input is refused before the clock moves
            self._check(inputs)
        self._run(self.clock.advance(t, h), inputs)

    def _run(self, n: int, inputs: Sequence[float]) -> None:
        sample = self.sample
        for _ in range(n):
            sample(*inputs)

    @staticmethod
    def _check(inputs: Sequence[float]) -> None:
        bad = [f"{name} = {value!r}" for name, value in zip(INPUTS, inputs) if not _isfinite(value)]
        if bad:
            raise LqrError("non-finite input refused: " + ", ".join(bad))

    # -- one sample ----------------------------------------------------------------------------------
    def sample(self, x_meas: float, y_meas: float, l_meas: float, theta_x_meas: float, theta_y_meas: float,
               x_ref: float, v_x_ref: float, y_ref: float, v_y_ref: float, l_ref: float, v_l_ref: float,
               a_x_cmd: float, a_y_cmd: float, a_l_cmd: float) -> None:
        """One sampling instant k: u(k) of every axis; the observers advance to k+1."""
        # 0*v is 0 for a finite v and NaN for NaN or +-inf: one comparison checks all 14 inputs
        if (0.0 * x_meas + 0.0 * y_meas + 0.0 * l_meas + 0.0 * theta_x_meas + 0.0 * theta_y_meas
                + 0.0 * x_ref + 0.0 * v_x_ref + 0.0 * y_ref + 0.0 * v_y_ref + 0.0 * l_ref + 0.0 * v_l_ref
                + 0.0 * a_x_cmd + 0.0 * a_y_cmd + 0.0 * a_l_cmd) != 0.0:
            self._check((x_meas, y_meas, l_meas, theta_x_meas, theta_y_meas, x_ref, v_x_ref, y_ref, v_y_ref,
                         l_ref, v_l_ref, a_x_cmd, a_y_cmd, a_l_cmd))
        ax, ay = self.x, self.y
        if not self.started:
            self.start((x_meas, y_meas, l_meas, theta_x_meas, theta_y_meas))
            self.started = True
        ax.update(x_meas, theta_x_meas, l_meas, x_ref, v_x_ref, a_x_cmd)
        ay.update(y_meas, theta_y_meas, l_meas, y_ref, v_y_ref, a_y_cmd)
        # the hoist's computed torque uses the rates estimated from this sample's readings
        self.hoist.update(l_meas, theta_x_meas, theta_y_meas, ax.omega_hat, ay.omega_hat, l_ref, v_l_ref,
                          a_l_cmd, a_x_cmd, a_y_cmd)
        self.samples += 1
        out = self.outputs()
        total = sum(out)
        if total - total != 0.0:       # finite inputs can still overflow (absurd magnitudes)
            raise LqrError(f"sample {self.samples - 1}: the controller state is no longer finite (outputs {out})")

    # -- outputs ------------------------------------------------------------------------------------
    def outputs(self) -> tuple:
        """All outputs in the order of ``variables.OUTPUTS``."""
        ax, ay, hl = self.x, self.y, self.hoist
        return (ax.u, ay.u, hl.u,
                ax.theta_hat, ax.omega_hat, ay.theta_hat, ay.omega_hat,
                ax.d_hat, ax.v_hat, ay.d_hat, ay.v_hat, hl.d_hat, hl.v_hat,
                ax.u_ff, ay.u_ff, hl.u_ff,
                ax.k[0], ax.k[1], ay.k[0], ay.k[1])
