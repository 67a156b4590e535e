"""The paper's experiment where every role starts it: Table 2 and the state at the default start.

The planner plans from Table 2, the plant starts its load at rest where the planner's first
transition starts, and the controller's required inputs start at what those two output after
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


#: the start value of each controller input.  A required signal starts at its producer's output
#: after initialization at the default parameters (the plant at rest at the start, the planner's
#: sample 0).  An optional one, the commanded accelerations, starts at 0: an input that nothing
#: feeds keeps its start value for the whole run (a planner without commands), where anything
#: but 0 would be a phantom acceleration in every feedforward; a host that steps from the
#: declared starts sees the commands one sample late (0.4 V of feedforward at the first sample).
CONTROLLER_INPUT_STARTS: dict[str, float] = {
    "x_meas": START_X, "y_meas": START_Y, "l_meas": START_L, "theta_x_meas": 0.0, "theta_y_meas": 0.0,
    "x_ref": START_X, "v_x_ref": 0.0, "y_ref": START_Y, "v_y_ref": 0.0, "l_ref": START_L, "v_l_ref": 0.0,
    "a_x_cmd": 0.0, "a_y_cmd": 0.0, "a_l_cmd": 0.0,
}
