"""Input profiles shared by the plant tests and the plant benchmark."""
import numpy as np

H = 0.01


def accuracy_profile(duration=10.0, h=H):
    """Open-loop steps and ramps on all three axes plus a wind force, sampled per step.

    Returns an array (N, 5): u_x, u_y, u_l [V], f_wind_x, f_wind_y [N], held over each step.
    The hoist voltage stays near the holding value (about -1 V) so the rope stays in range.
    """
    t = np.arange(int(round(duration / h))) * h
    u_x = np.where(t < 2.0, 6.0, np.where(t < 4.0, -5.0, 3.0 * np.sin(t)))
    u_y = np.clip(4.0 * (t - 1.0), -8.0, 8.0) * np.where(t < 6.0, 1.0, -1.0)
    u_l = -0.98 + np.where((t > 1.0) & (t < 3.0), -2.0, np.where((t > 5.0) & (t < 6.0), 1.5, 0.0)) + 0.03 * t
    f_x = 0.2 * np.sin(0.5 * t)
    f_y = np.where((t > 7.0) & (t < 8.0), -0.3, 0.0)
    return np.stack([u_x, u_y, u_l, f_x, f_y], axis=1)
