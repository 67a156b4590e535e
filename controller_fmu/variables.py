"""Variable table of the CraneController FMU: inputs, outputs and parameters.

Parameter start values are the paper's (Khatamianfar & Savkin 2019): the drive model of
Table 1 (from ``cranefmi.rig``, shared with the plant), the gains of Table 3, T_s = 0.01 s,
m = 0.8 kg, g = 9.81 m/s^2 and the 24 V drive limit, the others written only here.

The drive parameters here are the controller's *assumed* model (the one it designs its
ZOH model, observer and feedforward with).  They carry the same names as the plant's
parameters so that a master can give both the same values, but they are a separate
configuration: a controller with a mismatched model is a legitimate experiment.  The inputs and
outputs of the contract take their names, units and types from ``cranefmi.contract``.
"""
import math

from cranefmi.experiment import CONTROLLER_INPUT_STARTS as _START
from cranefmi.experiment import START_L
from cranefmi.rig import AXES as _AXES
from cranefmi.rig import drive_parameters
from cranefmi.variables import Variable, contract_input, contract_output, output, parameter

#: the role of this FMU in the contract (``cranefmi.contract``)
ROLE = "controller"

_SWING = {"x": "X", "y": "Y"}

#: Table 3: axis -> (k1 [V/m], k2 [V.s/m], l1 [-], l2 [1/s])
TABLE_3_AXES = {
    "x": (12.9e2, 1.1e2, 42.9e-2, 26.5e-2),
    "y": (25.9e2, 1.2e2, 41.5e-2, 27.7e-2),
    "l": (38.4e2, 1.2e2, 43.5e-2, 29.7e-2),
}

#: Table 3: swing axis -> (l1_theta [-], l2_theta [1/s]) of the high-gain swing observer (29)-(30)
TABLE_3_SWING = {
    "x": (1.0, 25.0),
    "y": (1.0, 25.0),
}

#: the paper's sampling time [s], load mass [kg], gravity [m/s^2] and drive limit [V]
T_S = 0.01
LOAD_MASS = 0.8
GRAVITY = 9.81
U_MAX = 24.0

#: start value of the rope-length input: where the plant starts its load (``cranefmi.experiment``) [m]
L_MEAS_START = START_L

_HALF_PI = math.pi / 2


def _gain_parameters(axis: str) -> list[Variable]:
    k1, k2, l1, l2 = TABLE_3_AXES[axis]
    name = _AXES[axis]
    return [
        parameter(f"k1_{axis}", k1, "V/m", f"state-feedback gain on the position error of the {name} axis, K = [k1, k2] (eq. 22)"),
        parameter(f"k2_{axis}", k2, "V.s/m", f"state-feedback gain on the velocity error of the {name} axis, K = [k1, k2] (eq. 22)"),
        parameter(f"l1_{axis}", l1, "1", f"observer gain on the position estimate of the {name} axis, L = [l1, l2]^T (eq. 23)"),
        parameter(f"l2_{axis}", l2, "1/s", f"observer gain on the velocity estimate of the {name} axis, L = [l1, l2]^T (eq. 23)"),
    ]


def _swing_parameters(axis: str) -> list[Variable]:
    l1, l2 = TABLE_3_SWING[axis]
    name = _SWING[axis]
    return [
        parameter(f"l1_theta_{axis}", l1, "1",
                  f"swing observer gain on the angle estimate in {name}, L_O = [l1_theta, l2_theta]^T (eq. 29)"),
        parameter(f"l2_theta_{axis}", l2, "1/s",
                  f"swing observer gain on the rate estimate in {name}, L_O = [l1_theta, l2_theta]^T (eq. 29)"),
    ]


VARIABLES: tuple[Variable, ...] = (
    # -- inputs: measurements of the plant at t_k ------------------------------------------
    contract_input(ROLE, "x_meas", _START["x_meas"], "measured trolley position X at t_k (encoder)"),
    contract_input(ROLE, "y_meas", _START["y_meas"], "measured trolley position Y at t_k (encoder)"),
    contract_input(ROLE, "l_meas", _START["l_meas"], "measured rope length at t_k (encoder); enters f_d_hat "
                   "(eqs. 12-14)", min=0.0, min_open=True),
    contract_input(ROLE, "theta_x_meas", _START["theta_x_meas"], "measured swing angle in X at t_k (encoder)",
                   min=-_HALF_PI, max=_HALF_PI, min_open=True, max_open=True),
    contract_input(ROLE, "theta_y_meas", _START["theta_y_meas"], "measured swing angle in Y at t_k (encoder)",
                   min=-_HALF_PI, max=_HALF_PI, min_open=True, max_open=True),
    # -- inputs: references of sample k from the planner ---------------------------------------
    contract_input(ROLE, "x_ref", _START["x_ref"], "reference trolley position X, d_ref(k) of s_ref = [d_ref, v_ref]"),
    contract_input(ROLE, "v_x_ref", _START["v_x_ref"], "reference trolley velocity X, v_ref(k); its sign selects the "
                   "friction term"),
    contract_input(ROLE, "y_ref", _START["y_ref"], "reference trolley position Y, d_ref(k)"),
    contract_input(ROLE, "v_y_ref", _START["v_y_ref"], "reference trolley velocity Y, v_ref(k); its sign selects the "
                   "friction term"),
    contract_input(ROLE, "l_ref", _START["l_ref"], "reference rope length, d_ref(k)"),
    contract_input(ROLE, "v_l_ref", _START["v_l_ref"], "reference rope length rate, v_ref(k); its sign selects the "
                   "friction term"),
    contract_input(ROLE, "a_x_cmd", _START["a_x_cmd"], "commanded reference acceleration X, uc_x(k) (eq. 24); x'' in f_d_hat"),
    contract_input(ROLE, "a_y_cmd", _START["a_y_cmd"], "commanded reference acceleration Y, uc_y(k) (eq. 24); y'' in f_d_hat"),
    contract_input(ROLE, "a_l_cmd", _START["a_l_cmd"], "commanded reference hoisting acceleration, uc_l(k) (eq. 24); l'' in "
                   "f_d_hat"),
    # -- outputs: contract ----------------------------------------------------------------------
    contract_output(ROLE, "u_x", "armature voltage of the travelling motor, u(k) = K (s_ref - s_hat) + u_ff "
                    "clipped to +-u_max"),
    contract_output(ROLE, "u_y", "armature voltage of the traversing motor, u(k) = K (s_ref - s_hat) + u_ff "
                    "clipped to +-u_max"),
    contract_output(ROLE, "u_l", "armature voltage of the hoist motor, u(k) = K (s_ref - s_hat) + u_ff "
                    "clipped to +-u_max"),
    contract_output(ROLE, "theta_x_est", "swing observer angle X, prediction for t_k + h (xi_hat(k+1) of eq. 29)"),
    contract_output(ROLE, "omega_x_est", "swing observer rate X, prediction for t_k + h (xi_hat(k+1) of eq. 29)"),
    contract_output(ROLE, "theta_y_est", "swing observer angle Y, prediction for t_k + h (xi_hat(k+1) of eq. 29)"),
    contract_output(ROLE, "omega_y_est", "swing observer rate Y, prediction for t_k + h (xi_hat(k+1) of eq. 29)"),
    # -- outputs: logging ---------------------------------------------------------------------
    output("x_est", "m", "state observer position X, prediction for t_k + h (s_hat(k+1) of eq. 23)"),
    output("v_x_est", "m/s", "state observer velocity X, prediction for t_k + h (s_hat(k+1) of eq. 23)"),
    output("y_est", "m", "state observer position Y, prediction for t_k + h (s_hat(k+1) of eq. 23)"),
    output("v_y_est", "m/s", "state observer velocity Y, prediction for t_k + h (s_hat(k+1) of eq. 23)"),
    output("l_est", "m", "state observer rope length, prediction for t_k + h (s_hat(k+1) of eq. 23)"),
    output("v_l_est", "m/s", "state observer rope length rate, prediction for t_k + h (s_hat(k+1) of eq. 23)"),
    output("u_ff_x", "V", "computed-torque feedforward X of sample k (eq. 27); 0 when feedforward is off"),
    output("u_ff_y", "V", "computed-torque feedforward Y of sample k (eq. 27); 0 when feedforward is off"),
    output("u_ff_l", "V", "computed-torque feedforward of the hoist of sample k (eq. 27); 0 when feedforward is off"),
    output("f_d_hat_x", "N.m", "computed load disturbance X of sample k, r_x F_x + f_cfx (eqs. 12, 15)"),
    output("f_d_hat_y", "N.m", "computed load disturbance Y of sample k, r_y F_y + f_cfy (eqs. 13, 15)"),
    output("f_d_hat_l", "N.m", "computed load disturbance of the hoist of sample k, r_l F_l + f_cfl (eqs. 14, 15)"),
    # -- parameters ---------------------------------------------------------------------------
    parameter("T_s", T_S, "s", "sampling time; a doStep (t, t + h] runs the samples on the grid t_0 + j*T_s in it, the inputs held", min=0.0, min_open=True),
    *drive_parameters("x", "assumed "),
    *drive_parameters("y", "assumed "),
    *drive_parameters("l", "assumed "),
    *_gain_parameters("x"),
    *_gain_parameters("y"),
    *_gain_parameters("l"),
    *_swing_parameters("x"),
    *_swing_parameters("y"),
    parameter("m", LOAD_MASS, "kg", "load mass assumed by the controller in f_d_hat (eqs. 12-14)",
              min=0.0, min_open=True),
    parameter("g", GRAVITY, "m/s2", "gravitational acceleration in f_d_hat", min=0.0, min_open=True),
    parameter("u_max", U_MAX, "V", "drive limit: u is clipped to +-u_max and the clipped value feeds the observer",
              min=0.0, min_open=True),
    parameter("feedforward", True, None,
              "computed-torque feedforward on (true) or u_ff = 0 (false, Scenario I); the observer keeps its f_d_hat term",
              type="Boolean"),
)

#: names of the inputs in the order ``ControllerModel.sample`` takes them
INPUTS: tuple[str, ...] = tuple(v.name for v in VARIABLES if v.causality == "input")
#: names of the outputs in the order ``ControllerModel.outputs()`` returns them
OUTPUTS: tuple[str, ...] = tuple(v.name for v in VARIABLES if v.causality == "output")
