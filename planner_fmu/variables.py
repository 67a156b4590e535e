"""Variable table of the CranePlanner FMU: inputs, outputs, parameters, and the paper's values.

Start values are the paper's (Khatamianfar & Savkin 2019): the two trajectories of Table 2,
the swing gains k_theta of Table 3, the rig's limits v_max, a_max of section 6.2 and the
experiment of section 6.2 (three repetitions of forward and return, 4 s dwell).
This module is the only place they are written.

The trajectory selector and its overrides
-----------------------------------------
``trajectory`` (Integer) selects a row of Table 2: 0 = slow, 1 = fast (the default, because
its l_low = 0.20 m is the plant's default initial rope length, so the three FMUs with no
configuration start consistently).  The two rows differ only in t_b, t_f, l_low and l_high;
those four are parameters whose start value 0 means "take it from the selected row" and any
other value overrides that one value.  0 is never a valid value of any of them (times and
rope lengths are > 0), so the sentinel cannot hide a real setting; a negative value is
refused with a message.  The positions x0, y0, xf, yf are the same in both rows and are
plain parameters.  The cruise speeds and accelerations a_r, v_r, a_lr, v_lr of Table 2 are
*derived* from positions and times (v_r = |d_f|/(t_f - t_b), a_r = v_r/t_b,
a_lr = 4*dl/t_b^2, v_lr = 2*dl/t_b; the table's rows satisfy these), so they are not
parameters -- setting them too would over-determine the plan -- but ``plan_*`` outputs.
"""
import math

# Table 2 (its rows TABLE_2, the ``trajectory`` index TRAJECTORIES, the trolley's start X0, Y0
# and goal XF, YF) is cranefmi.experiment's: the plant and the controllers start from it too
from cranefmi.experiment import TABLE_2 as TABLE_2
from cranefmi.experiment import TRAJECTORIES as TRAJECTORIES
from cranefmi.experiment import X0 as X0
from cranefmi.experiment import XF as XF
from cranefmi.experiment import Y0 as Y0
from cranefmi.experiment import YF as YF
from cranefmi.sampling import MULTIPLE_RTOL as MULTIPLE_RTOL  # re-exported: the tolerance of "a whole multiple of T_s"
from cranefmi.variables import Variable, contract_input, contract_output, output, parameter

#: section 6.2: repetitions of (forward, dwell, return, dwell) and the dwell [s]
REPETITIONS = 3
DWELL = 4.0
#: Table 3: load swing control gains k_theta_x, k_theta_y [m/(s.rad)]
K_THETA = 0.17
#: rig limits for travelling and traversing: speed [m/s], acceleration [m/s^2]
V_MAX = 0.3
A_MAX = 0.2
#: sampling time [s]
T_S = 0.01

#: value of t_b, t_f, l_low, l_high that means "from the selected trajectory"
FROM_TRAJECTORY = 0.0
#: eq. (43): output strict passivity needs k_theta >= EQ43_FACTOR * |l_dot|_max
EQ43_FACTOR = 1.5
# the relative tolerance of "a duration is a whole multiple of T_s" is MULTIPLE_RTOL, imported
# above from cranefmi.sampling (1e-9): the one every core uses for its step sizes too
#: the paper's bound on the cycles of the re-planning flowchart (section 5, Fig. 6)
REPLAN_MAX_CYCLES = 15

#: ``zone`` codes
ZONE_REST, ZONE_ACCELERATING, ZONE_CONSTANT, ZONE_DECELERATING = 0, 1, 2, 3
#: ``replan_branch`` codes: which branch of Fig. 6 the latest re-planning took
BRANCH_NOT_YET = -1        # no decelerating zone reached yet
BRANCH_NONE = 0            # no violation: t_b' = t_b
BRANCH_VELOCITY = 1        # v_max violated: t_b' from v_max
BRANCH_ACCELERATION = 2    # a_max violated: t_b' from the planned cruise speeds
BRANCH_BOTH = 3            # v_max violated, then a_max with the longer t_b': cruise-speed fallback

#: the role of this FMU in the contract (``cranefmi.contract``)
ROLE = "planner"

_HALF_PI = math.pi / 2
_SENTINEL = "0 (start value) = from the selected trajectory"

VARIABLES: tuple[Variable, ...] = (
    # -- outputs of sample k, written every step (contiguous: the slave writes them as one slice)
    contract_output(ROLE, "x_ref", "reference trolley position X of sample k, d_ref(k) of eq. 24", start=X0),
    contract_output(ROLE, "v_x_ref", "reference trolley velocity X of sample k, v_ref(k) of eq. 24"),
    contract_output(ROLE, "y_ref", "reference trolley position Y of sample k, d_ref(k) of eq. 24", start=Y0),
    contract_output(ROLE, "v_y_ref", "reference trolley velocity Y of sample k, v_ref(k) of eq. 24"),
    contract_output(ROLE, "l_ref", "reference rope length of sample k, d_ref(k) of eq. 24",
                    start=TABLE_2["fast"]["l_low"]),
    contract_output(ROLE, "v_l_ref", "reference rope length rate of sample k, v_ref(k) of eq. 24"),
    contract_output(ROLE, "a_x_cmd", "commanded reference acceleration X of sample k, uc_x(k) = a_x_ref + "
                    "a_x_corr (accelerating, constant zones) or the re-planned a_xc (decelerating zone)"),
    contract_output(ROLE, "a_y_cmd", "commanded reference acceleration Y of sample k, uc_y(k) = a_y_ref + "
                    "a_y_corr (accelerating, constant zones) or the re-planned a_yc (decelerating zone)"),
    contract_output(ROLE, "a_l_cmd", "commanded reference hoisting acceleration of sample k, uc_l(k): "
                    "triangular profile, descent re-planned over t_b'"),
    contract_output(ROLE, "a_x_ref", "planned (uncorrected, not re-planned) LSPB acceleration X of sample k"),
    contract_output(ROLE, "a_y_ref", "planned (uncorrected, not re-planned) LSPB acceleration Y of sample k"),
    output("a_x_corr", "m/s2", "load swing control correction X of sample k, "
           "k_theta_x*omega_x/(Cx*Cy) (eq. 39); 0 outside the accelerating and constant zones"),
    output("a_y_corr", "m/s2", "load swing control correction Y of sample k, "
           "k_theta_y*(Sx*Sy*omega_x + Cx*Cy*omega_y)/(Cx*Cy^2) (eq. 39); 0 outside the accelerating "
           "and constant zones"),
    contract_output(ROLE, "t_b_replan", "decelerating time t_b' of the current (or latest) decelerating zone; "
                    "t_b until the first re-planning", start=TABLE_2["fast"]["t_b"]),
    contract_output(ROLE, "zone", "zone of sample k: 0 rest (dwell, finished), 1 accelerating, 2 constant "
                    "velocity, 3 decelerating", start=ZONE_ACCELERATING, min=0, max=3),
    contract_output(ROLE, "transition", "transition of sample k, 1-based: odd = forward (start to goal), "
                    "even = return; kept during the dwell that follows", start=1, min=1),
    contract_output(ROLE, "replan_branch", "branch of Fig. 6 taken by the latest re-planning: -1 none yet, "
                    "0 no violation, 1 v_max violated (longer t_b'), 2 a_max violated (cruise-speed fallback), "
                    "3 both", start=BRANCH_NOT_YET, min=-1, max=3),
    contract_output(ROLE, "replan_count", "number of decelerating zones re-planned with a longer t_b' "
                    "(flag = 1 of Fig. 6) so far", start=0, min=0),
    contract_output(ROLE, "t_end", "end of the experiment (after the last dwell); moves later by t_b' - t_b "
                    "at every extended decelerating zone"),
    contract_output(ROLE, "finished", "true after the doStep that reaches t_end (t_k + h >= t_end): a master "
                    "that stops when it reads true has simulated exactly up to t_end", start=False),
    # -- outputs: the effective plan (constant once initialized) -----------------------------------
    output("plan_t_b", "s", "accelerating (and planned decelerating) time t_b in use"),
    output("plan_t_f", "s", "duration t_f of one planned transition in use"),
    output("plan_l_low", "m", "rope length l_low in use (start and end of every transition)"),
    output("plan_l_high", "m", "rope length l_high in use (reached at the end of the accelerating zone)"),
    output("plan_v_rx", "m/s", "planned cruise speed X, v_r = |xf - x0|/(t_f - t_b)"),
    output("plan_v_ry", "m/s", "planned cruise speed Y, v_r = |yf - y0|/(t_f - t_b)"),
    output("plan_a_rx", "m/s2", "planned blend acceleration X, a_r = v_r/t_b"),
    output("plan_a_ry", "m/s2", "planned blend acceleration Y, a_r = v_r/t_b"),
    output("plan_v_lr", "m/s", "planned peak hoisting speed, v_lr = 2*|l_low - l_high|/t_b = |l_dot|max of eq. 43"),
    output("plan_a_lr", "m/s2", "planned hoisting acceleration, a_lr = 4*|l_low - l_high|/t_b^2"),
    # -- inputs: the controller's swing observer, predictions for t_k ---------------------------
    contract_input(ROLE, "theta_x_est", 0.0, "estimated swing angle X at t_k (controller's prediction "
                   "xi_hat(k))", min=-_HALF_PI, max=_HALF_PI, min_open=True, max_open=True),
    contract_input(ROLE, "omega_x_est", 0.0, "estimated swing rate X at t_k (controller's prediction xi_hat(k))"),
    contract_input(ROLE, "theta_y_est", 0.0, "estimated swing angle Y at t_k (controller's prediction "
                   "xi_hat(k))", min=-_HALF_PI, max=_HALF_PI, min_open=True, max_open=True),
    contract_input(ROLE, "omega_y_est", 0.0, "estimated swing rate Y at t_k (controller's prediction xi_hat(k))"),
    # -- parameters: trajectory ------------------------------------------------------------------
    parameter("trajectory", 1, None, "row of Table 2: 0 slow (t_b 4 s, t_f 9 s, l 0.25/0.05 m), "
              "1 fast (t_b 2 s, t_f 5 s, l 0.20/0.10 m)", type="Integer", min=0, max=len(TRAJECTORIES) - 1),
    parameter("t_b", FROM_TRAJECTORY, "s", f"blend (accelerating) time of each transition; {_SENTINEL}; "
              "t_b/2 must be a multiple of T_s", min=0.0),
    parameter("t_f", FROM_TRAJECTORY, "s", f"duration of each transition; {_SENTINEL}; a multiple of T_s, "
              ">= 2*t_b", min=0.0),
    parameter("l_low", FROM_TRAJECTORY, "m", f"rope length at the start and end of every transition; "
              f"{_SENTINEL}; must be > 0"),
    parameter("l_high", FROM_TRAJECTORY, "m", f"rope length at the end of the accelerating zone (load "
              f"lifted); {_SENTINEL}; must be > 0"),
    parameter("x0", X0, "m", "trolley start X of the forward transitions (the load starts at rest there)"),
    parameter("y0", Y0, "m", "trolley start Y of the forward transitions"),
    parameter("xf", XF, "m", "trolley goal X of the forward transitions (start of the returns)"),
    parameter("yf", YF, "m", "trolley goal Y of the forward transitions (start of the returns)"),
    # -- parameters: experiment -------------------------------------------------------------------
    parameter("repetitions", REPETITIONS, None, "number of (forward, dwell, return, dwell) cycles",
              type="Integer", min=1),
    parameter("dwell", DWELL, "s", "rest after every transition; a multiple of T_s", min=0.0),
    # -- parameters: load swing control -----------------------------------------------------------
    parameter("swing_control", True, None, "load swing control a_corr = K_theta*H_theta^-1*theta_dot in the "
              "accelerating and constant zones (true, Scenario III) or off (false)", type="Boolean"),
    parameter("k_theta_x", K_THETA, "m/(s.rad)", "swing control gain in X (K_theta = diag(k_theta_x, k_theta_y)); "
              "eq. 43 needs k_theta_x >= 1.5*|l_dot|max", min=0.0),
    parameter("k_theta_y", K_THETA, "m/(s.rad)", "swing control gain in Y; eq. 43 needs k_theta_y >= 1.5*|l_dot|max",
              min=0.0),
    parameter("enforce_eq43", True, None, "refuse (true) a plan whose swing gains break eq. 43, or run it and "
              "log a warning (false); not checked when swing_control is false", type="Boolean"),
    # -- parameters: limits and sampling ------------------------------------------------------------
    parameter("v_max", V_MAX, "m/s", "largest admissible trolley speed (travelling and traversing)",
              min=0.0, min_open=True),
    parameter("a_max", A_MAX, "m/s2", "largest admissible trolley acceleration (travelling and traversing)",
              min=0.0, min_open=True),
    parameter("T_s", T_S, "s", "sampling time; a doStep (t, t + h] runs the samples on the grid t_0 + j*T_s in it, the inputs held",
              min=0.0, min_open=True),
)

#: outputs written every step, in table order (the order ``Planner.step`` returns them)
STEP_OUTPUTS: tuple[str, ...] = (
    "x_ref", "v_x_ref", "y_ref", "v_y_ref", "l_ref", "v_l_ref", "a_x_cmd", "a_y_cmd", "a_l_cmd",
    "a_x_ref", "a_y_ref", "a_x_corr", "a_y_corr", "t_b_replan", "zone", "transition",
    "replan_branch", "replan_count", "t_end", "finished",
)
#: outputs that describe the plan, written once at initialization (``Plan.outputs()`` order)
PLAN_OUTPUTS: tuple[str, ...] = (
    "plan_t_b", "plan_t_f", "plan_l_low", "plan_l_high", "plan_v_rx", "plan_v_ry",
    "plan_a_rx", "plan_a_ry", "plan_v_lr", "plan_a_lr",
)
INPUTS: tuple[str, ...] = tuple(v.name for v in VARIABLES if v.causality == "input")
OUTPUTS: tuple[str, ...] = tuple(v.name for v in VARIABLES if v.causality == "output")
if OUTPUTS != STEP_OUTPUTS + PLAN_OUTPUTS:  # the slave writes both groups as slices of the table
    raise ValueError("the table's outputs must be STEP_OUTPUTS followed by PLAN_OUTPUTS, in that order")
