"""The paper's experiment where every role starts it: Table 2 and the state at the default start.

The planner plans from Table 2, the plant starts its load at rest where the planner's first
transition starts, and the controller's inputs start at what those two output after
initialization at the default parameters.  A host that takes an input's declared start value
for its first step (instead of the producer's initial output) then sees the same values as
one that passes the outputs on: no voltage kick, no swing transient.  The numbers are written
here once; the planner's, the plant's and the controllers' variable tables take them from here.
"""
from __future__ import annotations

#: Table 2 rows that differ between the trajectories: t_b [s], t_f [s], l_low [m], l_high [m].
#: The published Table 2 prints l_low = 2e-2 m for the fast hoist; 0.20 m is the value
#: consistent with the row's own a_lr, v_lr and t_b (a_lr = 4*dl/t_b^2, v_lr = 2*dl/t_b).
TABLE_2 = {
    "slow": {"t_b": 4.0, "t_f": 9.0, "l_low": 0.25, "l_high": 0.05},
    "fast": {"t_b": 2.0, "t_f": 5.0, "l_low": 0.20, "l_high": 0.10},
}
#: values of the planner's ``trajectory``: index -> row of TABLE_2
TRAJECTORIES = ("slow", "fast")
#: the row the FMUs start with (the fast trajectory, the paper's Scenario III)
DEFAULT_TRAJECTORY = "fast"
#: Table 2, common to both rows: trolley start and goal [m]
X0 = Y0 = 0.05
XF = YF = 0.50

#: where the load starts, at rest: trolley X, Y and rope length [m]
START_X, START_Y, START_L = X0, Y0, TABLE_2[DEFAULT_TRAJECTORY]["l_low"]


def _sign(value: float) -> float:
    return 1.0 if value > 0.0 else (-1.0 if value < 0.0 else 0.0)


def first_commands(trajectory: str = DEFAULT_TRAJECTORY) -> tuple[float, float, float]:
    r"""The planner's commanded accelerations of sample 0, :math:`u_c(0)` [m/s^2], for X, Y, hoist.

    At sample 0 the load is at rest, so the swing correction is 0 and :math:`u_c` is the plan's:
    the LSPB blend :math:`a_r = v_r / t_b`, :math:`v_r = |d_f - d_0| / (t_f - t_b)`, towards the
    goal, and the first half of the hoist's triangular profile, :math:`-a_{lr}` with
    :math:`a_{lr} = 4 |l_{low} - l_{high}| / t_b^2` towards :math:`l_{high}`.
    """
    row = TABLE_2[trajectory]
    t_b, t_f = row["t_b"], row["t_f"]
    a_x = _sign(XF - X0) * abs(XF - X0) / (t_f - t_b) / t_b
    a_y = _sign(YF - Y0) * abs(YF - Y0) / (t_f - t_b) / t_b
    dl = row["l_high"] - row["l_low"]
    a_l = _sign(dl) * 4.0 * abs(dl) / (t_b * t_b)
    return a_x, a_y, a_l


#: the start value of each controller input: the producers' outputs after initialization at
#: the default parameters (the plant at rest at the start, the planner's sample 0)
CONTROLLER_INPUT_STARTS: dict[str, float] = {
    "x_meas": START_X, "y_meas": START_Y, "l_meas": START_L, "theta_x_meas": 0.0, "theta_y_meas": 0.0,
    "x_ref": START_X, "v_x_ref": 0.0, "y_ref": START_Y, "v_y_ref": 0.0, "l_ref": START_L, "v_l_ref": 0.0,
    **dict(zip(("a_x_cmd", "a_y_cmd", "a_l_cmd"), first_commands())),
}
