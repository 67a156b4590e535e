r"""LQR design of the anti-sway controller: linearized axis model, DARE, gain table (numpy, scipy).

The linearized model of one trolley axis
----------------------------------------
The paper's drive equation (7)-(8), :math:`J_e\ddot d + B_e\dot d = K_e u - f_d`, with the load
disturbance (12)-(13), :math:`f_d = r F + f_{cf}`, and the swing equation (10)-(11),
:math:`l C_y\ddot\theta_x + C_x\ddot x + 2C_y\dot l\dot\theta_x - 2lS_y\dot\theta_x\dot\theta_y
+ gS_x = 0`, linearized about the load hanging at rest under a trolley at constant rope
length (:math:`\theta, \dot\theta, \dot l` small, the other axis' angle 0): :math:`F \approx -m g
\theta` (every other term of (12) is of second order), so

.. math::
    J_e\ddot d + B_e\dot d = K_e u + r m g\,\theta - f_{cf},\qquad
    l\ddot\theta + \ddot d + g\theta = 0 .

The rope pulls the trolley towards the load with :math:`r m g\theta` (the load mass does not add
to the trolley's inertia at first order: the pendulum equation removes it).  With the state
:math:`z = [d, v, \theta, \omega]` and input :math:`u` (the armature voltage),

.. math::
    \dot z = \begin{bmatrix} 0 & 1 & 0 & 0\\ 0 & -\beta & \gamma & 0\\ 0 & 0 & 0 & 1\\
                            0 & \beta/l & -(g + \gamma)/l & 0 \end{bmatrix} z
           + \begin{bmatrix} 0\\ \kappa\\ 0\\ -\kappa/l \end{bmatrix} u
           + \begin{bmatrix} 0\\ -1/J_e\\ 0\\ 1/(J_e l) \end{bmatrix} f_{cf},\qquad
    \beta = B_e/J_e,\ \gamma = r m g/J_e,\ \kappa = K_e/J_e .

Its zero-order-hold equivalent at :math:`T_s` is :math:`z(k+1) = \Phi(l) z(k) + \Gamma(l) u(k)
+ \Gamma_f(l) f_{cf}(k)` (:func:`discretize`, the matrix exponential of the augmented system).
The tracking error :math:`e = z - [d_{ref}, v_{ref}, \theta_{ref}, 0]` obeys the same
:math:`\Phi, \Gamma` up to known inputs: the reference's acceleration, which the feedforward
cancels in the drive, and the step of the quasi-static lean :math:`\theta_{ref} = -u_c/g` at
every change of the commanded acceleration, the swing that the LQR damps (``model``).

The LQR and its gain table
--------------------------
For the weights :math:`Q \succeq 0` (4x4) and :math:`R > 0` the discrete algebraic Riccati
equation :math:`P = \Phi^T P\Phi - \Phi^T P\Gamma (R + \Gamma^T P\Gamma)^{-1}\Gamma^T P\Phi + Q`
(``scipy.linalg.solve_discrete_are``) gives the gain :math:`K = (R + \Gamma^T P\Gamma)^{-1}
\Gamma^T P\Phi` of :math:`u = -K e` minimizing :math:`\sum e^T Q e + u^T R u`.  The model
depends on the rope length, so the gain is designed at initialization on a grid of ``n_grid``
lengths spaced evenly over ``[l_min, l_max]`` (default the paper's rope range [0.05, 0.25] m,
``l_high`` of the slow trajectory to its ``l_low``) and interpolated linearly in :math:`l` at every
sample on the *measured* rope length (clamped to the grid).  The design refuses weights that
are not positive semidefinite (Q) or positive (R), naming them, and a gain table whose closed
loop :math:`\Phi(l) - \Gamma(l)K(l)` has a spectral radius >= 1 at any grid length or midway
between two (where the interpolated gain is used) -- and also of the loop closed through the controller's
own observers (:func:`observer_loop`), which is what actually runs.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np
from scipy.linalg import solve_discrete_are

from cranefmi.errors import ModelError

#: relative tolerance of "Q's smallest eigenvalue is >= 0"
PSD_RTOL = 1e-12


class DesignError(ModelError):
    """The LQR design refuses its weights or its model; the message names them."""


@dataclass(frozen=True)
class Drive:
    """The assumed model of one trolley drive (Table 1) and the load."""

    J_e: float    # [kg.m]
    B_e: float    # [kg.m/s]
    K_e: float    # [N.m/V]
    r: float      # r_g*R_p [m]
    m: float      # load mass [kg]
    g: float      # [m/s^2]


def continuous_model(drive: Drive, l: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, B_f) of the linearized axis at rope length ``l`` (module docstring)."""
    beta = drive.B_e / drive.J_e
    gamma = drive.r * drive.m * drive.g / drive.J_e
    kappa = drive.K_e / drive.J_e
    A = np.array([[0.0, 1.0, 0.0, 0.0],
                  [0.0, -beta, gamma, 0.0],
                  [0.0, 0.0, 0.0, 1.0],
                  [0.0, beta / l, -(drive.g + gamma) / l, 0.0]])
    B = np.array([[0.0], [kappa], [0.0], [-kappa / l]])
    B_f = np.array([[0.0], [-1.0 / drive.J_e], [0.0], [1.0 / (drive.J_e * l)]])
    return A, B, B_f


def expm_small(M: np.ndarray) -> np.ndarray:
    """exp(M) of a small matrix: Taylor series of M/2^s, ||M/2^s||_1 <= 1/2, squared s times.

    20 terms leave a truncation error below 0.5^21/21! (1e-26) of the scaled exponential.  (For
    the design's 5x5 matrices this is as exact as scipy.linalg.expm, and it runs on numpy's
    matrix product, which stays fast where a loaded machine slows the BLAS threads of scipy's.)
    """
    M = np.asarray(M, float)
    norm = float(np.abs(M).sum(axis=0).max())
    s = max(0, int(math.ceil(math.log2(norm / 0.5)))) if norm > 0.5 else 0
    X = M / (2.0 ** s)
    E = np.eye(M.shape[0])
    term = np.eye(M.shape[0])
    for k in range(1, 21):
        term = term @ X / k
        E = E + term
    for _ in range(s):
        E = E @ E
    return E


def discretize(A: np.ndarray, B: np.ndarray, T_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Zero-order-hold equivalent (Phi, Gamma) of x' = A x + B u at the sampling time T_s:
    the blocks of exp([[A, B], [0, 0]] T_s)."""
    n, m = A.shape[0], B.shape[1]
    block = np.zeros((n + m, n + m))
    block[:n, :n] = A
    block[:n, n:] = B
    e = expm_small(block * T_s)
    return e[:n, :n], e[:n, n:]


def discrete_model(drive: Drive, l: float, T_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Phi, Gamma, Gamma_f) of the axis at rope length ``l``."""
    A, B, B_f = continuous_model(drive, l)
    Phi, G = discretize(A, np.hstack([B, B_f]), T_s)
    return Phi, G[:, :1], G[:, 1:]


def weight_matrices(q_d: float, q_v: float, q_theta: float, q_omega: float, q_d_theta: float,
                    r_u: float) -> tuple[np.ndarray, np.ndarray]:
    """(Q, R) from the weight parameters; DesignError naming them unless Q >= 0 and R > 0."""
    values = {"q_d": q_d, "q_v": q_v, "q_theta": q_theta, "q_omega": q_omega, "q_d_theta": q_d_theta, "r_u": r_u}
    bad = [f"{k} = {v!r}" for k, v in values.items() if not math.isfinite(v)]
    if bad:
        raise DesignError(f"LQR weight {', '.join(bad)} is not a finite number")
    if not r_u > 0.0:
        raise DesignError(f"LQR weight r_u = {r_u!r} 1/V^2: R = [r_u] must be positive definite (r_u > 0), "
                          "or the voltage would cost nothing")
    Q = np.array([[q_d, 0.0, q_d_theta, 0.0],
                  [0.0, q_v, 0.0, 0.0],
                  [q_d_theta, 0.0, q_theta, 0.0],
                  [0.0, 0.0, 0.0, q_omega]])
    eig = np.linalg.eigvalsh(Q)
    if eig[0] < -PSD_RTOL * max(1.0, float(np.abs(eig).max())):
        negative = [f"{k} = {values[k]:g}" for k in ("q_d", "q_v", "q_theta", "q_omega") if values[k] < 0.0]
        why = (f"the diagonal {', '.join(negative)} is negative" if negative else
               f"q_d_theta^2 = {q_d_theta ** 2:g} exceeds q_d*q_theta = {q_d * q_theta:g}")
        raise DesignError(f"LQR weights refused: Q = [[q_d, 0, q_d_theta, 0], [0, q_v, 0, 0], "
                          f"[q_d_theta, 0, q_theta, 0], [0, 0, 0, q_omega]] must be positive semidefinite, but "
                          f"its smallest eigenvalue is {eig[0]:.6g} ({why})")
    return Q, np.array([[r_u]])


def lqr_gain(Phi: np.ndarray, Gamma: np.ndarray, Q: np.ndarray, R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(K, P) of the discrete LQR: P from the DARE, K = (R + G'PG)^-1 G'P Phi."""
    P = solve_discrete_are(Phi, Gamma, Q, R)
    K = np.linalg.solve(R + Gamma.T @ P @ Gamma, Gamma.T @ P @ Phi)
    return K, P


def spectral_radius(matrix: np.ndarray) -> float:
    return float(np.abs(np.linalg.eigvals(matrix)).max())


@dataclass(frozen=True)
class GainTable:
    """LQR gains of one axis on an even grid of rope lengths.

    Attributes
    ----------
    lengths : tuple of float
        The grid [m].
    gains : tuple of tuple
        ``gains[j]`` = (k_d, k_v, k_theta, k_omega) at ``lengths[j]`` [V/m, V.s/m, V/rad, V.s/rad].
    worst_radius : float
        Largest spectral radius of Phi - Gamma K (and of the loop with the observers, when
        checked) over the grid and its midpoints.
    """

    lengths: tuple
    gains: tuple
    worst_radius: float

    def gain(self, l: float) -> tuple:
        """The gain interpolated linearly at ``l`` (clamped to the grid)."""
        return interpolate(self.lengths, self.gains, l)


def observer_loop(drive: Drive, l: float, T_s: float, K: np.ndarray, observer: Sequence[float],
                  model: Optional[tuple] = None) -> np.ndarray:
    """The 8x8 closed loop of the linearized axis with the LQR gain ``K`` and the controller's observers.

    State ``[d, v, theta, omega, d_hat, v_hat, theta_hat-, omega_hat-]`` (deviations from the
    reference): the axis' ZOH model, the drive observer (the paper's model with the rope's pull
    ``r m g theta_meas``, gains ``observer[0:2]``) and the swing observer in current-estimate form
    (gains ``observer[2:4]``), exactly as ``model`` runs them; ``u = -K [d_hat, v_hat, theta, omega]``.
    """
    l1, l2, m_theta, m_omega = observer
    Phi, Gamma, _ = discrete_model(drive, l, T_s) if model is None else model
    x = drive.B_e * T_s / drive.J_e
    a1 = math.exp(-x)
    bd1 = -math.expm1(-x) / drive.B_e if drive.B_e > 0.0 else T_s / drive.J_e
    b1 = drive.K_e * bd1
    k_d, k_v, k_t, k_w = np.asarray(K, float).ravel()
    n = 8
    theta_c = np.zeros(n)
    theta_c[6], theta_c[2] = 1.0 - m_theta, m_theta
    omega_c = np.zeros(n)
    omega_c[7], omega_c[6], omega_c[2] = 1.0, -m_omega, m_omega
    u = -k_t * theta_c - k_w * omega_c
    u[4] -= k_d
    u[5] -= k_v
    M = np.zeros((n, n))
    M[0:4, 0:4] = Phi
    M[0:4, :] += np.outer(Gamma.ravel(), u)
    M[4, 4], M[4, 5], M[4, 0] = 1.0 - l1, T_s, l1
    M[5, 5], M[5, 4], M[5, 0] = a1, -l2, l2
    M[5, :] += b1 * u
    M[5, 2] += bd1 * drive.r * drive.m * drive.g
    M[6, :] = theta_c + T_s * omega_c
    M[7, :] = omega_c
    return M


def interpolate(lengths: Sequence[float], gains: Sequence[Sequence[float]], l: float) -> tuple:
    """Linear interpolation of a gain table (``gains[j]`` at ``lengths[j]``, evenly spaced) at ``l``,
    clamped to its ends; plain floats (it runs at every sample)."""
    lo, hi = lengths[0], lengths[-1]
    n = len(lengths)
    if n == 1 or l <= lo:
        return tuple(gains[0])
    if l >= hi:
        return tuple(gains[-1])
    x = (l - lo) / (hi - lo) * (n - 1)
    j = min(int(x), n - 2)
    f = x - j
    a, b = gains[j], gains[j + 1]
    return (a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2]), a[3] + f * (b[3] - a[3]))


def gain_table(drive: Drive, T_s: float, Q: np.ndarray, R: np.ndarray, l_min: float, l_max: float, n_grid: int,
               axis: str = "x", observer: Optional[Sequence[float]] = None) -> GainTable:
    """Design the gains on the grid and check the closed loop at every grid length and midpoint.

    The loop checked is :math:`\\Phi - \\Gamma K` and, with ``observer`` = (l1, l2, m_theta,
    m_omega), also the loop with the controller's observers (:func:`observer_loop`).

    Raises
    ------
    DesignError
        A grid that is not a range of positive lengths, a DARE without a stabilizing solution,
        or a closed loop with spectral radius >= 1.
    """
    if not (math.isfinite(l_min) and math.isfinite(l_max) and 0.0 < l_min <= l_max):
        raise DesignError(f"gain table range [l_min, l_max] = [{l_min!r}, {l_max!r}] m must be finite rope "
                          "lengths with 0 < l_min <= l_max")
    if n_grid < 1 or (n_grid == 1 and l_min != l_max):
        raise DesignError(f"n_grid = {n_grid}: the gain table needs at least 2 lengths over [l_min, l_max] "
                          "(1 only when l_min = l_max)")
    lengths = tuple(float(v) for v in np.linspace(l_min, l_max, n_grid)) if n_grid > 1 else (float(l_min),)
    gains = []
    models = {}
    for l in lengths:
        models[l] = Phi, Gamma, _ = discrete_model(drive, l, T_s)
        try:
            K, _ = lqr_gain(Phi, Gamma, Q, R)
        except (np.linalg.LinAlgError, ValueError) as err:
            raise DesignError(f"axis {axis}: the Riccati equation has no stabilizing solution at l = {l:g} m "
                              f"with these weights (q_d, q_v, q_theta, q_omega, q_d_theta, r_u): {err}; "
                              "penalize the trolley position (q_d > 0) and the swing (q_theta or q_omega > 0)") from None
        if not np.isfinite(K).all():
            raise DesignError(f"axis {axis}: the LQR gain at l = {l:g} m is not finite")
        gains.append(tuple(float(v) for v in K.ravel()))
    table = GainTable(lengths, tuple(gains), 0.0)
    checks = list(lengths) + [0.5 * (a + b) for a, b in zip(lengths, lengths[1:])]
    worst = 0.0
    for l in checks:
        model = models.get(l) or discrete_model(drive, l, T_s)
        Phi, Gamma, _ = model
        K = np.array([table.gain(l)])
        radius = spectral_radius(Phi - Gamma @ K)
        if not radius < 1.0:
            raise DesignError(f"axis {axis}: the LQR closed loop Phi - Gamma*K at l = {l:g} m has spectral radius "
                              f"{radius:.6g} >= 1: the weights (q_d, q_v, q_theta, q_omega, q_d_theta) leave a "
                              "mode of the trolley or the swing unpenalized, so the design does not stabilize it; "
                              "make q_d and q_theta or q_omega > 0")
        worst = max(worst, radius)
        if observer is not None:
            radius = spectral_radius(observer_loop(drive, l, T_s, K, observer, model))
            if not radius < 1.0:
                raise DesignError(f"axis {axis}: the closed loop with the controller's observers at l = {l:g} m "
                                  f"has spectral radius {radius:.6g} >= 1 (the LQR alone is stable): the gains "
                                  "are too high for the drive and swing observers; raise r_u or lower q_d, "
                                  "q_theta, q_omega, or move swing_pole")
            worst = max(worst, radius)
    return GainTable(lengths, tuple(gains), worst)
