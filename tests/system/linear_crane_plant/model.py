r"""The linearized crane: continuous model, exact ZOH discretization, state update.

Derivation (from the paper's exact equations (1)-(11), ``docs/plant.md``)
--------------------------------------------------------------------------
Linearize about the load hanging at rest: :math:`\theta_x = \theta_y = 0`,
:math:`\dot\theta = 0`, :math:`\dot l = 0`, rope length :math:`l_0`; every product of two
small quantities is dropped (:math:`\sin\theta \approx \theta`, :math:`\cos\theta \approx 1`,
:math:`\dot l\dot\theta`, :math:`\theta\ddot l`, :math:`\dot\theta^2`, ... vanish).  Friction
is left out.  With :math:`r = r_g R_p`, per-unit-length drive constants
:math:`M = J_e/r` [kg], :math:`D = B_e/r` [kg/s], :math:`G = K_e/r` [N/V], the drive equation
(7-9) divided by r reads :math:`M\ddot d + D\dot d = G u - F`, and

* swing (4), (5):  :math:`l_0\ddot\theta_x + \ddot x + g\theta_x = F_{wx}/m`, likewise for y;
* load part of (1): :math:`F_x = m(\ddot x + l_0\ddot\theta_x) - F_{wx} = -m g\theta_x`
  (substituting the swing equation: the trolley feels the rope's horizontal pull
  :math:`m g\theta_x` only, and the wind acts on it through the swing alone);
* load part of (3): :math:`F_l = m(\ddot l - g)`, so the hoist is
  :math:`(M_l + m)\ddot l + D_l\dot l = G_l u_l + m g`, linear as it stands at
  :math:`\theta = 0`, with gravity kept as a constant input.

Hence, per direction, :math:`\ddot x = (G_x u_x - D_x\dot x + m g\theta_x)/M_x` and
:math:`\ddot\theta_x = (F_{wx}/m - \ddot x - g\theta_x)/l_0`; the axes are decoupled.

State :math:`z = (x, \dot x, y, \dot y, l, \dot l, \theta_x, \dot\theta_x, \theta_y, \dot\theta_y)`,
input :math:`w = (u_x, u_y, u_l, F_{wx}, F_{wy}, 1)` (the last one carries gravity):
:math:`\dot z = A z + B w`.  Over a step h with w held, the exact solution is
:math:`z(t+h) = \Phi z(t) + \Gamma w` with
:math:`\exp\!\big(h\begin{bmatrix}A & B\\0 & 0\end{bmatrix}\big) = \begin{bmatrix}\Phi & \Gamma\\0 & I\end{bmatrix}`.
"""
from __future__ import annotations

import math
from typing import Mapping

import numpy as np
from scipy.linalg import expm

from .variables import STATES

#: index of each state in z
IX = {name: i for i, name in enumerate(STATES)}
#: per swing direction: (position, velocity, angle, rate, voltage input, wind input)
_DIRECTIONS = {"x": ("x", "v_x", "theta_x", "omega_x", 0, 3), "y": ("y", "v_y", "theta_y", "omega_y", 1, 4)}
N_INPUTS = 6


class LinearCraneError(Exception):
    """Invalid parameters, or the state left the region where the model is defined."""


def continuous_model(p: Mapping) -> tuple[np.ndarray, np.ndarray]:
    """Continuous-time matrices (A [10x10], B [10x6]) of the linearized crane.

    Parameters
    ----------
    p : mapping
        The FMU's parameters by name: ``J_e*`` [kg.m], ``B_e*`` [kg.m/s], ``r_g*`` [-],
        ``R_p*`` [m], ``K_e*`` [N.m/V] for * in x, y, l; ``m`` [kg], ``g`` [m/s^2], ``l0`` [m].

    Returns
    -------
    A, B : ndarray
        :math:`\\dot z = A z + B w`, units of z per second and per unit of w.
    """
    m, g, l0 = float(p["m"]), float(p["g"]), float(p["l0"])
    A = np.zeros((10, 10))
    B = np.zeros((10, N_INPUTS))
    for axis, (d, v, th, om, iu, iw) in _DIRECTIONS.items():
        r = p[f"r_g{axis}"] * p[f"R_p{axis}"]
        M, D, G = p[f"J_e{axis}"] / r, p[f"B_e{axis}"] / r, p[f"K_e{axis}"] / r
        d, v, th, om = IX[d], IX[v], IX[th], IX[om]
        # d' = v;  v' = (G u - D v + m g theta)/M
        A[d, v] = 1.0
        A[v, v] = -D / M
        A[v, th] = m * g / M
        B[v, iu] = G / M
        # theta' = omega;  omega' = (F_w/m - v' - g theta)/l0
        A[th, om] = 1.0
        A[om, v] = D / (M * l0)
        A[om, th] = -(m * g / M + g) / l0
        B[om, iu] = -G / (M * l0)
        B[om, iw] = 1.0 / (m * l0)
    r = p["r_gl"] * p["R_pl"]
    M, D, G = p["J_el"] / r + m, p["B_el"] / r, p["K_el"] / r
    A[IX["l"], IX["v_l"]] = 1.0
    A[IX["v_l"], IX["v_l"]] = -D / M
    B[IX["v_l"], 2] = G / M
    B[IX["v_l"], 5] = m * g / M
    return A, B


def zoh(A: np.ndarray, B: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretization (Phi, Gamma) over a step h [s]."""
    n, k = B.shape
    E = np.zeros((n + k, n + k))
    E[:n, :n] = A
    E[:n, n:] = B
    F = expm(h * E)
    return F[:n, :n].copy(), F[:n, n:].copy()


class LinearCrane:
    """State, inputs and exact ZOH steps of the linearized crane.

    Parameters
    ----------
    p : mapping
        Parameters by name (see :func:`continuous_model`), plus ``u_max`` [V], ``x0``, ``y0``
        [m], ``theta_x0``, ``theta_y0`` [rad]; the load starts at rest.
    """

    def __init__(self, p: Mapping):
        for name in ("m", "g", "l0", "u_max"):
            if not (math.isfinite(p[name]) and p[name] > 0):
                raise LinearCraneError(f"{name} = {p[name]!r} must be a positive finite number")
        self.p = dict(p)
        self.A, self.B = continuous_model(p)
        self.u_max = float(p["u_max"])
        self.m, self.g = float(p["m"]), float(p["g"])
        self.r = tuple(p[f"r_g{a}"] * p[f"R_p{a}"] for a in "xyl")
        self.z = np.zeros(10)
        for name, key in (("x", "x0"), ("y", "y0"), ("l", "l0"), ("theta_x", "theta_x0"), ("theta_y", "theta_y0")):
            self.z[IX[name]] = float(p[key])
        self.w = np.zeros(N_INPUTS)
        self.w[5] = 1.0
        self._zoh: dict[float, tuple[np.ndarray, np.ndarray]] = {}
        self.check(0.0)

    def set_inputs(self, u_x, u_y, u_l, f_wind_x=0.0, f_wind_y=0.0) -> None:
        """Hold voltages [V] (clipped to +-u_max) and wind forces [N] over the next step."""
        um = self.u_max
        self.w[:5] = (min(max(u_x, -um), um), min(max(u_y, -um), um), min(max(u_l, -um), um),
                      f_wind_x, f_wind_y)

    def discrete(self, h: float) -> tuple[np.ndarray, np.ndarray]:
        """(Phi, Gamma) of a step h [s], computed once per distinct h."""
        if h not in self._zoh:
            self._zoh[h] = zoh(self.A, self.B, h)
        return self._zoh[h]

    def step(self, h: float, t: float = 0.0) -> None:
        """Advance by h [s] with the inputs held: z <- Phi z + Gamma w (exact)."""
        if not (math.isfinite(h) and h > 0):
            raise LinearCraneError(f"step size h = {h!r} s must be positive")
        Phi, Gamma = self.discrete(h)
        self.z = Phi @ self.z + Gamma @ self.w
        self.check(t + h)

    def check(self, t: float) -> None:
        """LinearCraneError when the state is not finite or leaves l > 0, |theta| < pi/2."""
        z = self.z
        if not np.all(np.isfinite(z)):
            raise LinearCraneError(f"state is no longer finite at t = {t:.6g} s")
        if z[IX["l"]] <= 0.0:
            raise LinearCraneError(f"rope length l = {z[IX['l']]:.6g} m left the valid region l > 0 at t = {t:.6g} s")
        for name in ("theta_x", "theta_y"):
            if abs(z[IX[name]]) >= 0.5 * math.pi:
                raise LinearCraneError(f"swing angle {name} = {z[IX[name]]:.6g} rad left the valid region "
                                       f"|{name}| < pi/2 at t = {t:.6g} s")

    def outputs(self) -> list[float]:
        """All outputs in the order of ``variables.OUTPUTS``."""
        z = [float(v) for v in self.z]
        x, vx, y, vy, l, vl, tx, wx, ty, wy = z
        m, g = self.m, self.g
        acc_l = float(self.A[IX["v_l"]] @ self.z + self.B[IX["v_l"]] @ self.w)
        return [x, y, l, tx, ty,
                *z,
                x + l * tx, y + l * ty, -l,
                -self.r[0] * m * g * tx, -self.r[1] * m * g * ty, self.r[2] * m * (acc_l - g)]
