"""A hand-made record of a crane run with every signal the metrics and figures read, exact in binary.

``record()``: 30 samples of h = 0.01 s, two transitions.  Transition 1 moves X: accelerating
zone samples 0-2, constant 3-5, decelerating 6-8, dwell 9-14.  Transition 2 moves Y:
accelerating 15-16, constant 17-19, decelerating 20-22, dwell 23-29.  The reference velocity of
sample k is row k+1; it is zero in the first accelerating sample (the acceleration of that
sample starts the motion) and from the first dwell sample on.  The plant row r is the reference
of sample r plus an offset of a power of two at rows 9, 15, 23 and 30, so the errors are exact
in binary.  ``results(record(), drop=[...])`` makes the Results of it without some columns.
"""
import numpy as np

from cranefmi import contract
from orchestration.cosim.results import Results

H = 0.01
N = 30                                   # samples 0..29, rows 0..30
G = 8.0                                  # g passed to the metrics: with l = 2 m, w = sqrt(g/l) = 2 rad/s
L = 2.0                                  # rope length (exact in binary, like every offset)
ZONE = [1, 1, 1, 2, 2, 2, 3, 3, 3] + [0] * 6 + [1, 1, 2, 2, 2, 3, 3, 3] + [0] * 7
TRANSITION = [1] * 15 + [2] * 15
#: (x, y, l) offset of the plant at a row [m]
OFFSET = {9: (2 ** -10, -2 ** -12, 2 ** -13),      # end of transition 1 (first sample at rest)
          15: (2 ** -11, 2 ** -12, 0.0),           # end of dwell 1 (and first sample of transition 2)
          23: (-2 ** -12, 2 ** -10, 0.0),          # end of transition 2
          30: (0.0, 2 ** -11, -2 ** -12)}          # end of dwell 2
#: the encoder readings' own offsets (instead of OFFSET) at the same rows
OFFSET_MEAS = {9: (2 ** -11, 0.0, 0.0), 15: (0.0, 0.0, 0.0), 23: (0.0, 2 ** -11, 0.0), 30: (0.0, 0.0, 0.0)}


def c(name):
    return contract.column(name)


def samples_to_rows(values, row0=None):
    """Sample k's value in row k+1; row 0 (initialization) holds ``row0`` or sample 0's value."""
    values = np.asarray(values, float)
    return np.r_[values[0] if row0 is None else row0, values]


def reference():
    """Per sample: x_ref, y_ref, l_ref, v_x_ref, v_y_ref, v_l_ref."""
    k = np.arange(N)
    x = np.where(k >= 9, 0.5, np.where(k >= 1, 0.25, 0.0))
    y = np.where(k >= 23, 0.5, np.where(k >= 16, 0.25, 0.0))
    vx = np.where((k >= 1) & (k <= 8), 0.25, 0.0)
    vy = np.where((k >= 16) & (k <= 22), 0.25, 0.0)
    return {"x": x, "y": y, "l": np.full(N, L), "vx": vx, "vy": vy, "vl": np.zeros(N)}


def record(v_l=None, v_x=None) -> dict:
    """{column: values per row} of a full record: every signal the metrics and figures read."""
    ref = reference()
    if v_l is not None:
        ref["vl"] = np.asarray(v_l, float)
    if v_x is not None:
        ref["vx"] = np.asarray(v_x, float)
    cols = {}
    for a in "xyl":
        cols[c(f"{a}_ref")] = samples_to_rows(ref[a])
        cols[c(f"v_{a}_ref")] = samples_to_rows(ref[f"v{a}"], row0=0.0)
    for a in "xyl":
        row_ref = cols[c(f"{a}_ref")]
        plant = np.array([row_ref[min(r + 1, N)] for r in range(N + 1)])   # plant row r = sample r's reference
        meas = plant.copy()
        for row, off in OFFSET.items():
            plant[row] += off["xyl".index(a)]
        for row, off in OFFSET_MEAS.items():
            meas[row] += off["xyl".index(a)]
        cols[c(a)] = plant
        cols[c(f"{a}_meas")] = meas
    theta = {a: np.zeros(N + 1) for a in "xy"}
    omega = {a: np.zeros(N + 1) for a in "xy"}
    theta["x"][5], theta["x"][6], omega["x"][6] = 0.02, 0.03, 0.08          # end of constant zone 1: row 6
    theta["y"][20], omega["y"][20] = -0.04, 0.18                             # end of constant zone 2: row 20
    theta["x"][0] = 0.5                # row 0: peak swing counts it, the observer skips it
    for a in "xy":
        cols[c(f"theta_{a}")], cols[c(f"omega_{a}")] = theta[a], omega[a]
        cols[c(f"theta_{a}_meas")] = theta[a].copy()
        cols[c(f"theta_{a}_est")] = theta[a] + np.r_[1.0, np.zeros(N)]    # a huge error at row 0 is ignored
        cols[c(f"omega_{a}_est")] = omega[a].copy()
    cols[c("theta_x_meas")][20] = 0.001       # the encoder sees 0.001 rad where the true angle is 0
    cols[c("theta_y_meas")][20] = -0.041
    cols[c("theta_x_est")][7] += 0.002         # observer angle error 0.002 rad at row 7
    cols[c("omega_y_est")][12] += 0.05         # observer rate error 0.05 rad/s at row 12
    for a, u in zip("xyl", (3.0, -7.5, 12.25)):
        volts = np.zeros(N + 1)
        volts[4] = u
        volts[0] = 99.0                         # row 0 holds no sample: ignored
        cols[c(f"u_{a}")] = volts
    for a in "xyl":
        cols[c(f"a_{a}_cmd")] = np.zeros(N + 1)
    for a in "xy":
        cols[c(f"a_{a}_ref")] = np.zeros(N + 1)
    cols[c("zone")] = samples_to_rows(ZONE)
    cols[c("transition")] = samples_to_rows(TRANSITION)
    t_b = np.zeros(N + 1)
    t_b[7], t_b[21] = 2.0, 2.375                 # the decelerating zones' first samples: rows 7, 21
    branch = np.full(N + 1, -1.0)
    branch[7:], branch[21:] = 0.0, 1.0
    count = np.zeros(N + 1)
    count[21:] = 1.0
    cols[c("t_b_replan")], cols[c("replan_branch")], cols[c("replan_count")] = t_b, branch, count
    cols["plant.energy"] = np.ones(N + 1)      # an FMU's own column: ignored
    return cols


def results(cols: dict, drop=()) -> Results:
    names = [k for k in cols if k not in set(drop)]
    return Results(time=H * np.arange(N + 1), columns=names, data=np.column_stack([cols[k] for k in names]),
                   complete=True, wall_time=0.25, steps=N, meta={"step_size": H, "startup_s": 0.05})


def full():
    return results(record())


ZONES = [c("zone"), c("transition")]
TRUE_STATE = [c(n) for n in ("x", "v_x", "y", "v_y", "l", "v_l", "theta_x", "omega_x", "theta_y", "omega_y",
                             "load_x", "load_y", "load_z")]
ESTIMATES = [c(f"{q}_{a}_est") for q in ("theta", "omega") for a in "xy"]
PLANNED = [c(f"a_{a}_ref") for a in "xy"]
