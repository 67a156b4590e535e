"""An independent statement of the plant equations for cross-checks.

Written straight from the paper's eqs. (1)-(5) and (7)-(9), as a dense 5x5 system
(numpy solve) with friction off, integrated by scipy ``solve_ivp`` at tight tolerance.
It shares nothing with ``crane_plant_fmu.model`` except the parameter values.
"""
import numpy as np
from scipy.integrate import solve_ivp


def accelerations(state, u, fw, p):
    """q'' = (x'', y'', l'', tx'', ty'') from the unsimplified equations (no friction)."""
    x, y, l, tx, ty, vx, vy, vl, wx, wy = state
    Sx, Cx, Sy, Cy = np.sin(tx), np.cos(tx), np.sin(ty), np.cos(ty)
    m, g = p["m"], p["g"]
    fwx, fwy = fw
    M = np.zeros((5, 5))
    b = np.zeros(5)
    # drive rows: J_e d'' + B_e d' = K_e u - r F, F the load part of (1)-(3) minus J_p^T F_w
    for i, a in enumerate("xyl"):
        r = p[f"r_g{a}"] * p[f"R_p{a}"]
        M[i, i] += p[f"J_e{a}"]
        b[i] += p[f"K_e{a}"] * u[i] - p[f"B_e{a}"] * state[5 + i]
    rx = p["r_gx"] * p["R_px"]
    ry = p["r_gy"] * p["R_py"]
    rl = p["r_gl"] * p["R_pl"]
    # F_x = m[x'' + l Cx Cy tx'' - l Sx Sy ty'' + Sx Cy l'' + ...] - F_wx
    M[0, :] += rx * m * np.array([1.0, 0.0, Sx * Cy, l * Cx * Cy, -l * Sx * Sy])
    b[0] -= rx * (m * (2 * Cx * Cy * vl * wx - 2 * Sx * Sy * vl * wy - 2 * l * Cx * Sy * wx * wy
                       - l * Sx * Cy * (wx ** 2 + wy ** 2)) - fwx)
    # F_y = m[y'' + l Cy ty'' + Sy l'' + 2 Cy l' ty' - l Sy ty'^2] - F_wy
    M[1, :] += ry * m * np.array([0.0, 1.0, Sy, 0.0, l * Cy])
    b[1] -= ry * (m * (2 * Cy * vl * wy - l * Sy * wy ** 2) - fwy)
    # F_l = m[l'' + Sx Cy x'' + Sy y'' - l Cy^2 tx'^2 - l ty'^2 - g Cx Cy] - (Sx Cy F_wx + Sy F_wy)
    M[2, :] += rl * m * np.array([Sx * Cy, Sy, 1.0, 0.0, 0.0])
    b[2] -= rl * (m * (-l * Cy ** 2 * wx ** 2 - l * wy ** 2 - g * Cx * Cy) - (Sx * Cy * fwx + Sy * fwy))
    # (4): l Cy tx'' + Cx x'' + 2 Cy l' tx' - 2 l Sy tx' ty' + g Sx = Cx F_wx / m
    M[3, :] = [Cx, 0.0, 0.0, l * Cy, 0.0]
    b[3] = -(2 * Cy * vl * wx - 2 * l * Sy * wx * wy + g * Sx) + Cx * fwx / m
    # (5): l ty'' + Cy y'' - Sx Sy x'' + 2 l' ty' + l Cy Sy tx'^2 + g Cx Sy = (-Sx Sy F_wx + Cy F_wy)/m
    M[4, :] = [-Sx * Sy, Cy, 0.0, 0.0, l]
    b[4] = -(2 * vl * wy + l * Cy * Sy * wx ** 2 + g * Cx * Sy) + (-Sx * Sy * fwx + Cy * fwy) / m
    return np.linalg.solve(M, b)


def simulate(p, state0, inputs, h, rtol=1e-10, atol=1e-12):
    """Integrate with inputs held over each interval [k h, (k+1) h].

    Parameters
    ----------
    p : dict
        Plant parameters by FMI name.
    state0 : sequence of 10 floats
    inputs : array (N, 5)
        u_x, u_y, u_l [V] (already within the drive limit) and f_wind_x, f_wind_y [N] per step.
    h : float
        Communication step [s].

    Returns
    -------
    array (N + 1, 10): the state at every communication point.
    """
    out = [np.asarray(state0, float)]
    s = out[0]
    for k, row in enumerate(np.asarray(inputs, float)):
        u, fw = row[:3], row[3:5]

        def f(_t, z):
            return np.concatenate([z[5:], accelerations(z, u, fw, p)])

        sol = solve_ivp(f, (k * h, (k + 1) * h), s, method="DOP853", rtol=rtol, atol=atol)
        s = sol.y[:, -1]
        out.append(s)
    return np.array(out)
