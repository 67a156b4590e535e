"""Component swap: the closed loop with an independent, linearized plant FMU.

``tests/system/linear_crane_plant`` is a second plant built from the contract's names only:
small angles, no friction, decoupled axes, swing about the initial rope length, exact
zero-order-hold steps, unquantized measurements (its derivation is in its ``model`` module).
It is built into an FMU here and swapped in for the real plant through ``crane run --plant``
and through :class:`orchestration.cosim.master.Master`.  The tests then check that the loop does what
*that* model predicts:

* the recorded plant outputs are an exact ZOH simulation of the linear model driven by the
  recorded voltages (the swap really ran it, with the step semantics of the contract);
* the whole recorded run equals an offline closed loop of the project's controller and
  planner cores with the linear model, coupled as the master's coupling says;
* the model itself is the linearization of the paper's eqs. (1)-(11) (``docs/plant.md``): its
  matrices equal an independent Lagrangian linearization written here, and the nonlinear plant
  departs from it at second order in the input amplitude;
* what the linear model predicts in closed form: after the last transition the loop is the
  autonomous linear system built from the controller's matrices (eqs. 19-23, 27) and the
  plant's ZOH, whose recorded states it follows (residual swing growing with feedforward,
  decaying without), and the hoist settles 0.256 mm low without feedforward and on its
  reference with it.

A plant lacking ``theta_x_meas`` is refused by ``crane run --plant`` (the unit rule: ``tests/orchestration``).
Each comparison is also made against what it must *not* match (the real plant, the other
coupling), so a swap that silently ran the real plant, or changed coupling semantics, fails.
"""
import ast
import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu
from scipy.integrate import solve_ivp
from scipy.signal import cont2discrete

from controller_fmu.design import ControllerParameters
from controller_fmu.model import ControllerModel
from controller_fmu.variables import INPUTS as CONTROLLER_INPUTS
from controller_fmu.variables import OUTPUTS as CONTROLLER_OUTPUTS
from controller_fmu.variables import VARIABLES as CONTROLLER_VARIABLES
from cranefmi.variables import defaults
from orchestration.build.fmus import build_fmu
from orchestration.cosim.master import Master
from orchestration.crane.fmus import FmuEntry
from orchestration.crane.scenarios import PAPER_CASES, TRAJECTORIES, paper_case
from orchestration.store.folder import read_csv
from orchestration.viz import plots
from planner_fmu.model import Planner, PlannerParameters
from planner_fmu.variables import INPUTS as PLANNER_INPUTS
from planner_fmu.variables import STEP_OUTPUTS as PLANNER_STEP_OUTPUTS
from planner_fmu.variables import VARIABLES as PLANNER_VARIABLES
from tests.helpers.cli import crane
from tests.helpers.fakes import build_fake_plant
from tests.system.linear_crane_plant.model import LinearCrane, continuous_model
from tests.system.linear_crane_plant.variables import OUTPUTS as LINEAR_OUTPUTS
from tests.system.linear_crane_plant.variables import STATES
from tests.system.linear_crane_plant.variables import VARIABLES as LINEAR_VARIABLES

PACKAGE = Path(__file__).resolve().parent / "linear_crane_plant"
H = 0.01                 # communication step [s]
#: open loop: recorded plant outputs against the model driven by the recorded voltages (m, m/s, rad, rad/s)
EXACT = 1e-12
#: closed loop: every recorded output against the offline loop (the same units and V; the feedback
#: gains, up to 2.6e3 V/m, turn round-off of the states into ~1e-13 V)
TIGHT = 1e-10
#: an alternative that must be told apart differs by at least this much (same units)
DISTINCT = 1e-6

CONTRACT_OUTPUTS = ("x_meas", "y_meas", "l_meas", "theta_x_meas", "theta_y_meas", "x", "v_x", "y", "v_y",
                    "l", "v_l", "theta_x", "omega_x", "theta_y", "omega_y", "load_x", "load_y", "load_z")


# ------------------------------------------------------------------------------------------------
# the linear model once more, written independently: Lagrangian linearization of eqs. (1)-(11)
# ------------------------------------------------------------------------------------------------
#: generalized coordinates of the Lagrangian form and their rates
Q = ("x", "y", "l", "theta_x", "theta_y")
QD = ("v_x", "v_y", "v_l", "omega_x", "omega_y")


def lagrangian_model(p):
    r"""(A, B) of the crane linearized about the hanging load, in the state order ``STATES``.

    Written from the structure that gives the exact model (``docs/plant.md``), not from the
    per-axis substitution of the package: :math:`M(q)\ddot q = b`, with M the drive inertias
    diag(J_e/r) plus the load's :math:`m J_p^T J_p`.  At :math:`\theta = 0`, :math:`l = l_0`
    the Jacobian of the load position is :math:`J_p = [[1,0,0,l_0,0],[0,1,0,0,l_0],[0,0,-1,0,0]]`;
    the potential :math:`m g p_z = -m g l C_x C_y` gives stiffness :math:`m g l_0` on both
    angles and the constant force :math:`m g` on l; dampings B_e/r and drive gains K_e/r act
    on x, y, l; the wind enters as :math:`J_p^T F_w`.

    Returns
    -------
    A : ndarray (10, 10) [1/s and the like]
    B : ndarray (10, 6), inputs (u_x, u_y, u_l [V], F_wx, F_wy [N], 1 (gravity))
    """
    m, g, l0 = p["m"], p["g"], p["l0"]
    r = {a: p[f"r_g{a}"] * p[f"R_p{a}"] for a in "xyl"}
    Jp = np.array([[1, 0, 0, l0, 0], [0, 1, 0, 0, l0], [0, 0, -1, 0, 0]], float)
    M = np.diag([p["J_ex"] / r["x"], p["J_ey"] / r["y"], p["J_el"] / r["l"], 0, 0]) + m * Jp.T @ Jp
    D = np.diag([p["B_ex"] / r["x"], p["B_ey"] / r["y"], p["B_el"] / r["l"], 0, 0])
    K = np.diag([0, 0, 0, m * g * l0, m * g * l0])
    F = np.zeros((5, 6))                       # generalized forces per input
    F[0, 0], F[1, 1], F[2, 2] = p["K_ex"] / r["x"], p["K_ey"] / r["y"], p["K_el"] / r["l"]
    F[:, 3] = Jp.T @ [1, 0, 0]                 # F_wx
    F[:, 4] = Jp.T @ [0, 1, 0]                 # F_wy
    F[2, 5] = m * g                            # -dV/dl at the hanging load
    Minv = np.linalg.inv(M)
    A2 = np.block([[np.zeros((5, 5)), np.eye(5)], [-Minv @ K, -Minv @ D]])
    B2 = np.vstack([np.zeros((5, 6)), Minv @ F])
    order = [(Q + QD).index(s) for s in STATES]           # to the package's state order
    return A2[np.ix_(order, order)], B2[order]


class Prediction:
    """The linear plant as the tests predict it: Lagrangian matrices, scipy's ZOH.

    Parameters
    ----------
    params : dict
        Parameters of the linear plant by name (its table's defaults plus overrides).
    z0 : array (10,)
        Initial state in the order ``STATES`` [m, m/s, rad, rad/s].
    """

    def __init__(self, params, z0):
        self.params = params
        A, B = lagrangian_model(params)
        Phi, Gamma, *_ = cont2discrete((A, B, np.eye(10), np.zeros((10, 6))), H, method="zoh")
        self.Phi, self.Gamma = Phi, Gamma
        self.z = np.array(z0, float)
        self.u_max = params["u_max"]

    def step(self, u, wind=(0.0, 0.0)):
        """One communication step with voltages u [V] (clipped) and wind [N] held."""
        u = np.clip(u, -self.u_max, self.u_max)
        self.z = self.Phi @ self.z + self.Gamma @ np.array([*u, *wind, 1.0])
        return self.z

    def outputs(self):
        """{name: value} of the contract outputs (measurements unquantized, load linearized)."""
        z = dict(zip(STATES, self.z))
        out = {f"{n}_meas": z[n] for n in ("x", "y", "l", "theta_x", "theta_y")}
        out.update(z)
        out.update(load_x=z["x"] + z["l"] * z["theta_x"], load_y=z["y"] + z["l"] * z["theta_y"], load_z=-z["l"])
        return out


def linear_params(**overrides):
    values = dict(defaults(LINEAR_VARIABLES))
    values.update(overrides)
    return values


def initial_state(x0, y0, l0):
    z = dict.fromkeys(STATES, 0.0)
    z.update(x=x0, y=y0, l=l0)
    return [z[s] for s in STATES]


# ------------------------------------------------------------------------------------------------
# the offline closed loop: controller and planner cores plus the predicted plant
# ------------------------------------------------------------------------------------------------
def offline_closed_loop(scenario, trajectory, coupling, steps):
    """Columns of the run the master should record, computed without any FMU.

    Rows follow the master's convention: row 0 after initialization, row k+1 after the step
    [t_k, t_k+1] (the planner's and controller's sample k, the plant at t_k+1).  Gauss-Seidel:
    the planner reads the controller's row k, the controller the planner's row k+1 and the
    plant's row k, the plant the controller's row k+1.  Jacobi: everyone reads row k.

    Returns
    -------
    dict of str -> ndarray (steps + 1,)
        ``planner.*`` step outputs, ``controller.*`` outputs and the plant's contract outputs.
    """
    case = PAPER_CASES[scenario]
    planner = Planner(PlannerParameters.paper(trajectory=TRAJECTORIES[trajectory], **case["planner"]), t0=0.0)
    controller = ControllerModel(ControllerParameters.paper(**case["controller"]))
    # initialization: every input holds its start value; the plant starts where the planner does
    p_start = {v.name: v.start for v in PLANNER_VARIABLES if v.causality == "input"}
    c_start = [v.start for v in CONTROLLER_VARIABLES if v.causality == "input"]
    pl_row = dict(zip(PLANNER_STEP_OUTPUTS, planner.initial_outputs(*(p_start[n] for n in PLANNER_INPUTS))))
    controller.prime(c_start)
    c_row = dict(zip(CONTROLLER_OUTPUTS, controller.outputs()))
    plant = Prediction(linear_params(x0=pl_row["x_ref"], y0=pl_row["y_ref"], l0=pl_row["l_ref"]),
                       initial_state(pl_row["x_ref"], pl_row["y_ref"], pl_row["l_ref"]))
    pt_row = plant.outputs()
    rows = [(pl_row, c_row, pt_row)]
    for _ in range(steps):
        pl_prev, c_prev, pt_prev = rows[-1]
        pl_row = dict(zip(PLANNER_STEP_OUTPUTS, planner.step(1, *(c_prev[n] for n in PLANNER_INPUTS))))
        pl_seen = pl_row if coupling == "gauss-seidel" else pl_prev
        controller.step(H, [pt_prev[n] if n in pt_prev else pl_seen[n] for n in CONTROLLER_INPUTS])
        c_row = dict(zip(CONTROLLER_OUTPUTS, controller.outputs()))
        c_seen = c_row if coupling == "gauss-seidel" else c_prev
        plant.step([c_seen["u_x"], c_seen["u_y"], c_seen["u_l"]])
        rows.append((pl_row, c_row, plant.outputs()))
    out = {}
    for role, index in (("planner", 0), ("controller", 1), ("plant", 2)):
        for name in rows[0][index]:
            out[f"{role}.{name}"] = np.array([float(r[index][name]) for r in rows])
    return out


def worst_difference(results, prediction, roles=("planner", "controller", "plant")):
    """(max |recorded - predicted|, column) over every predicted column of ``roles``."""
    worst = (0.0, None)
    for column, predicted in prediction.items():
        if column.partition(".")[0] not in roles or not results.has(column):
            continue
        recorded = results[column]
        n = min(len(recorded), len(predicted))
        diff = float(np.abs(recorded[:n] - predicted[:n]).max())
        if not diff <= worst[0]:                # NaN counts as worst
            worst = (diff, column)
    return worst


def replay_open_loop(results, coupling="gauss-seidel"):
    """Plant outputs the linear model predicts from the recorded voltages alone.

    The initial state is the planner's start (the master's initial-state links), at rest.
    Gauss-Seidel feeds the plant's step k with the controller's row k+1, Jacobi with row k.
    """
    x0, y0, l0 = (results[f"planner.{a}_ref"][0] for a in "xyl")
    plant = Prediction(linear_params(x0=x0, y0=y0, l0=l0), initial_state(x0, y0, l0))
    offset = 1 if coupling == "gauss-seidel" else 0
    u = np.stack([results[f"controller.u_{a}"] for a in "xyl"], axis=1)
    rows = [plant.outputs()]
    for k in range(results.data.shape[0] - 1):
        plant.step(u[k + offset])
        rows.append(plant.outputs())
    return {f"plant.{n}": np.array([r[n] for r in rows]) for n in CONTRACT_OUTPUTS}


# ------------------------------------------------------------------------------------------------
# fixtures
# ------------------------------------------------------------------------------------------------
@pytest.fixture(scope="session")
def linear_fmu(tmp_path_factory):
    """LinearCranePlant.fmu built from ``tests/system/linear_crane_plant`` with the project's plumbing."""
    recipe = FmuEntry("LinearCranePlant", str(PACKAGE), "linear_crane_plant.slave:LinearCranePlant")
    return build_fmu(recipe, tmp_path_factory.mktemp("linear_fmu"))


@pytest.fixture(scope="session")
def swapped(fmus, linear_fmu):
    """{role: path} with the linear plant in the plant role."""
    return {**fmus, "plant": linear_fmu}


@pytest.fixture(scope="module")
def cli_run(swapped, tmp_path_factory):
    """``crane run --plant LinearCranePlant.fmu ...`` of fast III: (exit code, stdout, stderr, out dir)."""
    out = tmp_path_factory.mktemp("swap") / "fast-III-linear"
    args = [x for role, path in swapped.items() for x in (f"--{role}", path)]
    code, stdout, stderr = crane("run", "--trajectory", "fast", "--scenario", "III", "--out", out, *args)
    return code, stdout, stderr, out


@pytest.fixture(scope="module")
def master_runs(swapped, fmus):
    """In-process runs: (scenario, coupling, plant) -> Results, plant "linear" or "real"."""
    cache = {}

    def run(scenario="III", coupling="gauss-seidel", plant="linear"):
        key = (scenario, coupling, plant)
        if key not in cache:
            chosen = swapped if plant == "linear" else fmus
            cache[key] = Master(paper_case("fast", scenario, fmus=chosen, coupling=coupling)).run()
        return cache[key]

    return run


# ------------------------------------------------------------------------------------------------
# the FMU itself
# ------------------------------------------------------------------------------------------------
def test_linear_fmu_carries_the_contract_and_nothing_of_the_real_plant(linear_fmu, fmus):
    assert validate_fmu(str(linear_fmu)) == []
    md = read_model_description(str(linear_fmu))
    ours = {v.name: v for v in md.modelVariables}
    real = {v.name: v for v in read_model_description(str(fmus["plant"])).modelVariables}
    # every contract variable with the real plant's causality and unit
    for name in ("u_x", "u_y", "u_l", "f_wind_x", "f_wind_y", *CONTRACT_OUTPUTS,
                 "x0", "y0", "l0", "theta_x0", "theta_y0", "m"):
        assert ours[name].causality == real[name].causality, name
        assert ours[name].unit == real[name].unit, name
        assert ours[name].description, name
    assert md.coSimulation.modelIdentifier == "LinearCranePlant"
    # independent: it ships its own package and cranefmi, never crane_plant_fmu
    import zipfile

    shipped = {n.split("/")[1] for n in zipfile.ZipFile(linear_fmu).namelist()
               if n.startswith("resources/") and n.count("/") > 1}
    assert "linear_crane_plant" in shipped and "crane_plant_fmu" not in shipped
    for path in PACKAGE.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                modules = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""]
                assert not any(m.split(".")[0] == "crane_plant_fmu" for m in modules), path.name


def test_package_matrices_equal_the_lagrangian_linearization():
    # two derivations of the same linearization: the package's per-axis substitution and the
    # mass-matrix form here; with non-default values, so no coincidence of the rig's numbers helps
    p = linear_params(m=1.3, l0=0.37, g=9.7, B_ey=0.05, J_el=8e-3)
    A, B = continuous_model(p)
    A_ref, B_ref = lagrangian_model(p)
    assert np.allclose(A, A_ref, rtol=1e-12, atol=1e-12 * np.abs(A_ref).max())
    assert np.allclose(B, B_ref, rtol=1e-12, atol=1e-12 * np.abs(B_ref).max())
    # the couplings that make it a crane, not three free drives
    i = {s: n for n, s in enumerate(STATES)}
    assert A[i["v_x"], i["theta_x"]] > 0 and A[i["omega_x"], i["theta_x"]] < 0
    assert A[i["v_x"], i["theta_y"]] == 0 and A[i["omega_y"], i["v_x"]] == 0


def test_steps_are_exact_for_piecewise_constant_inputs():
    """The package's step equals a DOP853 integration (rtol 1e-12) of its own continuous model."""
    rng = np.random.default_rng(6)
    p = linear_params(theta_x0=0.02, theta_y0=-0.01)
    model = LinearCrane(p)
    A, B = continuous_model(p)
    z = model.z.copy()
    for k in range(40):
        u = rng.uniform(-3, 3, 3) + [0, 0, -1.0]
        wind = rng.uniform(-0.2, 0.2, 2)
        w = np.array([*u, *wind, 1.0])
        model.set_inputs(*u, *wind)
        model.step(H, k * H)
        z = solve_ivp(lambda t, s, w=w: A @ s + B @ w, (0, H), z, method="DOP853", rtol=1e-12, atol=1e-14).y[:, -1]
        assert np.abs(model.z - z).max() <= 1e-11, k
    outputs = dict(zip(LINEAR_OUTPUTS, model.outputs()))
    assert outputs["x_meas"] == outputs["x"] and outputs["theta_y_meas"] == outputs["theta_y"]


@pytest.mark.parametrize("axis", ["x", "y"])
def test_nonlinear_plant_departs_from_the_linear_model_at_second_order(axis):
    """The nonlinear plant (friction off) and this model agree to first order in the input size.

    Small piecewise-constant voltages on one trolley drive and on the hoist (around the voltage
    that holds the load) and a small wind force on the load, for 3 s: the difference must shrink
    as the amplitude squared, i.e. by 4 when the amplitude halves, while the responses
    themselves shrink by 2.  A term linearized wrongly (or left out) would leave a first-order
    difference, which halves.
    """
    from crane_plant_fmu.model import PlantModel, PlantParameters

    rng = np.random.default_rng(1)
    profile = rng.uniform(-1, 1, (300, 3))
    l0 = 0.35
    hold = -0.8 * 9.81 * 13e-3 * 13.5e-3 / 14e-4          # -r_l m g / K_el [V]
    states = ("x", "y", "l", "theta_x", "theta_y", "v_x", "v_y", "v_l", "omega_x", "omega_y")

    def difference(amplitude):
        real = PlantModel(PlantParameters.paper(friction=False, max_substep=1e-3, x0=0.1, y0=0.1, l0=l0))
        lin = LinearCrane(linear_params(x0=0.1, y0=0.1, l0=l0))
        worst, response = 0.0, 0.0
        for a, b, c in profile * amplitude:
            wind = 0.02 * c          # [N]: up to 0.08 N, a static deflection F/(m g) of up to 0.6 deg
            u = (a, 0.0, hold + b, wind, 0.0) if axis == "x" else (0.0, a, hold + b, 0.0, wind)
            real.set_inputs(*u)
            lin.set_inputs(*u)
            real.step(H)
            lin.step(H)
            ours = dict(zip(STATES, lin.z))
            theirs = dict(zip(states, real.s))
            worst = max(worst, max(abs(ours[s] - theirs[s]) for s in ("v_x", "v_y", "v_l", "omega_x", "omega_y",
                                                                     "theta_x", "theta_y")))
            response = max(response, abs(ours[f"omega_{axis}"]))
        return worst, response

    (d1, r1), (d2, r2) = difference(4.0), difference(2.0)
    # a real swing is excited (0.09 rad/s, 0.8 deg for x), and the model is linear in the input
    assert r1 > 0.05 and r2 == pytest.approx(r1 / 2, rel=1e-9)
    assert d1 < 0.01 * r1
    assert 3.5 < d1 / d2 < 4.5, (d1, d2)


# ------------------------------------------------------------------------------------------------
# the swap through the command line
# ------------------------------------------------------------------------------------------------
def test_cli_runs_the_loop_with_the_linear_plant(cli_run, linear_fmu):
    code, stdout, stderr, out = cli_run
    assert code == 0, stderr
    header = (out / "results.csv").read_text().splitlines()[0].split(",")
    plant_columns = [c.partition(".")[2] for c in header if c.startswith("plant.")]
    # the recorded plant is ours: its own outputs are there, the real plant's energy is not
    assert plant_columns == list(LINEAR_OUTPUTS)
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["components"]["plant"] == str(linear_fmu)
    assert metrics["complete"] and len(metrics["transitions"]) == 6
    # metrics and figures need only the contract's outputs
    assert sorted(p.name for p in out.glob("fig*.png")) == sorted(plots.FIGURES)


def test_cli_plant_outputs_are_the_linear_model_driven_by_the_recorded_voltages(cli_run):
    *_, out = cli_run
    results = read_csv(out / "results.csv")
    err, column = worst_difference(results, replay_open_loop(results))
    assert err <= EXACT, f"{column}: {err:.3e}"
    # the comparison sees a one-step shift of the voltages (other step semantics)
    shifted, _ = worst_difference(results, replay_open_loop(results, coupling="jacobi"))
    assert shifted >= DISTINCT


def test_cli_and_master_record_the_same_run(cli_run, master_runs):
    *_, out = cli_run
    from_file = read_csv(out / "results.csv")
    in_process = master_runs("III")
    assert from_file.columns == in_process.columns
    assert np.array_equal(from_file.data, in_process.data)


# ------------------------------------------------------------------------------------------------
# the swap through the master: the closed loop as the linear model predicts it
# ------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("scenario", ["I", "II", "III"])
@pytest.mark.parametrize("coupling", ["gauss-seidel", "jacobi"])
def test_closed_loop_is_the_offline_loop_of_the_cores_and_the_linear_model(master_runs, scenario, coupling):
    results = master_runs(scenario, coupling)
    assert results.complete and results.has("plant.f_load_x")
    prediction = offline_closed_loop(scenario, "fast", coupling, results.steps)
    err, column = worst_difference(results, prediction)
    assert err <= TIGHT, f"{column}: {err:.3e}"
    # the experiment ends where the offline planner says it does
    assert prediction["planner.finished"][-1] and not prediction["planner.finished"][-2]
    # the other coupling's loop is told apart
    other = "jacobi" if coupling == "gauss-seidel" else "gauss-seidel"
    wrong, _ = worst_difference(results, offline_closed_loop(scenario, "fast", other, results.steps),
                                roles=("plant",))
    assert wrong >= DISTINCT


def test_the_real_plant_is_not_what_the_linear_model_predicts(master_runs):
    # guards the tests above: had the swap silently kept the real plant, they would see this
    results = master_runs("III", plant="real")
    assert not results.has("plant.f_load_x")
    err, _ = worst_difference(results, replay_open_loop(results))
    assert err >= DISTINCT
    err, _ = worst_difference(results, offline_closed_loop("III", "fast", "gauss-seidel", results.steps),
                              roles=("plant",))
    assert err >= DISTINCT


def test_the_recorded_load_force_is_the_linear_models(master_runs):
    """f_load_* [N.m] at every row: -r m g theta on x and y, r_l m (l'' - g) on the hoist.

    l'' is the hoist's acceleration at t_k+1 under the voltage held over [t_k, t_k+1], which
    Gauss-Seidel records in the controller's row k+1 (row 0: u = 0, the load starts to fall).
    """
    results = master_runs("III")
    p = linear_params()
    r = {a: p[f"r_g{a}"] * p[f"R_p{a}"] for a in "xyl"}
    m, g = p["m"], p["g"]
    for a in "xy":
        assert np.allclose(results[f"plant.f_load_{a}"], -r[a] * m * g * results[f"plant.theta_{a}"],
                           rtol=1e-12, atol=0.0)
    u = np.concatenate([[0.0], results["controller.u_l"][1:]])
    acc = (p["K_el"] / r["l"] * u - p["B_el"] / r["l"] * results["plant.v_l"] + m * g) / (p["J_el"] / r["l"] + m)
    assert np.allclose(results["plant.f_load_l"], r["l"] * m * (acc - g), rtol=1e-9, atol=1e-15)
    # holding the load, the hoist carries its weight: about -r_l m g throughout
    assert np.abs(results["plant.f_load_l"] / (-r["l"] * m * g) - 1).max() < 0.2


# ------------------------------------------------------------------------------------------------
# what the linear model predicts about the loop at rest, derived from eqs. (19)-(23), (27)
# ------------------------------------------------------------------------------------------------
def rest_loop_matrix(axis, feedforward, l0):
    r"""One trolley direction of the closed loop at rest, linearized: X(k+1) = M X(k).

    X = [d - d_ref, v, theta, omega, d_hat - d_ref, v_hat] at t_k [m, m/s, rad, rad/s, m, m/s]:
    the linear plant (exact ZOH, swing about l0), the controller's observer (23) and law (22),
    (27) with the ZOH a1, b1, bd1 of (19) and Table 3 gains.  At rest s_ref is constant,
    v_ref = uc = 0 (so f_cf = 0) and the load disturbance (12) is, to first order,
    :math:`\hat f_d = -r m g \theta_{meas}` with the unquantized angle of this plant; the swing
    rates enter it squared, so the swing observer drops out.
    """
    p = linear_params(l0=l0)
    c = ControllerParameters.paper()
    A, B = lagrangian_model(p)
    Phi, Gamma, *_ = cont2discrete((A, B, np.eye(10), np.zeros((10, 6))), H, method="zoh")
    rows = [STATES.index(s) for s in (axis, f"v_{axis}", f"theta_{axis}", f"omega_{axis}")]
    plant_A, plant_B = Phi[np.ix_(rows, rows)], Gamma[rows, "xyl".index(axis)]
    J, Be, Ke = c.axis("J_e", axis), c.axis("B_e", axis), c.axis("K_e", axis)
    a1 = math.exp(-Be * c.T_s / J)
    b1, bd1 = Ke / Be * (1 - a1), (1 - a1) / Be
    k1, k2, l1, l2 = (c.axis(n, axis) for n in ("k1", "k2", "l1", "l2"))
    f_theta = -c.axis("r_g", axis) * c.axis("R_p", axis) * c.m * c.g      # f_hat = f_theta * theta [N.m/rad]
    u = np.array([0, 0, (bd1 / b1) * f_theta if feedforward else 0.0, 0, -k1, -k2])
    M = np.zeros((6, 6))
    M[:4, :4] = plant_A
    M[:4] += np.outer(plant_B, u)
    M[4] = [l1, 0, 0, 0, 1 - l1, c.T_s]
    M[5] = b1 * u + np.array([l2, 0, -bd1 * f_theta, 0, -l2, a1])
    return M


@pytest.fixture(scope="module")
def rest_runs(swapped, master_runs):
    """Scenario -> a run held 30 s at rest after the experiment, and the first row of that rest."""
    cache = {}

    def run(scenario):
        if scenario not in cache:
            steps = master_runs(scenario).steps
            cfg = replace(paper_case("fast", scenario, fmus=swapped), stop_time=(steps * H) + 30.0, stop_when=None)
            results = Master(cfg).run()
            moving = np.nonzero(results["planner.zone"][1:] != 0)[0]
            cache[scenario] = results, int(moving[-1]) + 2          # first row R with sample R at rest
        return cache[scenario]

    return run


@pytest.mark.parametrize("scenario", ["I", "II", "III"])
@pytest.mark.parametrize("axis", ["x", "y"])
def test_residual_swing_at_rest_follows_the_linearized_loop(rest_runs, scenario, axis):
    """After the last transition the loop is the autonomous X(k+1) = M X(k) of rest_loop_matrix.

    The recorded states over 30 s follow M^k X(R) to second order in the swing angle, and the
    swing grows or decays as M's dominant eigenvalue says: with the computed-torque feedforward
    on, |lambda| is slightly above 1 (the feedforward holds theta(t_k) over the step and so
    pumps the swing of a frictionless trolley a little); without it the trolley's feedback damps it.
    """
    results, start = rest_runs(scenario)
    feedforward = PAPER_CASES[scenario]["controller"]["feedforward"]
    M = rest_loop_matrix(axis, feedforward, results["planner.l_ref"][0])
    ref = results[f"planner.{axis}_ref"][start + 1]
    assert np.all(results[f"planner.v_{axis}_ref"][start + 1:] == 0.0)
    X = np.stack([results[f"plant.{axis}"] - ref, results[f"plant.v_{axis}"], results[f"plant.theta_{axis}"],
                  results[f"plant.omega_{axis}"], results[f"controller.{axis}_est"] - ref,
                  results[f"controller.v_{axis}_est"]], axis=1)[start:]
    predicted = [X[0]]
    for _ in range(len(X) - 1):
        predicted.append(M @ predicted[-1])
    predicted = np.array(predicted)
    theta_max = np.abs(X[:, 2]).max()
    assert len(X) > 3000 and theta_max > np.radians(0.2)          # a real swing to predict
    relative = np.abs(predicted - X).max(axis=0) / np.abs(X).max(axis=0)
    assert relative.max() <= 3 * theta_max ** 2, (relative, theta_max)
    rho = np.abs(np.linalg.eigvals(M)).max()
    window = 200                                                # two swing periods
    observed = np.abs(X[-window:, 2]).max() / np.abs(X[:window, 2]).max()
    expected = np.abs(predicted[-window:, 2]).max() / np.abs(predicted[:window, 2]).max()
    assert observed == pytest.approx(expected, rel=2e-3)
    if feedforward:
        assert rho > 1.0 and observed > 1.0
    else:
        assert rho < 1.0 and observed < 0.9


def test_gravity_offset_of_the_hoist_is_the_position_loop_stiffness(master_runs):
    """At rest the hoist holds m g; the linear model predicts where it settles.

    Without feedforward (I) the feedback alone supplies the holding voltage
    u = -r_l m g / K_el = k1_l (l_ref - l), and the observer, which knows f_d, agrees with the
    measurement there: l - l_ref = r_l m g / (K_el k1_l) = 0.256 mm.  With feedforward (II) the
    computed torque supplies it and the offset vanishes (the real plant's stiction would not).
    """
    c = ControllerParameters.paper()
    offset = c.r_gl * c.R_pl * c.m * c.g / (c.K_el * c.k1_l)
    end = {s: master_runs(s)["plant.l"][-1] - master_runs(s)["planner.l_ref"][-1] for s in ("I", "II")}
    assert end["I"] == pytest.approx(offset, rel=1e-3)
    assert abs(end["II"]) <= 1e-3 * offset


# ------------------------------------------------------------------------------------------------
# refusals through --plant: a contract output missing, a contract input in another unit
# ------------------------------------------------------------------------------------------------
def one_line(code, stderr):
    assert code == 2, stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    return lines[0]


def test_cli_refuses_a_plant_lacking_theta_x_meas(fmus, tmp_path):
    fake = build_fake_plant(tmp_path, "swapnothetax", drop={"theta_x_meas"})
    args = [x for role, path in {**fmus, "plant": fake}.items() for x in (f"--{role}", path)]
    line = one_line(*crane("run", "--out", tmp_path / "o", *args)[::2])
    assert line == ("crane: error: plant FMU FakePlantSwapnothetax.fmu lacks required output 'theta_x_meas' of the "
                    "contract (role plant)")
    assert not (tmp_path / "o" / "results.csv").exists()


