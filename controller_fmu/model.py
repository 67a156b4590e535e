r"""Discrete-time crane controller of Khatamianfar & Savkin (2019), pure core.

Per axis :math:`i \in \{x, y, l\}` (the paper's eqs. 16-30), with state :math:`s = [d, v]^T`:

.. math::
    a_1 = e^{-B_e T_s/J_e},\quad b_1 = \frac{K_e}{B_e}(1 - a_1),\quad b_{d1} = \frac{1}{B_e}(1 - a_1)

    A = \begin{bmatrix}1 & T_s\\ 0 & a_1\end{bmatrix},\ B = \begin{bmatrix}0\\ b_1\end{bmatrix},\
    W_d = \begin{bmatrix}0\\ -b_{d1}\end{bmatrix},\ C = [1\ 0]

    u(k) = \mathrm{sat}_{u_{max}}\big(K (s_{ref}(k) - \hat s(k)) + u_{ff}(k)\big)            \quad (22)

    \hat s(k+1) = A \hat s(k) + B u(k) + W_d \hat f_d(k) + L (d_{meas}(k) - C \hat s(k))        \quad (23)

    u_{ff}(k) = \frac{1 - a_1}{b_1} v_{ref}(k) + \frac{T_s}{b_1} u_c(k) + \frac{b_{d1}}{b_1} \hat f_d(k)  \quad (27)

and per swing axis :math:`j \in \{x, y\}` the high-gain observer

.. math::
    \hat\xi(k+1) = A_O \hat\xi(k) + L_O (\theta_{meas,j}(k) - C_O \hat\xi(k)),\quad
    A_O = \begin{bmatrix}1 & T_s\\ 0 & 1\end{bmatrix},\ C_O = [1\ 0]      \quad (29)

The computed load disturbance :math:`\hat f_d = r\,F + f_{cf}` of (12)-(15) is evaluated
with the measured angles, the swing observer's rates :math:`\hat{\dot\theta}(k)`, the
measured rope length, the commanded accelerations :math:`u_c` as :math:`\ddot x, \ddot y,
\ddot l` and the friction sign of the reference velocity.

Everything that runs per sample is plain float arithmetic; numpy is used once, for the
start-up stability checks.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

from cranefmi.variables import TableParameters
from .variables import INPUTS, VARIABLES

_sin, _cos, _exp, _expm1, _isfinite = math.sin, math.cos, math.exp, math.expm1, math.isfinite

#: relative tolerance of "h is a whole multiple of T_s"
STEP_MULTIPLE_RTOL = 1e-9
#: largest number of samples of one doStep (an absurd step size is refused, not run for hours)
MAX_SAMPLES_PER_STEP = 1_000_000

AXES = ("x", "y", "l")
SWING_AXES = ("x", "y")


class ControllerError(Exception):
    """The controller refuses a parameter set, a step size or an input; the message says why."""


@dataclass
class ControllerParameters(TableParameters):
    """Everything the controller is configured with; defaults are the paper's (``variables.py``).

    Per drive axis i in {x, y, l}: the assumed model ``J_ei`` [kg.m], ``B_ei`` [kg.m/s],
    ``r_gi`` [-], ``R_pi`` [m], ``K_ei`` [N.m/V], ``alpha1_i``, ``alpha2_i`` [N.m] and the gains
    ``k1_i`` [V/m], ``k2_i`` [V.s/m], ``l1_i`` [-], ``l2_i`` [1/s]; per swing axis j in {x, y}
    ``l1_theta_j`` [-], ``l2_theta_j`` [1/s]; sampling time ``T_s`` [s], assumed load mass ``m``
    [kg], ``g`` [m/s^2], drive limit ``u_max`` [V], ``feedforward`` switch.
    """

    T_s: float
    J_ex: float; B_ex: float; r_gx: float; R_px: float; K_ex: float; alpha1_x: float; alpha2_x: float
    J_ey: float; B_ey: float; r_gy: float; R_py: float; K_ey: float; alpha1_y: float; alpha2_y: float
    J_el: float; B_el: float; r_gl: float; R_pl: float; K_el: float; alpha1_l: float; alpha2_l: float
    k1_x: float; k2_x: float; l1_x: float; l2_x: float
    k1_y: float; k2_y: float; l1_y: float; l2_y: float
    k1_l: float; k2_l: float; l1_l: float; l2_l: float
    l1_theta_x: float; l2_theta_x: float
    l1_theta_y: float; l2_theta_y: float
    m: float; g: float; u_max: float; feedforward: bool

    TABLE = VARIABLES
    KIND = "controller"

    def axis(self, name: str, axis: str):
        """Per-axis parameter, e.g. ``axis("J_e", "x")`` -> ``J_ex``, ``axis("k1", "x")`` -> ``k1_x``."""
        joined = f"{name}{axis}" if name in ("J_e", "B_e", "K_e", "r_g", "R_p") else f"{name}_{axis}"
        return getattr(self, joined)


# ------------------------------------------------------------------------------------------------
# design: ZOH model, feedforward gains, reference model
# ------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class AxisDesign:
    r"""Discrete model and gains of one drive axis.

    Attributes
    ----------
    T_s : float
        Sampling time [s].
    a1, b1, bd1 : float
        ZOH of :math:`J_e \ddot d + B_e \dot d = K_e u - f_d`: :math:`a_1 = e^{-B_e T_s/J_e}` [-],
        :math:`b_1 = (K_e/B_e)(1-a_1)` [m/s/V], :math:`b_{d1} = (1-a_1)/B_e` [m/s/(N.m)].
    k1, k2 : float
        Feedback gain :math:`K = [k_1, k_2]` [V/m, V.s/m].
    l1, l2 : float
        Observer gain :math:`L = [l_1, l_2]^T` [-, 1/s].
    """

    T_s: float
    a1: float
    b1: float
    bd1: float
    k1: float
    k2: float
    l1: float
    l2: float

    @classmethod
    def from_physical(cls, J_e: float, B_e: float, K_e: float, T_s: float,
                      k1: float, k2: float, l1: float, l2: float) -> "AxisDesign":
        r"""ZOH of the drive (eqs. 16-21) with the gains attached.

        :math:`1 - a_1 = -\mathrm{expm1}(-B_e T_s/J_e)` keeps full precision for small
        :math:`B_e T_s/J_e`, and :math:`(1 - a_1)/B_e \to T_s/J_e` covers :math:`B_e = 0`.
        """
        x = B_e * T_s / J_e
        one_minus_a1 = -_expm1(-x)
        # (1 - a1)/B_e = (T_s/J_e) * (1 - e^-x)/x, which tends to T_s/J_e as B_e -> 0
        bd1 = one_minus_a1 / B_e if B_e > 0.0 else T_s / J_e
        return cls(T_s=T_s, a1=_exp(-x), b1=K_e * bd1, bd1=bd1, k1=k1, k2=k2, l1=l1, l2=l2)

    # matrices of the paper, as nested tuples (rows)
    @property
    def A(self):
        return ((1.0, self.T_s), (0.0, self.a1))

    @property
    def B(self):
        return ((0.0,), (self.b1,))

    @property
    def W_d(self):
        return ((0.0,), (-self.bd1,))

    @property
    def C(self):
        return ((1.0, 0.0),)

    @property
    def K(self):
        return ((self.k1, self.k2),)

    @property
    def L(self):
        return ((self.l1,), (self.l2,))

    @property
    def A_m(self):
        """Reference model (24)-(25): d_ref(k+1) = d_ref + T_s v_ref, v_ref(k+1) = v_ref + T_s uc."""
        return ((1.0, self.T_s), (0.0, 1.0))

    @property
    def B_m(self):
        return ((0.0,), (self.T_s,))

    @property
    def Phi_ff(self):
        """Feedforward gain on s_ref, [0, (1 - a1)/b1] [V.s/m] (eq. 28)."""
        return ((0.0, self.ff_velocity),)

    @property
    def Gamma_ff(self):
        """Feedforward gain on uc, T_s/b1 [V.s2/m] (eq. 28)."""
        return self.ff_acceleration

    @property
    def Lambda_ff(self):
        """Feedforward gain on f_d_hat, bd1/b1 [V/(N.m)] (eq. 28)."""
        return self.ff_disturbance

    @property
    def ff_velocity(self) -> float:
        return (1.0 - self.a1) / self.b1

    @property
    def ff_acceleration(self) -> float:
        return self.T_s / self.b1

    @property
    def ff_disturbance(self) -> float:
        return self.bd1 / self.b1


def axis_designs(p: ControllerParameters) -> dict[str, AxisDesign]:
    """The three drive designs of a parameter set."""
    return {a: AxisDesign.from_physical(p.axis("J_e", a), p.axis("B_e", a), p.axis("K_e", a), p.T_s,
                                        p.axis("k1", a), p.axis("k2", a), p.axis("l1", a), p.axis("l2", a))
            for a in AXES}


# ------------------------------------------------------------------------------------------------
# start-up checks (numpy, once)
# ------------------------------------------------------------------------------------------------
def closed_loop_matrices(design: AxisDesign) -> dict:
    """``{"A-B*K": ..., "A-L*C": ..., "A-B*K-L*C": ...}`` as numpy arrays (2x2)."""
    import numpy as np

    A, B, C = np.array(design.A), np.array(design.B), np.array(design.C)
    K, L = np.array(design.K), np.array(design.L)
    return {"A-B*K": A - B @ K, "A-L*C": A - L @ C, "A-B*K-L*C": A - B @ K - L @ C}


def swing_observer_matrix(T_s: float, l1_theta: float, l2_theta: float):
    """A_O - L_O C_O of (29) as a numpy array (2x2)."""
    import numpy as np

    return np.array([[1.0 - l1_theta, T_s], [-l2_theta, 1.0]])


def stability_problems(p: ControllerParameters) -> list[str]:
    """Every matrix of the design whose spectral radius is >= 1, as messages.

    The tracking error e and the estimation error e_hat obey
    ``[e; e_hat](k+1) = [[A-BK, .], [0, A-LC]] [e; e_hat](k) + ...`` (paper section 4.2), and
    the controller itself (observer + feedback, input d_meas) has the matrix A-BK-LC; all
    three must be Schur.  The swing observer's error obeys ``A_O - L_O C_O``.
    """
    import numpy as np

    problems = []

    def check(where: str, label: str, matrix):
        if not np.isfinite(matrix).all():   # eigvals would raise; a design beyond the floats
            problems.append(f"{where}: {label} is not finite ({matrix.tolist()})")
            return
        eig = np.linalg.eigvals(matrix)
        worst = eig[int(np.argmax(np.abs(eig)))]
        radius = float(abs(worst))
        if not radius < 1.0:   # also catches NaN
            problems.append(f"{where}: {label} has spectral radius {radius:.6g} >= 1 "
                            f"(eigenvalue {complex(worst):.6g})")

    for axis, design in axis_designs(p).items():
        for label, matrix in closed_loop_matrices(design).items():
            check(f"axis {axis}", label, matrix)
    for axis in SWING_AXES:
        check(f"swing observer theta_{axis}", "A_O-L_O*C_O",
              swing_observer_matrix(p.T_s, p.axis("l1_theta", axis), p.axis("l2_theta", axis)))
    return problems


# ------------------------------------------------------------------------------------------------
# computed load disturbance (eqs. 12-15)
# ------------------------------------------------------------------------------------------------
def load_forces(theta_x: float, theta_y: float, omega_x: float, omega_y: float, l: float,
                acc_x: float, acc_y: float, acc_l: float, m: float, g: float):
    r"""Load parts :math:`F_x, F_y, F_l` [N] with the swing accelerations eliminated (12)-(14).

    .. math::
        F_x &= m\,(S_x^2 C_y^2 \ddot x + S_x S_y C_y \ddot y + S_x C_y \ddot l
               - l S_x C_y^3 \dot\theta_x^2 - l S_x C_y \dot\theta_y^2 - g S_x C_x C_y^2)\\
        F_y &= m\,(S_y^2 \ddot y + C_y S_x S_y \ddot x + S_y \ddot l
               - l S_y C_y^2 \dot\theta_x^2 - l S_y \dot\theta_y^2 - g C_y C_x S_y)\\
        F_l &= m\,(\ddot l + S_x C_y \ddot x + S_y \ddot y
               - l C_y^2 \dot\theta_x^2 - l \dot\theta_y^2 - g C_x C_y)

    Parameters
    ----------
    theta_x, theta_y : float
        Swing angles [rad].
    omega_x, omega_y : float
        Swing rates [rad/s].
    l : float
        Rope length [m].
    acc_x, acc_y, acc_l : float
        Trolley and hoist accelerations [m/s^2].
    m, g : float
        Load mass [kg], gravity [m/s^2].
    """
    Sx, Cx, Sy, Cy = _sin(theta_x), _cos(theta_x), _sin(theta_y), _cos(theta_y)
    wx2, wy2 = omega_x * omega_x, omega_y * omega_y
    SxCy = Sx * Cy
    Cy2 = Cy * Cy
    # term by term as in the spec; the l' and theta_x'.theta_y' terms have cancelled
    Fx = m * (SxCy * SxCy * acc_x + Sx * Sy * Cy * acc_y + SxCy * acc_l
              - l * SxCy * Cy2 * wx2 - l * SxCy * wy2 - g * Sx * Cx * Cy2)
    Fy = m * (Sy * Sy * acc_y + Cy * Sx * Sy * acc_x + Sy * acc_l
              - l * Sy * Cy2 * wx2 - l * Sy * wy2 - g * Cy * Cx * Sy)
    Fl = m * (acc_l + SxCy * acc_x + Sy * acc_y - l * Cy2 * wx2 - l * wy2 - g * Cx * Cy)
    return Fx, Fy, Fl


def coulomb(v_ref: float, alpha1: float, alpha2: float) -> float:
    """Friction term f_cf [N.m] of (15) with the sign of the reference velocity; 0 at v_ref = 0."""
    if v_ref > 0.0:
        return alpha1
    if v_ref < 0.0:
        return -alpha2
    return 0.0


# ------------------------------------------------------------------------------------------------
# per-axis controller and swing observer (the per-sample path: plain floats)
# ------------------------------------------------------------------------------------------------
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

    __slots__ = ("design", "T_s", "a1", "b1", "bd1", "k1", "k2", "l1", "l2", "ff_v", "ff_a", "ff_f",
                 "u_max", "feedforward", "d_hat", "v_hat", "u", "u_ff")

    def __init__(self, design: AxisDesign, u_max: float, feedforward: bool):
        self.design = design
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
        """Observer start at k = 0: :math:`\\hat s(0) = [d_{meas}(0), 0]` (the rig starts at rest)."""
        self.d_hat = d_meas
        self.v_hat = 0.0

    def update(self, d_meas: float, d_ref: float, v_ref: float, uc: float, f_hat: float) -> float:
        """One sample k: return the applied u(k) [V] and advance the observer to k+1.

        Parameters
        ----------
        d_meas : float
            Measured position d_meas(k) [m]; it enters only the observer, so u(k) has no
            direct feed-through from it (ŝ(k) is a one-step prediction).
        d_ref, v_ref : float
            Reference s_ref(k) [m, m/s].
        uc : float
            Commanded reference acceleration uc(k) [m/s^2].
        f_hat : float
            Computed load disturbance f̂_d(k) [N.m].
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
    r"""High-gain observer (29)-(30) of one swing angle: :math:`\hat\xi = [\hat\theta, \hat{\dot\theta}]`.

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
        """Observer start at k = 0: :math:`\\hat\\xi(0) = [\\theta_{meas}(0), 0]`."""
        self.theta_hat = theta_meas
        self.omega_hat = 0.0

    def update(self, theta_meas: float) -> None:
        """ξ̂(k+1) = A_O ξ̂(k) + L_O (θ_meas(k) − C_O ξ̂(k))."""
        theta_hat, omega_hat = self.theta_hat, self.omega_hat
        innovation = theta_meas - theta_hat
        self.theta_hat = theta_hat + self.T_s * omega_hat + self.l1 * innovation
        self.omega_hat = omega_hat + self.l2 * innovation


# ------------------------------------------------------------------------------------------------
# the whole controller
# ------------------------------------------------------------------------------------------------
class ControllerModel:
    """The controller of all three axes and both swing angles.

    Parameters
    ----------
    params : ControllerParameters

    Raises
    ------
    ControllerError
        If any matrix of :func:`stability_problems` has a spectral radius >= 1.

    Notes
    -----
    :meth:`sample` is one sampling instant k.  Its inputs are, in the order of
    ``variables.INPUTS``: the measurements ``x_meas, y_meas, l_meas`` [m], ``theta_x_meas,
    theta_y_meas`` [rad] and the planner's ``x_ref, v_x_ref, y_ref, v_y_ref, l_ref, v_l_ref``
    [m, m/s] and ``a_x_cmd, a_y_cmd, a_l_cmd`` [m/s^2].  The first sample starts the
    observers from the measurements.
    """

    def __init__(self, params: ControllerParameters):
        problems = stability_problems(params)
        if problems:
            raise ControllerError("unstable design refused: " + "; ".join(problems))
        self.p = params
        p = params
        self.T_s = float(p.T_s)
        self.designs = axis_designs(p)
        self.axes = tuple(AxisController(self.designs[a], p.u_max, p.feedforward) for a in AXES)
        self.swing = tuple(SwingObserver(self.T_s, p.axis("l1_theta", a), p.axis("l2_theta", a))
                           for a in SWING_AXES)
        self.m, self.g = float(p.m), float(p.g)
        self.r = tuple(p.axis("r_g", a) * p.axis("R_p", a) for a in AXES)       # r_i = r_g R_p [m]
        self.alpha1 = tuple(p.axis("alpha1", a) for a in AXES)
        self.alpha2 = tuple(p.axis("alpha2", a) for a in AXES)
        self.f_hat = (0.0, 0.0, 0.0)
        self.started = False
        self.samples = 0

    # -- life cycle -------------------------------------------------------------------------------
    def prime(self, inputs: Sequence[float]) -> None:
        """Show, before the first sample, the estimates the observers will start from.

        The first :meth:`sample` starts them again from its own measurements, so a master
        that changes the inputs after initialization gets exactly the k = 0 start of the spec.
        """
        self._check_inputs(inputs)
        self._start(inputs)

    def _start(self, inputs: Sequence[float]) -> None:
        for i, axis in enumerate(self.axes):
            axis.start(inputs[i])
        self.swing[0].start(inputs[3])
        self.swing[1].start(inputs[4])

    def samples_in(self, h: float) -> int:
        """Number n of samples in a communication step h = n T_s [s]; refuse anything else."""
        T_s = self.T_s
        n = round(h / T_s) if _isfinite(h / T_s) else 0
        if n < 1 or abs(h - n * T_s) > STEP_MULTIPLE_RTOL * abs(h):
            raise ControllerError(
                f"step size h = {h!r} s is not a whole multiple of the sampling time T_s = {T_s!r} s "
                f"(h/T_s = {h / T_s:.12g}, relative tolerance {STEP_MULTIPLE_RTOL:g}); "
                "a discrete controller runs whole samples only")
        if n > MAX_SAMPLES_PER_STEP:
            raise ControllerError(f"step size h = {h!r} s is {n} samples of T_s = {T_s!r} s; "
                                  f"at most {MAX_SAMPLES_PER_STEP} per doStep")
        return n

    def step(self, h: float, inputs: Sequence[float]) -> None:
        """Communication step h = n T_s: n samples with the inputs held at their t_k values.

        The outputs afterwards are those of the last sample (u and the feedforward of
        sample k+n-1, the estimates predicted for t_k + h).
        """
        n = self.samples_in(h)
        sample = self.sample
        for _ in range(n):
            sample(*inputs)

    # -- one sample ---------------------------------------------------------------------------------
    def sample(self, x_meas, y_meas, l_meas, theta_x_meas, theta_y_meas,
               x_ref, v_x_ref, y_ref, v_y_ref, l_ref, v_l_ref, a_x_cmd, a_y_cmd, a_l_cmd) -> None:
        """One sampling instant k: u(k) of every axis; observers advance to k+1."""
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
            ax.start(x_meas)
            ay.start(y_meas)
            al.start(l_meas)
            sx.start(theta_x_meas)
            sy.start(theta_y_meas)
            self.started = True
        # f_d_hat(k): measured angles and rope length, the swing observer's rates xi_hat(k),
        # commanded accelerations for x'', y'', l'', friction sign of v_ref
        Fx, Fy, Fl = load_forces(theta_x_meas, theta_y_meas, sx.omega_hat, sy.omega_hat, l_meas,
                                 a_x_cmd, a_y_cmd, a_l_cmd, self.m, self.g)
        r, a1, a2 = self.r, self.alpha1, self.alpha2
        fx = r[0] * Fx + coulomb(v_x_ref, a1[0], a2[0])
        fy = r[1] * Fy + coulomb(v_y_ref, a1[1], a2[1])
        fl = r[2] * Fl + coulomb(v_l_ref, a1[2], a2[2])
        self.f_hat = (fx, fy, fl)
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

