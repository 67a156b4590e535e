"""Variable table of the LinearCranePlant FMU: the plant contract plus its own parameters.

Inputs and outputs carry the names and units of the contract (``docs/contract.md``).  The
measurement outputs are *not* quantized: this plant has no encoders, ``*_meas`` equal the
true states.  Parameter start values are the rig's (Table 1 as read in ``docs/plant.md``),
written here again on purpose: this package shares no code or data with ``crane_plant_fmu``.
"""
import math

from cranefmi.variables import Variable, input_, output, parameter

_AXES = {"x": "travelling (X)", "y": "traversing (Y)", "l": "hoisting"}

#: Table 1 without friction: axis -> (J_e [kg.m], B_e [kg.m/s], r_g [-], R_p [m], K_e [N.m/V])
DRIVES = {
    "x": (75e-4, 96.3e-3, 13e-3, 37.5e-3, 14e-4),
    "y": (40e-4, 97.5e-3, 13e-3, 37.5e-3, 14e-4),
    "l": (66e-4, 24.5e-2, 13e-3, 13.5e-3, 14e-4),
}

_HALF_PI = math.pi / 2


def _drive(axis: str) -> list[Variable]:
    je, be, rg, rp, ke = DRIVES[axis]
    name = _AXES[axis]
    return [
        parameter(f"J_e{axis}", je, "kg.m", f"equivalent inertia of the {name} drive (motor side, eq. 7-9)",
                  min=0.0, min_open=True),
        parameter(f"B_e{axis}", be, "kg.m/s", f"equivalent viscous damping of the {name} drive", min=0.0),
        parameter(f"r_g{axis}", rg, "1", f"gear ratio of the {name} drive", min=0.0, min_open=True),
        parameter(f"R_p{axis}", rp, "m", f"pulley radius of the {name} drive", min=0.0, min_open=True),
        parameter(f"K_e{axis}", ke, "N.m/V", f"voltage-to-torque constant of the {name} drive",
                  min=0.0, min_open=True),
    ]


VARIABLES: tuple[Variable, ...] = (
    # -- inputs (contract) -------------------------------------------------------------------
    input_("u_x", 0.0, "V", "armature voltage of the travelling motor (clipped to +-u_max)"),
    input_("u_y", 0.0, "V", "armature voltage of the traversing motor (clipped to +-u_max)"),
    input_("u_l", 0.0, "V", "armature voltage of the hoist motor (clipped to +-u_max)"),
    input_("f_wind_x", 0.0, "N", "external force on the load along X (enters the linearized swing only)"),
    input_("f_wind_y", 0.0, "N", "external force on the load along Y (enters the linearized swing only)"),
    # -- outputs: measurements (contract), unquantized -----------------------------------------
    output("x_meas", "m", "trolley position X as measured: the true value, this plant has no encoder quantization"),
    output("y_meas", "m", "trolley position Y as measured: the true value, unquantized"),
    output("l_meas", "m", "rope length as measured: the true value, unquantized"),
    output("theta_x_meas", "rad", "swing angle X as measured: the true value, unquantized"),
    output("theta_y_meas", "rad", "swing angle Y as measured: the true value, unquantized"),
    # -- outputs: true state (contract; the order of the model's state vector) -------------------
    output("x", "m", "trolley position X"),
    output("v_x", "m/s", "trolley velocity X"),
    output("y", "m", "trolley position Y"),
    output("v_y", "m/s", "trolley velocity Y"),
    output("l", "m", "rope length, grows when the load goes down"),
    output("v_l", "m/s", "rope length rate"),
    output("theta_x", "rad", "swing angle X (small-angle model)"),
    output("omega_x", "rad/s", "swing rate X"),
    output("theta_y", "rad", "swing angle Y (small-angle model)"),
    output("omega_y", "rad/s", "swing rate Y"),
    output("load_x", "m", "load position X, linearized: x + l*theta_x"),
    output("load_y", "m", "load position Y, linearized: y + l*theta_y"),
    output("load_z", "m", "load position Z (up, trolley at z = 0), linearized: -l"),
    # -- outputs of this model only -------------------------------------------------------------
    output("f_load_x", "N.m", "linearized load disturbance on the X drive, r_x*F_x = -r_x*m*g*theta_x"),
    output("f_load_y", "N.m", "linearized load disturbance on the Y drive, r_y*F_y = -r_y*m*g*theta_y"),
    output("f_load_l", "N.m", "linearized load disturbance on the hoist, r_l*F_l = r_l*m*(l'' - g)"),
    # -- parameters -------------------------------------------------------------------------------
    *_drive("x"),
    *_drive("y"),
    *_drive("l"),
    parameter("m", 0.8, "kg", "load mass", min=0.0, min_open=True),
    parameter("g", 9.81, "m/s2", "gravitational acceleration", min=0.0, min_open=True),
    parameter("u_max", 24.0, "V", "drive limit: inputs are clipped to +-u_max", min=0.0, min_open=True),
    parameter("x0", 0.05, "m", "initial trolley position X (at rest)"),
    parameter("y0", 0.05, "m", "initial trolley position Y (at rest)"),
    parameter("l0", 0.20, "m", "initial rope length (at rest); also the rope length the swing is linearized about",
              min=0.0, min_open=True),
    parameter("theta_x0", 0.0, "rad", "initial swing angle X (at rest)",
              min=-_HALF_PI, max=_HALF_PI, min_open=True, max_open=True),
    parameter("theta_y0", 0.0, "rad", "initial swing angle Y (at rest)",
              min=-_HALF_PI, max=_HALF_PI, min_open=True, max_open=True),
)

INPUTS: tuple[str, ...] = tuple(v.name for v in VARIABLES if v.causality == "input")
OUTPUTS: tuple[str, ...] = tuple(v.name for v in VARIABLES if v.causality == "output")
#: the model's state vector, in the order of the true-state outputs
STATES: tuple[str, ...] = ("x", "v_x", "y", "v_y", "l", "v_l", "theta_x", "omega_x", "theta_y", "omega_y")
