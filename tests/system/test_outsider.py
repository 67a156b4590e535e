"""An outsider's controller, every signal under its own names, through ``crane`` as a newcomer meets it.

``tests/system/outsider_controller/OutsiderController.py`` is a plain pythonfmu script
(``xm, ym, lm, xr, vxr, ...`` in, ``ux, uy, ul`` out) built with pythonfmu's own builder, as
its author would.  Mapping only its outputs used to run to exit 0 with 0 V and 636 mm of
error; now the run is refused with the ``--rename`` options that connect it, and those very
options, pasted, give a run that ends every transition within a millimetre.
"""
from __future__ import annotations

import ast
import json
import re
import shlex
import sys
from pathlib import Path

import pytest
from pythonfmu import FmuBuilder

from cranefmi import contract
from orchestration.crane.fmus import CATALOGUE
from tests.helpers.cli import crane, error_line, fmu_args

SCRIPT = Path(__file__).resolve().parent / "outsider_controller" / "OutsiderController.py"
OUTPUTS = ("--rename", "controller.ux=u_x", "--rename", "controller.uy=u_y", "--rename", "controller.ul=u_l")
#: the outsider's inputs and the contract signals they are
INPUTS = {"xm": "x_meas", "ym": "y_meas", "lm": "l_meas", "xr": "x_ref", "vxr": "v_x_ref", "yr": "y_ref",
          "vyr": "v_y_ref", "lr": "l_ref", "vlr": "v_l_ref"}


@pytest.fixture(scope="module")
def outsider(tmp_path_factory) -> Path:
    """OutsiderController.fmu, built by pythonfmu's FmuBuilder alone (no project plumbing)."""
    out = tmp_path_factory.mktemp("outsider") / "OutsiderController.fmu"
    path_before, module_before = list(sys.path), sys.modules.get(SCRIPT.stem)
    try:
        FmuBuilder.build_FMU(SCRIPT, dest=out)
    finally:  # pythonfmu imports the script as a top-level module and leaves its folder on sys.path
        sys.path[:] = path_before
        if module_before is None:
            sys.modules.pop(SCRIPT.stem, None)
    return out


def run(fmus, outsider, out: Path, *options) -> tuple[int, str, str]:
    return crane("run", "--no-figures", "--out", out, *fmu_args({**fmus, "controller": outsider}), *options)


def test_the_script_is_an_outsiders():
    tree = ast.parse(SCRIPT.read_text())
    imported = {alias.name.split(".")[0] for node in ast.walk(tree) if isinstance(node, ast.Import)
                for alias in node.names}
    imported |= {node.module.split(".")[0] for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
    assert imported <= set(sys.stdlib_module_names) | {"pythonfmu"}, imported


def test_outputs_alone_mapped_is_refused_with_paste_ready_renames_that_then_run(fmus, outsider, tmp_path):
    code, _, err = run(fmus, outsider, tmp_path / "refused", *OUTPUTS)
    assert code == 2, err
    line = error_line(err)
    assert not (tmp_path / "refused" / "results.csv").exists()
    for own, signal in INPUTS.items():
        producer = "plant" if signal.endswith("_meas") else "planner"
        assert (f"controller.{own} has no producer while {producer}.{signal} goes unconsumed: "
                f"--rename controller.{own}={signal}") in line
    assert "--allow-unconnected controller.xm" in line
    # the options the refusal offers, pasted as they are, connect the controller
    pasted = re.search(r"to connect them all: (.*?); to keep", line).group(1)
    assert pasted == " ".join(f"--rename controller.{own}={signal}" for own, signal in INPUTS.items())
    code, out, err = run(fmus, outsider, tmp_path / "mapped", *OUTPUTS, *shlex.split(pasted))
    assert code == 0, err
    metrics = json.loads((tmp_path / "mapped" / "metrics.json").read_text())
    assert 0.0 < metrics["max_end_of_transition_error_mm"] < 1.0
    assert all(0.0 < metrics["max_abs_u_V"][axis] < 24.0 for axis in "xyl")
    # no input of the controller is left at its start value any more
    assert not [w for w in err.splitlines() if "no producer" in w and "controller." in w], err


def test_nothing_mapped_is_refused_with_one_paste_that_maps_both_ways(fmus, outsider, tmp_path):
    code, _, err = run(fmus, outsider, tmp_path / "bare")
    line = error_line(err)
    assert code == 2
    for axis in "xyl":
        assert (f"lacks required output 'u_{axis}' of the contract (role controller); closest: "
                f"--rename controller.u{axis}=u_{axis}") in line
    pasted = re.search(r"to connect them all: (.*?); to keep", line).group(1)
    assert pasted.endswith(" --rename controller.ux=u_x --rename controller.uy=u_y --rename controller.ul=u_l")
    code, _, err = run(fmus, outsider, tmp_path / "pasted", *shlex.split(pasted))
    assert code == 0, err
    metrics = json.loads((tmp_path / "pasted" / "metrics.json").read_text())
    assert metrics["max_end_of_transition_error_mm"] < 1.0


def test_an_input_allowed_unconnected_runs_with_a_note_in_a_scenario_file_too(fmus, outsider, tmp_path):
    renames = {**{f"controller.{o}": s for o, s in INPUTS.items() if o != "vlr"}, "controller.ux": "u_x",
               "controller.uy": "u_y", "controller.ul": "u_l"}
    options = [x for own, signal in renames.items() for x in ("--rename", f"{own}={signal}")]
    code, _, err = run(fmus, outsider, tmp_path / "cli", *options, "--allow-unconnected", "controller.vlr")
    assert code == 0, err
    assert "crane: warning: allowed unconnected, kept at the start value: controller.vlr = 0" in err
    scenario = tmp_path / "outsider.toml"
    table = "\n".join(f'{own.split(".")[1]} = "{signal}"' for own, signal in renames.items())
    scenario.write_text(f'allow_unconnected = ["controller.vlr"]\n\n[fmus]\ncontroller = "{outsider}"\n\n'
                        f"[rename.controller]\n{table}\n")
    code, _, err = crane("run", "--no-figures", "--out", tmp_path / "file", "--config", scenario,
                         *fmu_args({"planner": fmus["planner"], "plant": fmus["plant"]}))
    assert code == 0, err
    assert "allowed unconnected, kept at the start value: controller.vlr = 0" in err
    # the same file without the key is refused, naming the one input
    scenario.write_text(scenario.read_text().replace('allow_unconnected = ["controller.vlr"]\n', ""))
    code, _, err = crane("run", "--no-figures", "--out", tmp_path / "file2", "--config", scenario,
                         *fmu_args({"planner": fmus["planner"], "plant": fmus["plant"]}))
    assert code == 2 and error_line(err).startswith(
        "2 problems: (1) controller.vlr has no producer while planner.v_l_ref goes unconsumed: "
        "--rename controller.vlr=v_l_ref")


def test_describe_maps_the_outsiders_variables_onto_the_contract(outsider):
    code, out, err = crane("describe", outsider)
    assert code == 0, err
    lines = out.splitlines()
    assert lines[0].startswith("OutsiderController.fmu: OutsiderController, FMI 2.0 co-simulation")
    assert "role controller (fits best; choose another with --role)" in lines[0]
    rows = {line.split()[1]: line for line in lines[3:] if line.startswith("  ")}
    for own, signal in {**INPUTS, "ux": "u_x", "uy": "u_y", "ul": "u_l"}.items():
        assert f"~ {signal}? --rename controller.{own}={signal}" in rows[own]
    assert rows["xm"].split()[:4] == ["input", "xm", "Real", "0.05"]      # no unit, no bounds: start 0.05
    assert rows["xm"].endswith("measured trolley position x [m]")
    assert rows["kpx"].split()[:4] == ["parameter", "kpx", "Real", "2500"]
    assert lines[-1] == ("required by the contract (role controller), missing 3 of 3: "
                         "u_x (output; closest: --rename controller.ux=u_x), "
                         "u_y (output; closest: --rename controller.uy=u_y), "
                         "u_l (output; closest: --rename controller.ul=u_l)")


@pytest.mark.parametrize("key", sorted(CATALOGUE))
def test_describe_finds_the_role_of_our_fmus_and_every_contract_signal(build, key):
    role = key.split("_")[-1]                   # lqr_controller is a controller, shaper_planner a planner
    code, out, err = crane("describe", build(key))
    assert code == 0, err
    lines = out.splitlines()
    assert lines[0].startswith(f"{CATALOGUE[key].file_name}: {CATALOGUE[key].model_name}, FMI 2.0 co-simulation")
    assert f"; role {role} (fits best" in lines[0]
    assert lines[-1] == f"required by the contract (role {role}): all {len(contract.required(role))} declared"
    assert " ~ " not in out                     # our names are the contract's: nothing to map
    rows = {line.split()[1]: line for line in lines[3:-1]}
    declared = [sig for sig in contract.for_role(role) if sig.name in rows]
    assert {s.name for s in contract.required(role)} <= {s.name for s in declared}
    for sig in declared:
        assert f"= {sig.name}" in rows[sig.name], rows[sig.name]
        if sig.unit:
            assert rows[sig.name].split()[3] == sig.unit


def test_describe_with_another_role_says_what_is_missing(build):
    code, out, _ = crane("describe", build("controller"), "--role", "plant")
    assert code == 0
    lines = out.splitlines()
    assert "role plant (as given)" in lines[0]
    assert lines[-1].startswith("required by the contract (role plant), missing ")
    assert "x_meas: the contract needs an output" in out


def test_describe_refuses_a_missing_file(tmp_path):
    code, _, err = crane("describe", tmp_path / "none.fmu")
    assert code == 2 and error_line(err) == f"fmu: FMU file {tmp_path / 'none.fmu'} does not exist"
