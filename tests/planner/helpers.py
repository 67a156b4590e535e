"""Helpers of the planner tests: run the core, and closed forms written straight from the spec.

The closed forms here are independent of ``planner_fmu``: they restate the paper's section 4.1
(LSPB, triangular hoist profile) and its sampled reference model (24)-(25) summed in
closed form, so a wrong formula in the planner shows up as a mismatch.
"""
from planner_fmu.model import Planner, PlannerParameters
from planner_fmu.variables import STEP_OUTPUTS

T_S = 0.01


def run_core(rates=None, n_steps=None, theta=None, tail=1, **params):
    """Run a core planner sample by sample; return (planner, rows).

    Parameters
    ----------
    rates : callable(planner) -> (omega_x, omega_y), optional
        Swing-rate estimates fed at each sample (default 0).
    theta : callable(planner) -> (theta_x, theta_y), optional
        Swing-angle estimates (default 0).
    n_steps : int, optional
        Number of samples; default: until the experiment has finished, plus ``tail``.
    tail : int
        Samples run after the experiment has finished (the final rest state).
    params
        Planner parameters overriding the paper's.

    Returns
    -------
    planner : Planner
    rows : list of dict
        One dict of ``STEP_OUTPUTS`` per sample k, plus ``k``.
    """
    planner = Planner(PlannerParameters.paper(**params))
    rows = []
    extra = 0
    while True:
        if n_steps is not None and len(rows) >= n_steps:
            break
        if n_steps is None and planner.done:
            if extra == tail:
                break
            extra += 1
        k = planner.k
        wx, wy = rates(planner) if rates else (0.0, 0.0)
        tx, ty = theta(planner) if theta else (0.0, 0.0)
        out = planner.step(1, tx, wx, ty, wy)
        row = dict(zip(STEP_OUTPUTS, out))
        row["k"] = k
        rows.append(row)
    return planner, rows


def sampled_lspb(n, d0, df, n_b, n_f, T_s=T_S):
    """Reference (position, velocity, acceleration) of one LSPB axis at sample n of a transition.

    The reference model d(k+1) = d(k) + T_s v(k), v(k+1) = v(k) + T_s a(k) driven by the LSPB
    accelerations of the paper's section 4.1, summed in closed form (no loop): with a the blend
    acceleration, after j samples of constant a from (d, v): d + j T_s v + a T_s^2 j (j-1)/2.
    """
    t_b, t_f = n_b * T_s, n_f * T_s
    s = 1.0 if df > 0 else (-1.0 if df < 0 else 0.0)
    v_r = abs(df) / (t_f - t_b)
    a_r = v_r / t_b
    # the acceleration commanded at sample n (zones are half-open intervals of samples)
    if n < n_b:
        acc = s * a_r
    elif n < n_f - n_b:
        acc = 0.0
    elif n < n_f:
        acc = -s * a_r
    else:
        acc = 0.0
    if n <= n_b:
        return d0 + s * a_r * T_s ** 2 * n * (n - 1) / 2, s * a_r * n * T_s, acc
    d_b = d0 + s * a_r * T_s ** 2 * n_b * (n_b - 1) / 2
    if n <= n_f - n_b:
        return d_b + s * v_r * (n - n_b) * T_s, s * v_r, acc
    d_c = d_b + s * v_r * (n_f - 2 * n_b) * T_s
    j = min(n, n_f) - (n_f - n_b)
    return d_c + s * (v_r * j * T_s - a_r * T_s ** 2 * j * (j - 1) / 2), s * (v_r - a_r * j * T_s), acc


def continuous_lspb(t, d0, df, t_b, t_f):
    """The continuous-time LSPB of the paper's section 4.1 at time t since the transition started."""
    s = 1.0 if df > 0 else (-1.0 if df < 0 else 0.0)
    v_r = abs(df) / (t_f - t_b)
    a_r = v_r / t_b
    if t <= t_b:
        return d0 + s * a_r * t * t / 2, s * a_r * t
    if t <= t_f - t_b:
        return d0 + s * (a_r * t_b ** 2 / 2 + v_r * (t - t_b)), s * v_r
    if t <= t_f:
        u = t_f - t
        return d0 + df - s * a_r * u * u / 2, s * a_r * u
    return d0 + df, 0.0


def sampled_hoist(n, l_low, l_high, n_b, n_f, T_s=T_S, n_d=None):
    """Rope length and rate of the triangular hoist profile at sample n of a transition.

    Lift by dl = l_low - l_high over the n_b samples of the accelerating zone (-a then +a,
    a = 4 dl / t_b^2), hold, lower over the n_d samples of the decelerating zone (+a', -a',
    a' = 4 dl / (n_d T_s)^2); summed in closed form as in :func:`sampled_lspb`.
    """
    n_d = n_b if n_d is None else n_d
    dl = l_low - l_high

    def triangle(j, n_zone, sign):
        a = sign * 4.0 * dl / (n_zone * T_s) ** 2
        h = n_zone // 2
        if j <= h:
            return a * T_s ** 2 * j * (j - 1) / 2, a * j * T_s
        d_h, v_h = a * T_s ** 2 * h * (h - 1) / 2, a * h * T_s
        i = j - h
        return d_h + i * T_s * v_h - a * T_s ** 2 * i * (i - 1) / 2, v_h - a * i * T_s

    if n <= n_b:
        d, v = triangle(n, n_b, -1.0)
        return l_low + d, v
    start_dec = n_f - n_b
    if n <= start_dec:
        return l_high, 0.0
    d, v = triangle(min(n - start_dec, n_d), n_d, +1.0)
    return l_high + d, v
