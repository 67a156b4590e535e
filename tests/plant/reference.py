"""Independent statements of the plant equations for cross-checks.

* :func:`accelerations`: written straight from the paper's eqs. (1)-(5) and (7)-(9), as a
  dense 5x5 system (numpy solve) with friction off, with the load's centre of mass at the
  pendulum length ``L = l + l_hook`` (the paper's ``l`` wherever it is a length of the
  pendulum; ``l'``, ``l''`` stay, as ``L' = l'``);
* :func:`lagrange_accelerations`: Lagrange's equations of the same system from nothing but
  the load's position ``p(q)`` (a point mass at ``L`` along the rope direction), its kinetic
  and potential energy, and the drives' generalized forces, differentiated numerically;
* :func:`simulate`: :func:`accelerations` integrated by scipy ``solve_ivp`` (DOP853) at tight
  tolerance.

They share nothing with ``crane_plant_fmu.model`` except the parameter values.
"""
import numpy as np
from scipy.integrate import solve_ivp


def accelerations(state, u, fw, p):
    """q'' = (x'', y'', l'', tx'', ty'') from the unsimplified equations (no friction)."""
    x, y, l, tx, ty, vx, vy, vl, wx, wy = state
    L = l + p.get("l_hook", 0.0)     # the pendulum length; l itself appears only as l', l''
    Sx, Cx, Sy, Cy = np.sin(tx), np.cos(tx), np.sin(ty), np.cos(ty)
    m, g = p["m"], p["g"]
    fwx, fwy = fw
    M = np.zeros((5, 5))
    b = np.zeros(5)
    # drive rows: J_e d'' + B_e d' = K_e u - r F, F the load part of (1)-(3) minus J_p^T F_w
    for i, a in enumerate("xyl"):
        M[i, i] += p[f"J_e{a}"]
        b[i] += p[f"K_e{a}"] * u[i] - p[f"B_e{a}"] * state[5 + i]
    rx = p["r_gx"] * p["R_px"]
    ry = p["r_gy"] * p["R_py"]
    rl = p["r_gl"] * p["R_pl"]
    # F_x = m[x'' + L Cx Cy tx'' - L Sx Sy ty'' + Sx Cy l'' + ...] - F_wx
    M[0, :] += rx * m * np.array([1.0, 0.0, Sx * Cy, L * Cx * Cy, -L * Sx * Sy])
    b[0] -= rx * (m * (2 * Cx * Cy * vl * wx - 2 * Sx * Sy * vl * wy - 2 * L * Cx * Sy * wx * wy
                       - L * Sx * Cy * (wx ** 2 + wy ** 2)) - fwx)
    # F_y = m[y'' + L Cy ty'' + Sy l'' + 2 Cy l' ty' - L Sy ty'^2] - F_wy
    M[1, :] += ry * m * np.array([0.0, 1.0, Sy, 0.0, L * Cy])
    b[1] -= ry * (m * (2 * Cy * vl * wy - L * Sy * wy ** 2) - fwy)
    # F_l = m[l'' + Sx Cy x'' + Sy y'' - L Cy^2 tx'^2 - L ty'^2 - g Cx Cy] - (Sx Cy F_wx + Sy F_wy)
    M[2, :] += rl * m * np.array([Sx * Cy, Sy, 1.0, 0.0, 0.0])
    b[2] -= rl * (m * (-L * Cy ** 2 * wx ** 2 - L * wy ** 2 - g * Cx * Cy) - (Sx * Cy * fwx + Sy * fwy))
    # (4): L Cy tx'' + Cx x'' + 2 Cy l' tx' - 2 L Sy tx' ty' + g Sx = Cx F_wx / m
    M[3, :] = [Cx, 0.0, 0.0, L * Cy, 0.0]
    b[3] = -(2 * Cy * vl * wx - 2 * L * Sy * wx * wy + g * Sx) + Cx * fwx / m
    # (5): L ty'' + Cy y'' - Sx Sy x'' + 2 l' ty' + L Cy Sy tx'^2 + g Cx Sy = (-Sx Sy F_wx + Cy F_wy)/m
    M[4, :] = [-Sx * Sy, Cy, 0.0, 0.0, L]
    b[4] = -(2 * vl * wy + L * Cy * Sy * wx ** 2 + g * Cx * Sy) + (-Sx * Sy * fwx + Cy * fwy) / m
    return np.linalg.solve(M, b)


def load_position(q, p):
    """The load's centre of mass: at ``L = l + l_hook`` from the trolley along the rope.

    The rope direction is (Sx Cy, Sy, -Cx Cy): theta_x swings it in the x-z plane, theta_y out
    of it.  Works on complex ``q`` (for the complex-step derivatives below).
    """
    x, y, l, tx, ty = q
    L = l + p.get("l_hook", 0.0)
    return np.array([x + L * np.sin(tx) * np.cos(ty), y + L * np.sin(ty), -L * np.cos(tx) * np.cos(ty)])


def _jacobian(q, p, step=1e-30):
    """dp/dq (3x5) by complex steps: exact to rounding."""
    q = np.asarray(q, complex)
    cols = []
    for j in range(5):
        dq = np.zeros(5, complex)
        dq[j] = 1j * step
        cols.append(load_position(q + dq, p).imag / step)
    return np.array(cols).T


def lagrange_accelerations(state, u, fw, p, eps=1e-5):
    """q'' from Lagrange's equations, derived numerically from the load's position alone.

    T = sum_i (J_ei/r_i) d_i'^2 / 2 + m |p'|^2 / 2 with p' = J q' (J = dp/dq), V = m g p_z, the
    drives' generalized forces (K_ei u_i - B_ei d_i')/r_i on x, y, l and the wind J^T F_w on the
    load.  With d/dt(dT/dq') - dT/dq = M q'' + m J^T (J' q') (the other terms cancel):

        (diag(J_e/r, 0, 0) + m J^T J) q'' = Q - m J^T (J' q') - m g J^T e_z + J^T F_w,

    J' q' (the second derivative of p along q') by central differences of the Jacobian: about
    1e-10 relative, far below what it checks.
    """
    q, qd = np.asarray(state[:5], float), np.asarray(state[5:], float)
    m, g = p["m"], p["g"]
    J = _jacobian(q, p)
    Jdot_qd = (_jacobian(q + eps * qd, p) - _jacobian(q - eps * qd, p)) @ qd / (2 * eps)
    drive_mass = np.zeros((5, 5))
    Q = np.zeros(5)
    for i, a in enumerate("xyl"):
        r = p[f"r_g{a}"] * p[f"R_p{a}"]
        drive_mass[i, i] = p[f"J_e{a}"] / r
        Q[i] = (p[f"K_e{a}"] * u[i] - p[f"B_e{a}"] * qd[i]) / r
    M = drive_mass + m * J.T @ J
    rhs = Q - m * J.T @ Jdot_qd - m * g * J.T @ np.array([0.0, 0.0, 1.0]) + J.T @ np.array([fw[0], fw[1], 0.0])
    return np.linalg.solve(M, rhs)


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

        def f(_t, z, u=u, fw=fw):
            return np.concatenate([z[5:], accelerations(z, u, fw, p)])

        sol = solve_ivp(f, (k * h, (k + 1) * h), s, method="DOP853", rtol=rtol, atol=atol)
        s = sol.y[:, -1]
        out.append(s)
    return np.array(out)
