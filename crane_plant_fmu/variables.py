"""Variable table of the CranePlant FMU: inputs, outputs and the rig's parameters.

Parameter start values are the paper's (Khatamianfar & Savkin 2019): the drives of Table 1
come from ``cranefmi.rig`` (shared with the controller's assumed model), every other value is
written only here.  The inputs and outputs of the contract take their names, units and types
from ``cranefmi.contract``.
"""
import math

from cranefmi.experiment import START_L, START_X, START_Y
from cranefmi.rig import drive_parameters
from cranefmi.variables import Variable, contract_input, contract_output, output, parameter

#: the role of this FMU in the contract (``cranefmi.contract``)
ROLE = "plant"

_HALF_PI = math.pi / 2

VARIABLES: tuple[Variable, ...] = (
    # -- inputs ---------------------------------------------------------------------
    contract_input(ROLE, "u_x", 0.0, "armature voltage of the travelling motor (clipped to +-u_max)"),
    contract_input(ROLE, "u_y", 0.0, "armature voltage of the traversing motor (clipped to +-u_max)"),
    contract_input(ROLE, "u_l", 0.0, "armature voltage of the hoist motor (clipped to +-u_max)"),
    contract_input(ROLE, "f_wind_x", 0.0, "external force on the load along X (wind, a push)"),
    contract_input(ROLE, "f_wind_y", 0.0, "external force on the load along Y (wind, a push)"),
    # -- outputs: measurements (encoders) ------------------------------------------------
    contract_output(ROLE, "x_meas", "trolley position X as counted by the encoder (quantized)"),
    contract_output(ROLE, "y_meas", "trolley position Y as counted by the encoder (quantized)"),
    contract_output(ROLE, "l_meas", "rope length as counted by the encoder (quantized)"),
    contract_output(ROLE, "theta_x_meas", "swing angle in X as counted by the encoder (quantized)"),
    contract_output(ROLE, "theta_y_meas", "swing angle in Y as counted by the encoder (quantized)"),
    # -- outputs: true state --------------------------------------------------------------
    contract_output(ROLE, "x", "trolley position X (true)"),
    contract_output(ROLE, "v_x", "trolley velocity X (true)"),
    contract_output(ROLE, "y", "trolley position Y (true)"),
    contract_output(ROLE, "v_y", "trolley velocity Y (true)"),
    contract_output(ROLE, "l", "rope length, grows when the load goes down (true)"),
    contract_output(ROLE, "v_l", "rope length rate (true)"),
    contract_output(ROLE, "theta_x", "swing angle in X (true)"),
    contract_output(ROLE, "omega_x", "swing rate in X (true)"),
    contract_output(ROLE, "theta_y", "swing angle in Y (true)"),
    contract_output(ROLE, "omega_y", "swing rate in Y (true)"),
    contract_output(ROLE, "load_x", "load position X"),
    contract_output(ROLE, "load_y", "load position Y"),
    contract_output(ROLE, "load_z", "load position Z (up; the trolley is at z = 0)"),
    output("energy", "J", "total mechanical energy: drives, load kinetic, load potential (z = 0 at the trolley)"),
    # -- parameters --------------------------------------------------------------------
    *drive_parameters("x"),
    *drive_parameters("y"),
    *drive_parameters("l"),
    parameter("m", 0.8, "kg", "load mass", min=0.0, min_open=True),
    parameter("g", 9.81, "m/s2", "gravitational acceleration", min=0.0, min_open=True),
    parameter("u_max", 24.0, "V", "drive limit: inputs are clipped to +-u_max", min=0.0, min_open=True),
    parameter("encoder_ppr", 4096, None, "encoder pulses per revolution (all five encoders)", type="Integer", min=1),
    parameter("friction", True, None, "Coulomb friction with stiction on (true) or off", type="Boolean"),
    parameter("max_substep", 0.01, "s", "largest internal RK4 sub-step of a communication step", min=1e-6, max=0.1),
    parameter("x0", START_X, "m", "initial trolley position X (at rest)"),
    parameter("y0", START_Y, "m", "initial trolley position Y (at rest)"),
    parameter("l0", START_L, "m", "initial rope length (at rest)", min=0.0, min_open=True),
    parameter("theta_x0", 0.0, "rad", "initial swing angle X (at rest)", min=-_HALF_PI, max=_HALF_PI, min_open=True, max_open=True),
    parameter("theta_y0", 0.0, "rad", "initial swing angle Y (at rest)", min=-_HALF_PI, max=_HALF_PI, min_open=True, max_open=True),
    parameter("omega_x0", 0.0, "rad/s", "initial swing rate X (0 for the paper's experiments)"),
    parameter("omega_y0", 0.0, "rad/s", "initial swing rate Y (0 for the paper's experiments)"),
    parameter("v_l0", 0.0, "m/s", "initial rope length rate (0 for the paper's experiments)"),
    # -- sensor faults (beyond the paper) -------------------------------------------------
    parameter("encoder_noise", 0.0, "1", "encoder noise: standard deviation in counts of a Gaussian error "
              "added to every reading before rounding to whole counts (0: none)", min=0.0, max=1e6),
    parameter("noise_seed", 0, None, "seed of the encoder noise (the same seed gives the same noise)",
              type="Integer", min=0),
    parameter("sensor_fault", 0, None, "encoder fault in [sensor_fault_start, sensor_fault_end): 0 none, "
              "1 freeze (readings hold, then resume correctly), 2 dropout (pulses are lost: readings hold, "
              "and after the window they keep the offset of the motion missed)", type="Integer", min=0, max=2),
    parameter("sensor_fault_start", 0.0, "s", "start of the encoder fault window"),
    parameter("sensor_fault_end", 0.0, "s", "end of the encoder fault window (empty when <= its start)"),
    # -- rigging (beyond the paper) ---------------------------------------------------------
    parameter("l_hook", 0.0, "m", "distance from the rope's end to the load's centre of mass (hook and "
              "rigging, along the rope): the pendulum length is l + l_hook, while the hoist and its "
              "encoder (l, l_meas) see the rope length l; load_x/y/z and energy are those of the "
              "centre of mass (0: the paper's point load at the rope's end)", min=0.0),
)

#: names of the outputs in the order ``PlantModel.outputs()`` returns them
OUTPUTS: tuple[str, ...] = tuple(v.name for v in VARIABLES if v.causality == "output")
INPUTS: tuple[str, ...] = tuple(v.name for v in VARIABLES if v.causality == "input")
