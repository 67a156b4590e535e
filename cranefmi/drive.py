r"""The controllers' model of one drive axis: its ZOH discretization and its Coulomb friction.

Both controllers (``controller_fmu``, ``lqr_controller_fmu``) assume the paper's
independent-joint drive (eqs. 7-9), :math:`J_e \dot v + B_e v = K_e u - f_d` with
:math:`\dot d = v`, sampled with a zero-order hold at :math:`T_s` (eqs. 16-21):

.. math::
    d(k+1) = d(k) + T_s\,v(k),\qquad v(k+1) = a_1 v(k) + b_1 u(k) - b_{d1} f_d(k),

    a_1 = e^{-B_e T_s/J_e},\qquad b_1 = \frac{K_e}{B_e}(1 - a_1),\qquad
    b_{d1} = \frac{1}{B_e}(1 - a_1)                                              \quad (19)

and the Coulomb part of the load disturbance, by the sign of the reference velocity (15):
:math:`f_{cf} = +\alpha_1` moving positive, :math:`-\alpha_2` negative, 0 at rest.

Pure Python: no pythonfmu, no numpy.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

_exp, _expm1 = math.exp, math.expm1


@dataclass(frozen=True)
class Zoh:
    r"""The ZOH coefficients of one drive axis (eq. 19).

    Attributes
    ----------
    a1 : float
        :math:`e^{-B_e T_s/J_e}` [-].
    b1 : float
        :math:`(K_e/B_e)(1 - a_1)` [m/s/V].
    bd1 : float
        :math:`(1 - a_1)/B_e` [m/s/(N.m)]; the disturbance enters the velocity as
        :math:`-b_{d1} f_d` (:math:`W_d = [0, -b_{d1}]^T` of eq. 21).
    """

    a1: float
    b1: float
    bd1: float


def zoh(J_e: float, B_e: float, K_e: float, T_s: float) -> Zoh:
    r"""ZOH of :math:`J_e \dot v + B_e v = K_e u - f_d` at the sampling time ``T_s`` (eqs. 16-21).

    Parameters
    ----------
    J_e : float
        Effective inertia [kg.m] (> 0).
    B_e : float
        Effective damping [kg.m/s] (>= 0).
    K_e : float
        Motor constant [N.m/V].
    T_s : float
        Sampling time [s] (> 0).

    Notes
    -----
    :math:`1 - a_1 = -\mathrm{expm1}(-B_e T_s/J_e)` keeps full precision for small
    :math:`B_e T_s/J_e`, and :math:`(1 - a_1)/B_e \to T_s/J_e` covers :math:`B_e = 0`.
    """
    x = B_e * T_s / J_e
    # (1 - a1)/B_e = (T_s/J_e) * (1 - e^-x)/x, which tends to T_s/J_e as B_e -> 0
    bd1 = -_expm1(-x) / B_e if B_e > 0.0 else T_s / J_e
    return Zoh(a1=_exp(-x), b1=K_e * bd1, bd1=bd1)


def coulomb(v_ref: float, alpha1: float, alpha2: float) -> float:
    r"""Friction term :math:`f_{cf}` [N.m] of (15) by the sign of the reference velocity; 0 at :math:`v_{ref} = 0`.

    Parameters
    ----------
    v_ref : float
        Reference velocity [m/s].
    alpha1, alpha2 : float
        Coulomb friction moving positive and negative [N.m], both >= 0.
    """
    if v_ref > 0.0:
        return alpha1
    if v_ref < 0.0:
        return -alpha2
    return 0.0
