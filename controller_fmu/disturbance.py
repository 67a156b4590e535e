r"""The computed load disturbance :math:`\hat f_d` of the three drives (paper eqs. 12-15).

The load acts on drive :math:`i` through the rope as :math:`r_i F_i`, with
:math:`r_i = r_{gi} R_{pi}`, and the drive's Coulomb friction adds :math:`f_{cf,i}`:

.. math::
    \hat f_{d,i} = r_i\,F_i + f_{cf,i},\qquad
    f_{cf,i} = \begin{cases}+\alpha_{1,i} & v_{ref,i} > 0\\ -\alpha_{2,i} & v_{ref,i} < 0\\
                            0 & v_{ref,i} = 0\end{cases}                           \quad (15)

where :math:`F_x, F_y, F_l` are the load forces (12)-(14) with the swing accelerations
eliminated through the swing equations (:func:`load_forces`), and :math:`f_{cf,i}` is
:func:`cranefmi.drive.coulomb`, which the LQR controller shares.  The controller evaluates them
at sample :math:`k` with the measured angles and rope length, the swing observer's rates
:math:`\hat{\dot\theta}(k)`, the commanded accelerations :math:`u_c(k)` for
:math:`\ddot x, \ddot y, \ddot l`, and the sign of the reference velocity :math:`v_{ref}(k)`
for the friction.

Plain float arithmetic: this runs every sample.
"""
from __future__ import annotations

import math

from cranefmi.drive import coulomb

from .design import AXES, ControllerParameters

_sin, _cos = math.sin, math.cos


def load_forces(theta_x: float, theta_y: float, omega_x: float, omega_y: float, l: float,
                acc_x: float, acc_y: float, acc_l: float, m: float, g: float) -> tuple[float, float, float]:
    r"""Load parts :math:`F_x, F_y, F_l` [N] with the swing accelerations eliminated (12)-(14).

    .. math::
        F_x &= m\,(S_x^2 C_y^2 \ddot x + S_x S_y C_y \ddot y + S_x C_y \ddot l
               - l S_x C_y^3 \dot\theta_x^2 - l S_x C_y \dot\theta_y^2 - g S_x C_x C_y^2)\\
        F_y &= m\,(S_y^2 \ddot y + C_y S_x S_y \ddot x + S_y \ddot l
               - l S_y C_y^2 \dot\theta_x^2 - l S_y \dot\theta_y^2 - g C_y C_x S_y)\\
        F_l &= m\,(\ddot l + S_x C_y \ddot x + S_y \ddot y
               - l C_y^2 \dot\theta_x^2 - l \dot\theta_y^2 - g C_x C_y)

    with :math:`S_j = \sin\theta_j`, :math:`C_j = \cos\theta_j`; the :math:`\dot l` and
    :math:`\dot\theta_x\dot\theta_y` terms have cancelled.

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

    Returns
    -------
    (F_x, F_y, F_l) : tuple of float
    """
    Sx, Cx, Sy, Cy = _sin(theta_x), _cos(theta_x), _sin(theta_y), _cos(theta_y)
    wx2, wy2 = omega_x * omega_x, omega_y * omega_y
    SxCy = Sx * Cy
    Cy2 = Cy * Cy
    # term by term as in the docstring
    Fx = m * (SxCy * SxCy * acc_x + Sx * Sy * Cy * acc_y + SxCy * acc_l
              - l * SxCy * Cy2 * wx2 - l * SxCy * wy2 - g * Sx * Cx * Cy2)
    Fy = m * (Sy * Sy * acc_y + Cy * Sx * Sy * acc_x + Sy * acc_l
              - l * Sy * Cy2 * wx2 - l * Sy * wy2 - g * Cy * Cx * Sy)
    Fl = m * (acc_l + SxCy * acc_x + Sy * acc_y - l * Cy2 * wx2 - l * wy2 - g * Cx * Cy)
    return Fx, Fy, Fl


class LoadDisturbance:
    r""":math:`\hat f_d = r F + f_{cf}` of all three drives (12)-(15), with the parameters it needs.

    Parameters
    ----------
    m, g : float
        Assumed load mass [kg] and gravity [m/s^2].
    r : tuple of float
        :math:`r_i = r_{gi} R_{pi}` [m] of the drives x, y, l.
    alpha1, alpha2 : tuple of float
        Coulomb friction moving positive and negative [N.m] of the drives x, y, l.
    """

    __slots__ = ("m", "g", "r", "alpha1", "alpha2")

    def __init__(self, m: float, g: float, r: tuple[float, float, float],
                 alpha1: tuple[float, float, float], alpha2: tuple[float, float, float]):
        self.m, self.g = m, g
        self.r, self.alpha1, self.alpha2 = tuple(r), tuple(alpha1), tuple(alpha2)

    @classmethod
    def from_parameters(cls, p: ControllerParameters) -> LoadDisturbance:
        """The controller's assumed load, drive ratios and friction."""
        r = [p.axis("r_g", a) * p.axis("R_p", a) for a in AXES]
        alpha1 = [p.axis("alpha1", a) for a in AXES]
        alpha2 = [p.axis("alpha2", a) for a in AXES]
        return cls(float(p.m), float(p.g), (r[0], r[1], r[2]), (alpha1[0], alpha1[1], alpha1[2]),
                   (alpha2[0], alpha2[1], alpha2[2]))

    def compute(self, theta_x: float, theta_y: float, omega_x: float, omega_y: float, l: float,
                acc_x: float, acc_y: float, acc_l: float,
                v_x: float, v_y: float, v_l: float) -> tuple[float, float, float]:
        r""":math:`(\hat f_{d,x}, \hat f_{d,y}, \hat f_{d,l})` [N.m] of one sample.

        Parameters
        ----------
        theta_x, theta_y : float
            Measured swing angles [rad].
        omega_x, omega_y : float
            Swing observer rates :math:`\hat{\dot\theta}(k)` [rad/s].
        l : float
            Measured rope length [m].
        acc_x, acc_y, acc_l : float
            Commanded accelerations :math:`u_c(k)` [m/s^2].
        v_x, v_y, v_l : float
            Reference velocities :math:`v_{ref}(k)` [m/s]: their signs select the friction.
        """
        Fx, Fy, Fl = load_forces(theta_x, theta_y, omega_x, omega_y, l, acc_x, acc_y, acc_l, self.m, self.g)
        r, a1, a2 = self.r, self.alpha1, self.alpha2
        return (r[0] * Fx + coulomb(v_x, a1[0], a2[0]),
                r[1] * Fy + coulomb(v_y, a1[1], a2[1]),
                r[2] * Fl + coulomb(v_l, a1[2], a2[2]))
