"""Variable table of the CraneLqrController FMU: inputs, outputs and parameters.

Inputs and outputs are the contract's for a controller (``cranefmi.contract``): the plant's
measurements and the planner's references in, the three voltages and the swing estimates
out.  The drive parameters are the rig's (``cranefmi.rig``, the same names and start values
as the paper controller's, so a master can give both the same values); they are the model the
LQR is designed on.  The LQR weights are this FMU's own; their start values were chosen by
simulation on the paper's experiments (``design``, docs/lqr-controller.md).
"""
import math

from cranefmi.experiment import CONTROLLER_INPUT_STARTS as _START
from cranefmi.experiment import START_L
from cranefmi.rig import drive_parameters
from cranefmi.variables import Variable, contract_input, contract_output, output, parameter

#: the role of this FMU in the contract (``cranefmi.contract``)
ROLE = "controller"

#: sampling time [s], load mass [kg], gravity [m/s^2] and drive limit [V] (the paper's)
T_S = 0.01
LOAD_MASS = 0.8
GRAVITY = 9.81
U_MAX = 24.0
#: start value of the rope-length input: where the plant starts its load (``cranefmi.experiment``) [m]
L_MEAS_START = START_L

#: LQR weights of both trolley axes: state [position error, velocity error, swing angle, swing rate]
WEIGHTS = {"q_d": 1.0e6, "q_v": 1.0e2, "q_theta": 1.0e6, "q_omega": 3.0e4, "q_d_theta": 0.0, "r_u": 1.0e-2}
#: friction compensation at rest: the feedback's sign, ramped over +-this voltage [V], while the swing
#: amplitude exceeds REST_SWING [rad] (two counts of the 4096-ppr angle encoder)
REST_FRICTION_BAND = 1.5
REST_SWING = 0.003
#: gain table: the rope lengths of both trajectories of Table 2 ([l_high, l_low] of slow, which holds fast's)
L_MIN, L_MAX, N_GRID = 0.05, 0.25, 21
#: double pole of the swing observer (the paper's Table 3 gains l1_theta = 1, l2_theta = 25 1/s put both at 0.5)
SWING_POLE = 0.5
#: the paper's Table 3: state observer gains of the trolley drives, and the hoist's state feedback and observer
TABLE_3 = {
    "x": {"l1": 42.9e-2, "l2": 26.5e-2},
    "y": {"l1": 41.5e-2, "l2": 27.7e-2},
    "l": {"k1": 38.4e2, "k2": 1.2e2, "l1": 43.5e-2, "l2": 29.7e-2},
}

_HALF_PI = math.pi / 2

VARIABLES: tuple[Variable, ...] = (
    # -- inputs: measurements of the plant at t_k ------------------------------------------
    contract_input(ROLE, "x_meas", _START["x_meas"], "measured trolley position X at t_k (encoder)"),
    contract_input(ROLE, "y_meas", _START["y_meas"], "measured trolley position Y at t_k (encoder)"),
    contract_input(ROLE, "l_meas", _START["l_meas"], "measured rope length at t_k (encoder); selects the LQR gains",
                   min=0.0, min_open=True),
    contract_input(ROLE, "theta_x_meas", _START["theta_x_meas"], "measured swing angle in X at t_k (encoder)",
                   min=-_HALF_PI, max=_HALF_PI, min_open=True, max_open=True),
    contract_input(ROLE, "theta_y_meas", _START["theta_y_meas"], "measured swing angle in Y at t_k (encoder)",
                   min=-_HALF_PI, max=_HALF_PI, min_open=True, max_open=True),
    # -- inputs: references of sample k from the planner ---------------------------------------
    contract_input(ROLE, "x_ref", _START["x_ref"], "reference trolley position X of sample k"),
    contract_input(ROLE, "v_x_ref", _START["v_x_ref"], "reference trolley velocity X of sample k; its sign selects the friction term"),
    contract_input(ROLE, "y_ref", _START["y_ref"], "reference trolley position Y of sample k"),
    contract_input(ROLE, "v_y_ref", _START["v_y_ref"], "reference trolley velocity Y of sample k; its sign selects the friction term"),
    contract_input(ROLE, "l_ref", _START["l_ref"], "reference rope length of sample k"),
    contract_input(ROLE, "v_l_ref", _START["v_l_ref"], "reference rope length rate of sample k; its sign selects the friction term"),
    contract_input(ROLE, "a_x_cmd", _START["a_x_cmd"], "commanded reference acceleration X of sample k (feedforward)"),
    contract_input(ROLE, "a_y_cmd", _START["a_y_cmd"], "commanded reference acceleration Y of sample k (feedforward)"),
    contract_input(ROLE, "a_l_cmd", _START["a_l_cmd"], "commanded reference hoisting acceleration of sample k (feedforward)"),
    # -- outputs: contract ----------------------------------------------------------------------
    contract_output(ROLE, "u_x", "armature voltage of the travelling motor: u_ff - K(l_meas) e, clipped to +-u_max"),
    contract_output(ROLE, "u_y", "armature voltage of the traversing motor: u_ff - K(l_meas) e, clipped to +-u_max"),
    contract_output(ROLE, "u_l", "armature voltage of the hoist motor: the paper's state feedback with feedforward, "
                    "clipped to +-u_max"),
    contract_output(ROLE, "theta_x_est", "swing observer angle X, prediction for t_k + h"),
    contract_output(ROLE, "omega_x_est", "swing observer rate X, prediction for t_k + h"),
    contract_output(ROLE, "theta_y_est", "swing observer angle Y, prediction for t_k + h"),
    contract_output(ROLE, "omega_y_est", "swing observer rate Y, prediction for t_k + h"),
    # -- outputs: logging ---------------------------------------------------------------------
    output("x_est", "m", "drive observer position X, prediction for t_k + h"),
    output("v_x_est", "m/s", "drive observer velocity X, prediction for t_k + h"),
    output("y_est", "m", "drive observer position Y, prediction for t_k + h"),
    output("v_y_est", "m/s", "drive observer velocity Y, prediction for t_k + h"),
    output("l_est", "m", "drive observer rope length, prediction for t_k + h"),
    output("v_l_est", "m/s", "drive observer rope length rate, prediction for t_k + h"),
    output("u_ff_x", "V", "feedforward X of sample k (0 when feedforward is off)"),
    output("u_ff_y", "V", "feedforward Y of sample k (0 when feedforward is off)"),
    output("u_ff_l", "V", "feedforward of the hoist of sample k (0 when feedforward is off)"),
    output("k_d_x", "V/m", "LQR gain on the position error X in use at sample k (interpolated at l_meas)"),
    output("k_v_x", "V.s/m", "LQR gain on the velocity error X in use at sample k"),
    output("k_d_y", "V/m", "LQR gain on the position error Y in use at sample k"),
    output("k_v_y", "V.s/m", "LQR gain on the velocity error Y in use at sample k"),
    # -- parameters: sampling and the assumed model ---------------------------------------------------
    parameter("T_s", T_S, "s", "sampling time of the design and of every sample; a doStep (t, t + h] runs "
              "the samples on the grid t_0 + j*T_s in it, the inputs held", min=0.0, min_open=True),
    *drive_parameters("x", "assumed "),
    *drive_parameters("y", "assumed "),
    *drive_parameters("l", "assumed "),
    parameter("m", LOAD_MASS, "kg", "load mass assumed by the linearized model (the rope's pull r*m*g*theta on "
              "the trolley) and by the hoist's feedforward", min=0.0, min_open=True),
    parameter("g", GRAVITY, "m/s2", "gravitational acceleration of the model", min=0.0, min_open=True),
    parameter("u_max", U_MAX, "V", "drive limit: u is clipped to +-u_max and the clipped value feeds the observers",
              min=0.0, min_open=True),
    parameter("feedforward", True, None, "drive feedforward (the paper's eq. 27 with the Coulomb friction as its "
              "disturbance) on (true) or u_ff = 0 (false)", type="Boolean"),
    # -- parameters: the LQR ---------------------------------------------------------------------------
    parameter("q_d", WEIGHTS["q_d"], None, "LQR weight Q[0,0] on the trolley position error [1/m^2]; Q must be "
              "positive semidefinite (refused at initialization otherwise)"),
    parameter("q_v", WEIGHTS["q_v"], None, "LQR weight Q[1,1] on the trolley velocity error [s^2/m^2]"),
    parameter("q_theta", WEIGHTS["q_theta"], None, "LQR weight Q[2,2] on the swing angle [1/rad^2]"),
    parameter("q_omega", WEIGHTS["q_omega"], None, "LQR weight Q[3,3] on the swing rate [s^2/rad^2]"),
    parameter("q_d_theta", WEIGHTS["q_d_theta"], None, "LQR cross weight Q[0,2] = Q[2,0] of position error and "
              "swing angle [1/(m.rad)]; Q is positive semidefinite only if q_d_theta^2 <= q_d*q_theta"),
    parameter("r_u", WEIGHTS["r_u"], None, "LQR weight R on the voltage [1/V^2]; must be > 0 (refused at "
              "initialization otherwise)"),
    parameter("l_min", L_MIN, "m", "shortest rope length of the gain table (gains are clamped below it)"),
    parameter("l_max", L_MAX, "m", "longest rope length of the gain table (gains are clamped above it)"),
    parameter("n_grid", N_GRID, None, "number of rope lengths of the gain table, evenly spaced over "
              "[l_min, l_max]; the gain is interpolated linearly between them", type="Integer"),
    parameter("quasi_static_swing", True, None, "measure the swing angle error from the quasi-static lean "
              "-a_cmd/g of the commanded acceleration (true) or from 0 (false)", type="Boolean"),
    parameter("rest_friction_band", REST_FRICTION_BAND, "V", "at rest (v_ref = 0) the friction feedforward takes "
              "the sign of the LQR feedback, ramped over +-this voltage; 0 = no friction feedforward at rest; "
              "must be >= 0 (refused at initialization otherwise)"),
    parameter("rest_swing", REST_SWING, "rad", "the friction feedforward at rest acts only while the swing "
              "amplitude estimate is at least this angle (below it the trolley may stick); must be >= 0"),
    # -- parameters: observers and the hoist ------------------------------------------------------------
    parameter("swing_pole", SWING_POLE, "1", "double pole p of the swing observer (a tracker of theta_meas): "
              "gains 1 - p^2 on the angle, (1 - p)^2/T_s on the rate; 0 <= p < 1 (refused otherwise)"),
    parameter("l1_x", TABLE_3["x"]["l1"], "1", "drive observer gain on the position estimate X (the paper's Table 3)"),
    parameter("l2_x", TABLE_3["x"]["l2"], "1/s", "drive observer gain on the velocity estimate X (Table 3)"),
    parameter("l1_y", TABLE_3["y"]["l1"], "1", "drive observer gain on the position estimate Y (Table 3)"),
    parameter("l2_y", TABLE_3["y"]["l2"], "1/s", "drive observer gain on the velocity estimate Y (Table 3)"),
    parameter("k1_l", TABLE_3["l"]["k1"], "V/m", "hoist state feedback gain on the rope length error (Table 3)"),
    parameter("k2_l", TABLE_3["l"]["k2"], "V.s/m", "hoist state feedback gain on the rope rate error (Table 3)"),
    parameter("l1_l", TABLE_3["l"]["l1"], "1", "hoist observer gain on the length estimate (Table 3)"),
    parameter("l2_l", TABLE_3["l"]["l2"], "1/s", "hoist observer gain on the rate estimate (Table 3)"),
)

#: names of the inputs in the order ``LqrController.sample`` takes them
INPUTS: tuple[str, ...] = tuple(v.name for v in VARIABLES if v.causality == "input")
#: names of the outputs in the order ``LqrController.outputs()`` returns them
OUTPUTS: tuple[str, ...] = tuple(v.name for v in VARIABLES if v.causality == "output")
