"""Variable table of the CraneShaperPlanner FMU: outputs, parameters and their start values.

The moves are the paper's (Khatamianfar & Savkin 2019, Table 2 and section 6.2): the same
trajectory selector, positions, repetitions and dwell as ``planner_fmu`` (whose table holds
the paper's values; they are imported from there, not written twice).  What is new is the
input shaper: ``shaper`` (0 ZV, 1 ZVD, 2 EI with V_tol = 5 %), ``frequency_mode`` (0 fixed at
``l_design``, 1 scheduled on the reference rope length) and ``l_design``.

``shaper``, ``frequency_mode`` and ``l_design`` declare no FMI range: any value is stored when it
is set, and an invalid one is refused at fmi2ExitInitializationMode by the core
(``model.make_shaped_plan``), with a message naming the parameter and why.
"""
from cranefmi.variables import Variable, contract_output, output, parameter
from planner_fmu.variables import DWELL, FROM_TRAJECTORY, REPETITIONS, T_S, TABLE_2, TRAJECTORIES, X0, XF, Y0, YF

#: the role of this FMU in the contract (``cranefmi.contract``)
ROLE = "planner"

#: ``shaper`` codes
SHAPER_ZV, SHAPER_ZVD, SHAPER_EI = 0, 1, 2
#: ``frequency_mode`` codes
MODE_FIXED, MODE_SCHEDULED = 0, 1
FREQUENCY_MODES = {MODE_FIXED: "fixed", MODE_SCHEDULED: "scheduled"}
#: ``l_design`` value that means "the mean of l_low and l_high of the plan"
L_DESIGN_MEAN = 0.0
#: gravity the shaper designs with [m/s^2] (the plant's and the paper controller's default)
GRAVITY = 9.81

#: ``zone`` codes (the paper planner's: rest, accelerating, constant velocity, decelerating)
ZONE_REST, ZONE_ACCELERATING, ZONE_CONSTANT, ZONE_DECELERATING = 0, 1, 2, 3

_SENTINEL = "0 (start value) = from the selected trajectory"

VARIABLES: tuple[Variable, ...] = (
    # -- outputs of sample k, written every step (contiguous: the slave writes them as one slice)
    contract_output(ROLE, "x_ref", "shaped reference trolley position X of sample k", start=X0),
    contract_output(ROLE, "v_x_ref", "shaped reference trolley velocity X of sample k, "
                    "(x_ref(k+1) - x_ref(k))/T_s"),
    contract_output(ROLE, "y_ref", "shaped reference trolley position Y of sample k", start=Y0),
    contract_output(ROLE, "v_y_ref", "shaped reference trolley velocity Y of sample k, "
                    "(y_ref(k+1) - y_ref(k))/T_s"),
    contract_output(ROLE, "l_ref", "reference rope length of sample k: the paper's hoist profile, not shaped",
                    start=TABLE_2["fast"]["l_low"]),
    contract_output(ROLE, "v_l_ref", "reference rope length rate of sample k (the paper's hoist profile)"),
    contract_output(ROLE, "a_x_cmd", "shaped reference acceleration X of sample k, (v_x_ref(k+1) - v_x_ref(k))/T_s: "
                    "the references obey the reference model (24)-(25)"),
    contract_output(ROLE, "a_y_cmd", "shaped reference acceleration Y of sample k, (v_y_ref(k+1) - v_y_ref(k))/T_s"),
    contract_output(ROLE, "a_l_cmd", "reference hoisting acceleration of sample k (the paper's triangular profile)"),
    contract_output(ROLE, "a_x_ref", "unshaped LSPB acceleration X of sample k (the paper's planned profile, "
                    "for comparison)"),
    contract_output(ROLE, "a_y_ref", "unshaped LSPB acceleration Y of sample k (the paper's planned profile, "
                    "for comparison)"),
    contract_output(ROLE, "zone", "zone of sample k: 0 rest (dwell, finished), 1 accelerating (until the last "
                    "shaped copy of the blend has ended), 2 constant velocity, 3 decelerating (from the first "
                    "copy of the decelerating blend until the shaped move is at rest)", start=ZONE_ACCELERATING,
                    min=0, max=3),
    contract_output(ROLE, "transition", "transition of sample k, 1-based: odd = forward, even = return; kept "
                    "during the dwell that follows", start=1, min=1),
    contract_output(ROLE, "t_end", "end of the experiment (after the last dwell): every shaped move lasts "
                    "move_duration, so the end is 2*repetitions*(move_duration + dwell) after the start"),
    contract_output(ROLE, "finished", "true after the doStep that reaches t_end (t_k + h >= t_end)", start=False),
    # -- outputs: the shaped plan (constant once initialized) ---------------------------------------
    output("shaper_duration", "s", "what shaping adds to each move: the time from the end of the unshaped move "
           "to the last impulse's copy of it (fixed mode: T_d/2 for ZV, T_d for ZVD and EI)"),
    output("move_duration", "s", "duration of one shaped move in samples times T_s, from its first sample to "
           "its first sample at rest"),
    output("plan_l_design", "m", "pendulum length the fixed shaper is designed for; 0 in scheduled mode "
           "(the design follows l_ref)"),
    # -- parameters: the shaper ---------------------------------------------------------------------
    parameter("shaper", SHAPER_ZV, None, "input shaper: 0 ZV (2 impulses), 1 ZVD (3), 2 EI (3, V_tol = 5 %), "
              "undamped; any other value is refused at initialization", type="Integer"),
    parameter("frequency_mode", MODE_FIXED, None, "0 fixed: impulses spaced for the pendulum of length l_design; "
              "1 scheduled: spaced by the phase of the pendulum of the reference rope length l_ref as the move "
              "runs; any other value is refused at initialization", type="Integer"),
    parameter("l_design", L_DESIGN_MEAN, "m", "pendulum length of the fixed shaper's design; 0 (start value) = "
              "the mean of l_low and l_high; a negative value is refused at initialization; unused in "
              "scheduled mode"),
    parameter("g", GRAVITY, "m/s2", "gravitational acceleration of the shaper's pendulum frequency sqrt(g/l)",
              min=0.0, min_open=True),
    # -- parameters: the paper's moves ------------------------------------------------------------------
    parameter("trajectory", 1, None, "row of Table 2: 0 slow (t_b 4 s, t_f 9 s, l 0.25/0.05 m), "
              "1 fast (t_b 2 s, t_f 5 s, l 0.20/0.10 m)", type="Integer", min=0, max=len(TRAJECTORIES) - 1),
    parameter("t_b", FROM_TRAJECTORY, "s", f"blend time of the unshaped LSPB; {_SENTINEL}; t_b/2 must be a "
              "multiple of T_s", min=0.0),
    parameter("t_f", FROM_TRAJECTORY, "s", f"duration of the unshaped LSPB; {_SENTINEL}; a multiple of T_s, "
              ">= 2*t_b", min=0.0),
    parameter("l_low", FROM_TRAJECTORY, "m", f"rope length at the start and end of every move; {_SENTINEL}; "
              "must be > 0"),
    parameter("l_high", FROM_TRAJECTORY, "m", f"rope length at the end of the hoist's lift; {_SENTINEL}; "
              "must be > 0"),
    parameter("x0", X0, "m", "trolley start X of the forward moves"),
    parameter("y0", Y0, "m", "trolley start Y of the forward moves"),
    parameter("xf", XF, "m", "trolley goal X of the forward moves (start of the returns)"),
    parameter("yf", YF, "m", "trolley goal Y of the forward moves (start of the returns)"),
    parameter("repetitions", REPETITIONS, None, "number of (forward, dwell, return, dwell) cycles",
              type="Integer", min=1),
    parameter("dwell", DWELL, "s", "rest after every shaped move (it starts when the shaped move is at rest); "
              "a multiple of T_s", min=0.0),
    parameter("T_s", T_S, "s", "sampling time; a doStep (t, t + h] runs the samples on the grid t_0 + j*T_s in it, the inputs held",
              min=0.0, min_open=True),
)

#: outputs written every step, in table order (the order ``ShaperPlanner.step`` returns them)
STEP_OUTPUTS: tuple[str, ...] = (
    "x_ref", "v_x_ref", "y_ref", "v_y_ref", "l_ref", "v_l_ref", "a_x_cmd", "a_y_cmd", "a_l_cmd",
    "a_x_ref", "a_y_ref", "zone", "transition", "t_end", "finished",
)
#: outputs that describe the shaped plan, written once at initialization
PLAN_OUTPUTS: tuple[str, ...] = ("shaper_duration", "move_duration", "plan_l_design")
OUTPUTS: tuple[str, ...] = tuple(v.name for v in VARIABLES if v.causality == "output")
if OUTPUTS != STEP_OUTPUTS + PLAN_OUTPUTS:  # the slave writes both groups as slices of the table
    raise ValueError("the table's outputs must be STEP_OUTPUTS followed by PLAN_OUTPUTS, in that order")
