"""The third-party examples of ``examples/``: built with plain pythonfmu, run through ``crane run``.

The examples are built once per session into a checkout-like temporary folder
(``fmus/examples/`` plus the examples' scenario files, so that the relative FMU path in
``examples/renamed_controller/scenario.toml`` resolves as it does in the checkout).  Every run
goes through the command line, with this session's freshly built CranePlant, CranePlanner and
CraneController in the roles the example does not fill.

What each example's README.md documents, checked here:

* ``crane run --controller PDController.fmu``: the paper's fast trajectory with a PD controller
  that has no swing estimates and takes no ``a_*_cmd``;
* ``crane run --planner ZVPlanner.fmu``: ZV-shaped moves, no ``finished`` output, so the run
  ends at the FMU's DefaultExperiment stopTime;
* ``crane run --config examples/renamed_controller/scenario.toml``: a controller whose outputs
  ``voltage_*`` are mapped to the contract's ``u_*``; recorded under the contract names, and
  the same run as the PD controller's.

Each goal is checked when the planner's reference has come to rest on it (end of the move) and
at the end of the dwell that follows; the results columns are ``<role>.<contract name>``.

The quick start of ``README.md`` and the swap commands of ``docs/components.md`` are run as
written by ``tests/system/test_docs_commands.py``, with every other documented command.
"""
from __future__ import annotations

import ast
import json
import math
import shutil
import subprocess
import sys
import textwrap
import zipfile
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Optional

import numpy as np
import pytest
from fmpy import read_model_description

from orchestration.build.examples import EXAMPLES, build_examples
from orchestration.store.folder import read_csv
from tests.helpers.repo import ROOT

#: the moves of every example run: forward to GOAL, back to START, three times
START, GOAL = (0.05, 0.05), (0.50, 0.50)
GOALS = [GOAL, START] * 3
#: end of every example run [s]: the CranePlanner's experiment, and the ZVPlanner's stopTime
STOP_TIME = 54.0
G = 9.81
#: a reference stands still when both trolley reference velocities are below this [m/s]
AT_REST = 1e-12
#: a rest shorter than this [s] is the sample at a move's start, not a dwell
MIN_REST = 1.0
#: top-level packages of this project, which an outsider's script cannot import
#: the examples built with pythonfmu (FMI 2.0); tests/system/test_example_fmi3.py checks the pythonfmu3 ones
FMI2_EXAMPLES = tuple(e for e in EXAMPLES if e.fmi_version == "2.0")
PROJECT_PACKAGES = {"cranefmi", "cranefmi3", "orchestration", "controller_fmu", "planner_fmu", "crane_plant_fmu", "tests"}


@dataclass(frozen=True)
class Tolerance:
    """What an example's README.md promises (mm, degrees, V)."""

    trolley_mm: float              # trolley XY distance from the goal, end of every move and dwell
    load_mm: float                 # load XY distance from the goal, end of every dwell
    rope_mm: float                 # rope length against its reference, end of every dwell
    peak_swing_deg: float
    max_u_V: float                 # every axis
    residual_swing_deg: Optional[float] = None   # swing amplitude at the end of every dwell


#: examples/pd_controller/README.md and examples/renamed_controller/README.md
PD_TOLERANCE = Tolerance(trolley_mm=1.5, load_mm=5.0, rope_mm=0.5, peak_swing_deg=4.0, max_u_V=21.0)
#: examples/zv_planner/README.md
ZV_TOLERANCE = Tolerance(trolley_mm=0.5, load_mm=0.5, rope_mm=0.5, peak_swing_deg=0.7, max_u_V=14.0,
                         residual_swing_deg=0.15)


# ------------------------------------------------------------------------------------------------
# fixtures
# ------------------------------------------------------------------------------------------------
@dataclass
class Run:
    """One ``crane run``: its process and its output folder."""

    proc: subprocess.CompletedProcess
    out: Path

    def describe(self) -> str:
        return f"exit code {self.proc.returncode}\nstdout:\n{self.proc.stdout}\nstderr:\n{self.proc.stderr}"

    @cached_property
    def results(self):
        return read_csv(self.out / "results.csv")

    @cached_property
    def metrics(self) -> dict:
        return json.loads((self.out / "metrics.json").read_text())


@pytest.fixture(scope="session")
def example_checkout(tmp_path_factory):
    """(folder, {model name: FMU path}): the examples built into ``<folder>/fmus/examples`` and
    their scenario files copied to ``<folder>/examples/<example>/``."""
    root = tmp_path_factory.mktemp("examples_checkout")
    built = build_examples(root / "fmus" / "examples")
    for example in EXAMPLES:
        for toml in sorted((ROOT / "examples" / example.folder).glob("*.toml")):
            dest = root / "examples" / example.folder
            dest.mkdir(parents=True, exist_ok=True)
            shutil.copy2(toml, dest / toml.name)
    return root, {path.stem: path for path in built}


@pytest.fixture(scope="session")
def runs(fmus, example_checkout, tmp_path_factory):
    """``runs(name)`` -> the :class:`Run` of one example ("pd", "zv", "renamed"), cached."""
    root, built = example_checkout
    commands = {
        "pd": ["--controller", built["PDController"], "--planner", fmus["planner"], "--plant", fmus["plant"]],
        "zv": ["--planner", built["ZVPlanner"], "--controller", fmus["controller"], "--plant", fmus["plant"]],
        "renamed": ["--config", root / "examples" / "renamed_controller" / "scenario.toml",
                    "--planner", fmus["planner"], "--plant", fmus["plant"]],
    }
    cache: dict[str, Run] = {}

    def run(name: str) -> Run:
        if name not in cache:
            out = tmp_path_factory.mktemp(f"example_{name}") / name
            proc = subprocess.run([sys.executable, "-m", "orchestration.cli", "run", "--out", str(out),
                                   "--no-figures", *map(str, commands[name])],
                                  cwd=ROOT, capture_output=True, text=True, timeout=300)
            cache[name] = Run(proc, out)
        return cache[name]

    return run


# ------------------------------------------------------------------------------------------------
# the analysis of a run
# ------------------------------------------------------------------------------------------------
def rest_segments(r) -> list[tuple[int, int]]:
    """Row ranges ``(first, last)`` where the planner's trolley reference stands still for at
    least MIN_REST: one per goal, from the end of its move to the end of its dwell."""
    rest = (np.abs(r["planner.v_x_ref"]) < AT_REST) & (np.abs(r["planner.v_y_ref"]) < AT_REST)
    h = float(r.time[1] - r.time[0])
    edges = np.flatnonzero(np.diff(np.concatenate(([0], rest.astype(int), [0]))))
    segments = []
    for first, end in zip(edges[::2], edges[1::2]):
        last = end - 1
        if first > 0 and (last - first) * h >= MIN_REST:     # not the start, and a real dwell
            segments.append((int(first), int(last)))
    return segments


def swing_amplitude_deg(r, row: int) -> float:
    """max over X, Y of sqrt(theta^2 + (omega/w)^2), w = sqrt(g/l), at one row [deg]."""
    w = math.sqrt(G / r["plant.l"][row])
    return math.degrees(max(math.hypot(r[f"plant.theta_{a}"][row], r[f"plant.omega_{a}"][row] / w)
                            for a in ("x", "y")))


def goal_problems(r, tol: Tolerance) -> list[str]:
    """Every way the run misses a documented tolerance at its goals (empty: none)."""
    segments = rest_segments(r)
    times = [(round(r.time[a], 2), round(r.time[b], 2)) for a, b in segments]
    if len(segments) != len(GOALS):
        return [f"expected {len(GOALS)} rests at a goal, found {len(segments)} at {times}"]
    problems = []
    for n, ((first, last), goal) in enumerate(zip(segments, GOALS), 1):
        ref = (r["planner.x_ref"][first], r["planner.y_ref"][first])
        if not np.allclose(ref, goal, atol=1e-9, rtol=0.0):
            problems.append(f"move {n}: the reference rests at {ref}, not at the goal {goal}")
            continue
        for row, when in ((first, "end of move"), (last, "end of dwell")):
            err = 1e3 * math.hypot(r["plant.x"][row] - goal[0], r["plant.y"][row] - goal[1])
            if not err <= tol.trolley_mm:
                problems.append(f"move {n}, {when} (t = {r.time[row]:.2f} s): trolley {err:.3f} mm from "
                                f"the goal > {tol.trolley_mm} mm")
        load = 1e3 * math.hypot(r["plant.load_x"][last] - goal[0], r["plant.load_y"][last] - goal[1])
        if not load <= tol.load_mm:
            problems.append(f"move {n}, end of dwell: load {load:.3f} mm from the goal > {tol.load_mm} mm")
        rope = 1e3 * abs(r["plant.l"][last] - r["planner.l_ref"][last])
        if not rope <= tol.rope_mm:
            problems.append(f"move {n}, end of dwell: rope {rope:.3f} mm off its reference "
                            f"> {tol.rope_mm} mm")
        if tol.residual_swing_deg is not None:
            amp = swing_amplitude_deg(r, last)
            if not amp <= tol.residual_swing_deg:
                problems.append(f"move {n}, end of dwell: residual swing {amp:.3f} deg "
                                f"> {tol.residual_swing_deg} deg")
    return problems


def check_run(run: Run, tol: Tolerance):
    """Exit code, files, goals, and the metrics against the documented tolerance."""
    assert run.proc.returncode == 0, run.describe()
    assert (run.out / "results.csv").is_file(), run.describe()
    assert (run.out / "metrics.json").is_file(), run.describe()
    r, m = run.results, run.metrics
    assert r.time[-1] == pytest.approx(STOP_TIME, abs=1e-9)
    problems = goal_problems(r, tol)
    assert not problems, "\n".join(problems)
    # the metrics are there, agree with the recorded signals, and meet the tolerance
    peak = math.degrees(max(np.abs(r["plant.theta_x"]).max(), np.abs(r["plant.theta_y"]).max()))
    assert m["peak_swing_deg"] == pytest.approx(peak, rel=1e-9)
    assert m["peak_swing_deg"] <= tol.peak_swing_deg
    assert set(m["max_abs_u_V"]) == {"x", "y", "l"}
    for axis, value in m["max_abs_u_V"].items():
        assert value <= tol.max_u_V, f"max |u_{axis}| = {value} V > {tol.max_u_V} V"
        assert np.abs(r[f"controller.u_{axis}"]).max() <= tol.max_u_V


# ------------------------------------------------------------------------------------------------
# the FMUs: what an outsider builds
# ------------------------------------------------------------------------------------------------
def test_example_scripts_import_nothing_from_the_project():
    for example in EXAMPLES:
        tree = ast.parse(example.script.read_text(), str(example.script))
        imported = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                imported.update(alias.name.split(".")[0] for alias in node.names)
            elif isinstance(node, ast.ImportFrom):
                assert node.level == 0, f"{example.script.name}: relative import"
                imported.add(node.module.split(".")[0])
        assert imported & PROJECT_PACKAGES == set(), example.script.name
        builder = "pythonfmu3" if example.fmi_version == "3.0" else "pythonfmu"
        assert imported <= set(sys.stdlib_module_names) | {builder}, (example.script.name, imported)


def test_examples_are_plain_pythonfmu_fmus(example_checkout):
    _, built = example_checkout
    assert sorted(built) == sorted(e.model_name for e in EXAMPLES)
    import pythonfmu

    own_binary = (Path(pythonfmu.__file__).parent / "resources" / "binaries" / "linux64"
                  / "libpythonfmu-export.so").read_bytes()
    for name, path in ((e.model_name, built[e.model_name]) for e in FMI2_EXAMPLES):
        md = read_model_description(str(path))
        assert md.generationTool.startswith("PythonFMU"), name
        assert md.coSimulation.modelIdentifier == name
        assert not md.unitDefinitions, name
        assert all(getattr(v, "unit", None) is None for v in md.modelVariables), name
        with zipfile.ZipFile(path) as z:
            names = z.namelist()
            # pythonfmu's own binary, no status shim in front of it
            assert z.read(f"binaries/linux64/{name}.so") == own_binary, name
        resources = {n.split("/")[1] for n in names if n.startswith("resources/")}
        assert resources == {f"{name}.py", "pythonfmu", "slavemodule.txt"}, (name, resources)


def test_examples_keep_their_globals_alive_over_many_instances(example_checkout):
    """pythonfmu 0.7 releases a reference to the script's globals on every instantiation that it
    never took; the scripts' _take_module_reference gives it back.  Checked exactly, in a
    process of its own: after 12 instances of each FMU, the dictionary's reference count must
    cover every reference that its referrers hold.  Without the work-around it falls short by
    one per instance, and the dictionary is freed while it is still in use."""
    _, built = example_checkout
    script = textwrap.dedent("""
        import gc, sys
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave
        for path in sys.argv[1:]:
            md = read_model_description(path)
            name = md.coSimulation.modelIdentifier
            for i in range(12):
                fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=name,
                                instanceName=f"i{i}")
                fmu.instantiate()
                fmu.setupExperiment(startTime=0.0)
                fmu.enterInitializationMode()
                fmu.exitInitializationMode()
                for k in range(5):
                    fmu.doStep(k * 0.01, 0.01)          # fmpy raises on a status worse than warning
                fmu.terminate()
                fmu.freeInstance()
            gc.collect()
            namespace = vars(sys.modules[name])
            held = sum(sum(1 for item in ref if item is namespace) if isinstance(ref, list) else 1
                       for ref in gc.get_referrers(namespace))
            print(name, sys.getrefcount(namespace) - 1 - held)
    """)
    fmi2 = [built[e.model_name] for e in FMI2_EXAMPLES]
    proc = subprocess.run([sys.executable, "-c", script, *map(str, fmi2)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, (proc.returncode, proc.stdout, proc.stderr)
    surplus = {name: int(count) for name, count in (line.split() for line in proc.stdout.splitlines())}
    assert set(surplus) == {e.model_name for e in FMI2_EXAMPLES}, proc.stdout
    assert all(count >= 0 for count in surplus.values()), f"references missing: {surplus}"


def test_zv_planner_declares_its_experiment(example_checkout):
    _, built = example_checkout
    experiment = read_model_description(str(built["ZVPlanner"])).defaultExperiment
    assert float(experiment.startTime) == 0.0
    assert float(experiment.stopTime) == STOP_TIME
    assert float(experiment.stepSize) == 0.01
    names = {v.name for v in read_model_description(str(built["ZVPlanner"])).modelVariables}
    assert "finished" not in names and "zone" not in names


# ------------------------------------------------------------------------------------------------
# the runs
# ------------------------------------------------------------------------------------------------
def test_pd_controller_reaches_every_goal(runs):
    run = runs("pd")
    check_run(run, PD_TOLERANCE)
    assert not any(c.startswith("controller.theta_") for c in run.results.columns)


def test_zv_planner_reaches_every_goal_and_stops_at_its_stop_time(runs, example_checkout):
    run = runs("zv")
    check_run(run, ZV_TOLERANCE)
    _, built = example_checkout
    stop = float(read_model_description(str(built["ZVPlanner"])).defaultExperiment.stopTime)
    r = run.results
    assert r.time[-1] == pytest.approx(stop, abs=1e-9)
    assert r.steps == round(stop / 0.01)
    assert run.metrics["simulated_time_s"] == pytest.approx(stop, abs=1e-9)
    # the rope is held at the shaper's length the whole run
    assert np.all(r["planner.l_ref"] == 0.20)


def test_renamed_controller_is_recorded_under_the_contract_names(runs):
    run = runs("renamed")
    check_run(run, PD_TOLERANCE)
    columns = run.results.columns
    for axis in ("x", "y", "l"):
        assert f"controller.u_{axis}" in columns
        assert f"controller.voltage_{axis}" not in columns


def test_renamed_controller_runs_exactly_like_the_pd_controller(runs):
    """Same law, same gains, same order of operations: a swapped or lost mapping would show."""
    renamed, pd = runs("renamed"), runs("pd")
    assert renamed.proc.returncode == 0, renamed.describe()
    assert pd.proc.returncode == 0, pd.describe()
    a, b = renamed.results, pd.results
    assert a.data.shape[0] == b.data.shape[0]
    for column in ("controller.u_x", "controller.u_y", "controller.u_l", "plant.x", "plant.y", "plant.l",
                   "plant.theta_x", "plant.theta_y"):
        assert np.max(np.abs(a[column] - b[column])) <= 1e-12, column


def test_an_ssp_with_a_strangers_connector_names_runs_end_to_end(runs, fmus, example_checkout, tmp_path):
    """Exported with the renamed controller, the SSD joins ``controller.voltage_x`` to
    ``plant.u_x``; the SSP run maps it back to the contract and post-processes it whole."""
    root, _ = example_checkout
    ssp = tmp_path / "renamed.ssp"
    proc = subprocess.run([sys.executable, "-m", "orchestration.cli", "export-ssp", "--out", str(ssp),
                           "--config", str(root / "examples" / "renamed_controller" / "scenario.toml"),
                           "--planner", str(fmus["planner"]), "--plant", str(fmus["plant"])],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    with zipfile.ZipFile(ssp) as z:
        ssd = z.read("SystemStructure.ssd").decode()
    assert ('startElement="controller" startConnector="voltage_x" endElement="plant" endConnector="u_x"'
            in ssd)
    out = tmp_path / "ssp-run"
    proc = subprocess.run([sys.executable, "-m", "orchestration.cli", "run", "--ssp", str(ssp), "--no-figures",
                           "--out", str(out)], cwd=ROOT, capture_output=True, text=True, timeout=300)
    run = Run(proc, out)
    check_run(run, PD_TOLERANCE)
    assert run.metrics["renames"] == {"controller": {"voltage_x": "u_x", "voltage_y": "u_y", "voltage_l": "u_l"}}
    pd = runs("pd").results
    for column in ("controller.u_x", "controller.u_l", "plant.x", "plant.theta_y"):
        assert np.max(np.abs(run.results[column] - pd[column])) <= 1e-12, column
