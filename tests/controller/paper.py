"""The controller of the paper (eqs. 16-30, Tables 1 and 3), stated again for cross-checks.

Numbers are typed from the paper (Tables 1 and 3), matrices built with numpy; nothing here is imported from
``controller_fmu`` so a wrong value or sign in the core cannot hide in a shared helper.
"""
import math

import numpy as np

T_S = 0.01
M_LOAD = 0.8
G = 9.81
U_MAX = 24.0

#: Table 1: axis -> J_e, B_e, r_g, R_p, K_e, alpha1, alpha2
TABLE_1 = {
    "x": dict(J_e=75e-4, B_e=96.3e-3, r_g=13e-3, R_p=37.5e-3, K_e=14e-4, alpha1=23e-4, alpha2=21e-4),
    "y": dict(J_e=40e-4, B_e=97.5e-3, r_g=13e-3, R_p=37.5e-3, K_e=14e-4, alpha1=14e-4, alpha2=11e-4),
    "l": dict(J_e=66e-4, B_e=24.5e-2, r_g=13e-3, R_p=13.5e-3, K_e=14e-4, alpha1=13e-4, alpha2=14e-4),
}

#: Table 3: axis -> K, L
TABLE_3 = {
    "x": dict(K=(12.9e2, 1.1e2), L=(42.9e-2, 26.5e-2)),
    "y": dict(K=(25.9e2, 1.2e2), L=(41.5e-2, 27.7e-2)),
    "l": dict(K=(38.4e2, 1.2e2), L=(43.5e-2, 29.7e-2)),
}
L_O = (1.0, 25.0)

#: the paper's statement of the spectral radii of A-BK, A-LC, A-BK-LC ("about")
SPECTRAL_RADII = {"x": (0.89, 0.87, 0.65), "y": (0.78, 0.77, 0.57), "l": (0.76, 0.66, 0.58)}


def r(axis):
    """r_i = r_g R_p [m]."""
    return TABLE_1[axis]["r_g"] * TABLE_1[axis]["R_p"]


def zoh(axis, T=T_S):
    """(a1, b1, bd1) of the paper's formulas."""
    p = TABLE_1[axis]
    a1 = math.exp(-p["B_e"] * T / p["J_e"])
    return a1, p["K_e"] / p["B_e"] * (1 - a1), (1 - a1) / p["B_e"]


def matrices(axis, T=T_S):
    """A, B, W_d, C, K, L of one axis as numpy arrays."""
    a1, b1, bd1 = zoh(axis, T)
    A = np.array([[1.0, T], [0.0, a1]])
    B = np.array([[0.0], [b1]])
    W = np.array([[0.0], [-bd1]])
    C = np.array([[1.0, 0.0]])
    K = np.array([TABLE_3[axis]["K"]])
    L = np.array([TABLE_3[axis]["L"]]).T
    return A, B, W, C, K, L


def friction(axis, v_ref):
    """f_cf of eq. 15 with the sign of v_ref, 0 at v_ref = 0."""
    p = TABLE_1[axis]
    return p["alpha1"] if v_ref > 0 else (-p["alpha2"] if v_ref < 0 else 0.0)


def f_hat_closed_form(tx, ty, wx, wy, l, ax, ay, al, vref, m=M_LOAD, g=G):
    """(12)-(15) term by term, in the paper's form."""
    Sx, Cx, Sy, Cy = math.sin(tx), math.cos(tx), math.sin(ty), math.cos(ty)
    fx = r("x") * m * (Sx**2 * Cy**2 * ax + Sx * Sy * Cy * ay + Sx * Cy * al - l * Sx * Cy**3 * wx**2
                       - l * Sx * Cy * wy**2 - g * Sx * Cx * Cy**2) + friction("x", vref[0])
    fy = r("y") * m * (Sy**2 * ay + Cy * Sx * Sy * ax + Sy * al - l * Sy * Cy**2 * wx**2 - l * Sy * wy**2
                       - g * Cy * Cx * Sy) + friction("y", vref[1])
    fl = r("l") * m * (al + Sx * Cy * ax + Sy * ay - l * Cy**2 * wx**2 - l * wy**2 - g * Cx * Cy) \
        + friction("l", vref[2])
    return fx, fy, fl
