r"""Design of the controller, computed once from its parameters (paper eqs. 16-30, section 4.2).

Per drive axis :math:`i \in \{x, y, l\}` the controller assumes the drive
:math:`J_e \ddot d + B_e \dot d = K_e u - f_d` (motor side, eqs. 7-9).  Its zero-order-hold
discretization at :math:`T_s` (eqs. 16-21; :math:`a_1, b_1, b_{d1}` of
:func:`cranefmi.drive.zoh`, which the LQR controller shares), with state :math:`s = [d, v]^T`, is

.. math::
    s(k+1) = A\,s(k) + B\,u(k) + W_d\,f_d(k),\qquad d(k) = C\,s(k)

    A = \begin{bmatrix}1 & T_s\\ 0 & a_1\end{bmatrix},\ B = \begin{bmatrix}0\\ b_1\end{bmatrix},\
    W_d = \begin{bmatrix}0\\ -b_{d1}\end{bmatrix},\ C = [1\ 0]

with the feedback gain :math:`K = [k_1, k_2]` of (22) and the observer gain
:math:`L = [l_1, l_2]^T` of (23).  The feedforward gains of (27)-(28),

.. math::
    \Phi_{ff} = \Big[0,\ \frac{1 - a_1}{b_1}\Big],\qquad \Gamma_{ff} = \frac{T_s}{b_1},\qquad
    \Lambda_{ff} = \frac{b_{d1}}{b_1},

solve :math:`A_m - B\Phi_{ff} = A`, :math:`B\Gamma_{ff} = B_m`, :math:`B\Lambda_{ff} = -W_d` for
the reference model (24)-(25), :math:`A_m = \begin{bmatrix}1 & T_s\\ 0 & 1\end{bmatrix}`,
:math:`B_m = [0, T_s]^T`: with :math:`\hat f_d = f_d` and :math:`\hat s = s` the plant follows
the reference exactly.

Stability (section 4.2): the tracking error :math:`e` and the estimation error
:math:`\tilde s` obey :math:`[e; \tilde s](k+1) = [[A - BK, -BK], [0, A - LC]]\,[e; \tilde s](k)
+ \dots`, and the controller itself (observer and feedback, input :math:`d_{meas}`) has the
matrix :math:`A - BK - LC`; all three must be Schur.  So must the error matrix
:math:`A_O - L_O C_O` of each swing observer (29),
:math:`A_O = \begin{bmatrix}1 & T_s\\ 0 & 1\end{bmatrix}`, :math:`L_O = [l_{1\theta}, l_{2\theta}]^T`,
:math:`C_O = [1\ 0]`.  A design that fails any check is refused (:func:`stable_axis_designs`).

numpy is imported by the checks only: nothing here runs per sample.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from cranefmi.drive import zoh
from cranefmi.errors import ModelError
from cranefmi.rig import RigParameters
from cranefmi.variables import TableParameters

from .variables import VARIABLES

if TYPE_CHECKING:
    import numpy

#: the drive axes and the swing axes, in the order of the variable table
AXES: tuple[str, ...] = ("x", "y", "l")
SWING_AXES: tuple[str, ...] = ("x", "y")

#: a matrix as a tuple of rows
Matrix = tuple[tuple[float, ...], ...]

class ControllerError(ModelError):
    """The controller refuses a parameter set, a step size or an input; the message says why."""


@dataclass
class ControllerParameters(RigParameters, TableParameters):
    """Everything the controller is configured with; defaults are the paper's (``variables.py``).

    Per drive axis i in {x, y, l}: the assumed model ``J_ei`` [kg.m], ``B_ei`` [kg.m/s],
    ``r_gi`` [-], ``R_pi`` [m], ``K_ei`` [N.m/V], ``alpha1_i``, ``alpha2_i`` [N.m] and the gains
    ``k1_i`` [V/m], ``k2_i`` [V.s/m], ``l1_i`` [-], ``l2_i`` [1/s]; per swing axis j in {x, y}
    ``l1_theta_j`` [-], ``l2_theta_j`` [1/s]; sampling time ``T_s`` [s], assumed load mass ``m``
    [kg], ``g`` [m/s^2], drive limit ``u_max`` [V], ``feedforward`` switch.
    """

    T_s: float
    k1_x: float
    k2_x: float
    l1_x: float
    l2_x: float
    k1_y: float
    k2_y: float
    l1_y: float
    l2_y: float
    k1_l: float
    k2_l: float
    l1_l: float
    l2_l: float
    l1_theta_x: float
    l2_theta_x: float
    l1_theta_y: float
    l2_theta_y: float
    feedforward: bool

    TABLE = VARIABLES
    KIND = "controller"

    def axis(self, name: str, axis: str) -> float:
        """Per-axis parameter, e.g. ``axis("J_e", "x")`` -> ``J_ex``, ``axis("k1", "x")`` -> ``k1_x``."""
        joined = f"{name}{axis}" if name in ("J_e", "B_e", "K_e", "r_g", "R_p") else f"{name}_{axis}"
        return getattr(self, joined)


@dataclass(frozen=True)
class AxisDesign:
    r"""Discrete model and gains of one drive axis.

    Attributes
    ----------
    T_s : float
        Sampling time [s].
    a1, b1, bd1 : float
        ZOH of :math:`J_e \ddot d + B_e \dot d = K_e u - f_d` (eqs. 16-21):
        :math:`a_1 = e^{-B_e T_s/J_e}` [-], :math:`b_1 = (K_e/B_e)(1-a_1)` [m/s/V],
        :math:`b_{d1} = (1-a_1)/B_e` [m/s/(N.m)].
    k1, k2 : float
        Feedback gain :math:`K = [k_1, k_2]` of (22) [V/m, V.s/m].
    l1, l2 : float
        Observer gain :math:`L = [l_1, l_2]^T` of (23) [-, 1/s].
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
                      k1: float, k2: float, l1: float, l2: float) -> AxisDesign:
        r"""ZOH of the drive (eqs. 16-21, :func:`cranefmi.drive.zoh`) with the gains attached.

        Parameters
        ----------
        J_e, B_e, K_e : float
            Assumed drive [kg.m, kg.m/s, N.m/V].
        T_s : float
            Sampling time [s].
        k1, k2, l1, l2 : float
            Feedback and observer gains [V/m, V.s/m, -, 1/s].
        """
        z = zoh(J_e, B_e, K_e, T_s)
        return cls(T_s=T_s, a1=z.a1, b1=z.b1, bd1=z.bd1, k1=k1, k2=k2, l1=l1, l2=l2)

    # -- the paper's matrices, for the stability checks ----------------------------------------------
    @property
    def A(self) -> Matrix:
        r""":math:`A = [[1, T_s], [0, a_1]]` (eq. 16)."""
        return ((1.0, self.T_s), (0.0, self.a1))

    @property
    def B(self) -> Matrix:
        r""":math:`B = [0, b_1]^T` (eq. 16)."""
        return ((0.0,), (self.b1,))

    @property
    def C(self) -> Matrix:
        r""":math:`C = [1, 0]`: the encoder measures the position."""
        return ((1.0, 0.0),)

    @property
    def K(self) -> Matrix:
        r""":math:`K = [k_1, k_2]` (eq. 22)."""
        return ((self.k1, self.k2),)

    @property
    def L(self) -> Matrix:
        r""":math:`L = [l_1, l_2]^T` (eq. 23)."""
        return ((self.l1,), (self.l2,))

    # -- feedforward gains (eqs. 27-28) ---------------------------------------------------------------
    @property
    def ff_velocity(self) -> float:
        r"""Gain on :math:`v_{ref}`, the nonzero entry of :math:`\Phi_{ff}`: :math:`(1 - a_1)/b_1` [V.s/m]."""
        return (1.0 - self.a1) / self.b1

    @property
    def ff_acceleration(self) -> float:
        r"""Gain on :math:`u_c`, :math:`\Gamma_{ff} = T_s/b_1` [V.s^2/m]."""
        return self.T_s / self.b1

    @property
    def ff_disturbance(self) -> float:
        r"""Gain on :math:`\hat f_d`, :math:`\Lambda_{ff} = b_{d1}/b_1` [V/(N.m)]."""
        return self.bd1 / self.b1


def axis_designs(p: ControllerParameters) -> dict[str, AxisDesign]:
    """The three drive designs of a parameter set, by axis."""
    return {a: AxisDesign.from_physical(p.axis("J_e", a), p.axis("B_e", a), p.axis("K_e", a), p.T_s,
                                        p.axis("k1", a), p.axis("k2", a), p.axis("l1", a), p.axis("l2", a))
            for a in AXES}


# ------------------------------------------------------------------------------------------------
# start-up checks (numpy, once)
# ------------------------------------------------------------------------------------------------
def closed_loop_matrices(design: AxisDesign) -> dict:
    r"""The matrices that must be Schur: :math:`A-BK`, :math:`A-LC`, :math:`A-BK-LC` (section 4.2).

    Returns
    -------
    dict of str -> numpy.ndarray
        ``{"A-B*K": ..., "A-L*C": ..., "A-B*K-L*C": ...}``, each 2x2.
    """
    import numpy as np

    A, B, C = np.array(design.A), np.array(design.B), np.array(design.C)
    K, L = np.array(design.K), np.array(design.L)
    return {"A-B*K": A - B @ K, "A-L*C": A - L @ C, "A-B*K-L*C": A - B @ K - L @ C}


def swing_observer_matrix(T_s: float, l1_theta: float, l2_theta: float) -> "numpy.ndarray":
    r"""Error matrix of the swing observer (29), :math:`A_O - L_O C_O = [[1 - l_{1\theta}, T_s], [-l_{2\theta}, 1]]`.

    Returns
    -------
    numpy.ndarray
        2x2.
    """
    import numpy as np

    return np.array([[1.0 - l1_theta, T_s], [-l2_theta, 1.0]])


def stability_problems(p: ControllerParameters) -> list[str]:
    """Every matrix of the design whose spectral radius is >= 1 (or not finite), as messages.

    Checks :func:`closed_loop_matrices` of each drive axis and :func:`swing_observer_matrix`
    of each swing axis; an empty list is a stable design.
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


def stable_axis_designs(p: ControllerParameters) -> dict[str, AxisDesign]:
    """:func:`axis_designs` of a parameter set that passes every stability check.

    Raises
    ------
    ControllerError
        Naming every matrix of :func:`stability_problems` whose spectral radius is >= 1.
    """
    problems = stability_problems(p)
    if problems:
        raise ControllerError("unstable design refused: " + "; ".join(problems))
    return axis_designs(p)
