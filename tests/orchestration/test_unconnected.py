"""Inputs left without a producer: kept at their start value, refused when they cannot be meant, or allowed.

The FMUs are model descriptions only (``tests.helpers.descriptions``): a PD controller whose
every signal has a name of its own (``xm`` for ``x_meas``, ``ux`` for ``u_x``).
"""
from dataclasses import replace

import pytest

from cranefmi import contract
from orchestration.cosim.errors import ConfigError
from orchestration.cosim.master import Master
from orchestration.cosim.rules import NO_RULES
from orchestration.crane.scenarios import paper_case
from tests.helpers.cli import crane, error_line
from tests.helpers.descriptions import description_fmu
from tests.helpers.repo import ROOT
from tests.orchestration.test_contract_rules import PD_ROWS

#: the controller's own names for its inputs and outputs
INPUTS = {"x_meas": "xm", "y_meas": "ym", "l_meas": "lm", "x_ref": "xr", "v_x_ref": "vxr", "y_ref": "yr",
          "v_y_ref": "vyr", "l_ref": "lr", "v_l_ref": "vlr"}
OUTPUTS = {"u_x": "ux", "u_y": "uy", "u_l": "ul"}


def mapping(names):
    return {own: signal for signal, own in names.items()}


@pytest.fixture
def system(tmp_path):
    """The paper's fast III with the own-named PD controller, nothing mapped yet."""
    ours = {role: description_fmu(tmp_path, f"Our{role.capitalize()}", role) for role in contract.ROLES}
    own = description_fmu(tmp_path, "Own", "controller", keep=PD_ROWS, rename={**INPUTS, **OUTPUTS})
    return paper_case(fmus={**ours, "controller": own})


def problems(cfg):
    with pytest.raises(ConfigError) as err:
        Master(cfg)
    return err.value.problems


def test_inputs_under_own_names_are_refused_when_only_the_outputs_are_mapped(system):
    found = problems(replace(system, renames={"controller": mapping(OUTPUTS)}))
    assert len(found) == len(INPUTS) + 1
    assert found[0] == ("controller.xm has no producer while plant.x_meas goes unconsumed: "
                        "--rename controller.xm=x_meas (else y_meas, x_ref)")
    # every input is named with the signal it should read: the plant's or the planner's
    for line, (signal, own) in zip(found, INPUTS.items()):
        producer = contract.signal(signal).producer
        assert line.startswith(f"controller.{own} has no producer while {producer}.{signal} goes unconsumed: "
                               f"--rename controller.{own}={signal}"), line
    assert found[-1] == ("to connect them all: " + " ".join(f"--rename controller.{own}={signal}"
                                                             for signal, own in INPUTS.items())
                         + "; to keep an input at its start value on purpose: --allow-unconnected controller.xm")


def test_mapping_both_ways_connects_every_signal(system):
    master = Master(replace(system, renames={"controller": mapping({**INPUTS, **OUTPUTS})}))
    fed = {str(c.target): str(c.source) for c in master.connections}
    assert fed["controller.x_meas (xm)"] == "plant.x_meas" and fed["plant.u_l"] == "controller.u_l (ul)"
    # only the planner's swing-estimate inputs, which this controller does not produce, are unfed
    assert [w.split(": ")[1].split(" = ")[0] for w in master.warnings] == ["planner.theta_x_est"]


def test_nothing_mapped_names_the_closest_output_for_each_missing_voltage(system):
    found = problems(system)
    for a in "xyl":
        assert (f"controller FMU Own.fmu lacks required output 'u_{a}' of the contract (role controller); "
                f"closest: --rename controller.u{a}=u_{a}") in found
    assert any(line.startswith("controller.xm has no producer while plant.x_meas") for line in found)


def test_an_input_allowed_unconnected_keeps_its_start_value_with_a_note(system):
    renames = mapping({**OUTPUTS, **{k: v for k, v in INPUTS.items() if k != "v_l_ref"}})
    cfg = replace(system, renames={"controller": renames})
    assert problems(cfg)[0].startswith("controller.vlr has no producer while planner.v_l_ref goes unconsumed: "
                                       "--rename controller.vlr=v_l_ref")
    master = Master(replace(cfg, allow_unconnected=("controller.vlr",)))
    assert master.warnings[1:] == ["allowed unconnected, kept at the start value: controller.vlr = 0.0 (Own.fmu)"]
    assert master.warnings[0].startswith("no producer, kept at the start value: planner.theta_x_est")


def test_an_allowed_input_must_exist_and_must_not_be_fed(system):
    cfg = replace(system, renames={"controller": mapping({**INPUTS, **OUTPUTS})})
    assert problems(replace(cfg, allow_unconnected=("controller.vlrr",))) == [
        "allowed unconnected input controller.vlrr does not exist (no such component input) "
        "(did you mean 'controller.vlr' or 'controller.lr'?)"]
    assert problems(replace(cfg, allow_unconnected=("controller.x_meas",))) == [
        "controller.x_meas is allowed unconnected but plant.x_meas feeds it"]


def test_the_core_alone_refuses_no_unfed_input(system):
    """Under an FMI importer's rules only nothing tells a misnamed input from a spare one."""
    master = Master(replace(system, rules=NO_RULES, free_inputs=(), renames={"controller": mapping(OUTPUTS)}))
    assert any(w.startswith("no producer, kept at the start value: controller.xm = ") for w in master.warnings)


def test_an_unfed_input_is_refused_only_while_a_signal_its_role_reads_goes_unconsumed(tmp_path):
    """Our controller without its swing estimates: the planner's theta_*_est inputs are contract
    names, so they keep their start values with a warning, not a refusal."""
    ours = {role: description_fmu(tmp_path, f"Our{role.capitalize()}", role) for role in contract.ROLES}
    pd = description_fmu(tmp_path, "PD", "controller", keep=PD_ROWS)
    master = Master(paper_case(fmus={**ours, "controller": pd}))
    assert master.warnings[0].startswith("no producer, kept at the start value: planner.theta_x_est")


def test_the_messages_quoted_by_the_components_page_are_the_real_ones(tmp_path):
    """docs/components.md's controller reads pos_x, pos_y and writes voltage_*: its quotes, checked."""
    ours = {role: description_fmu(tmp_path, f"Our{role.capitalize()}", role) for role in contract.ROLES}
    theirs = description_fmu(tmp_path, "their_controller", "controller", keep=PD_ROWS,
                             rename={"x_meas": "pos_x", "y_meas": "pos_y", "u_x": "voltage_x", "u_y": "voltage_y",
                                     "u_l": "voltage_l"})
    cfg = paper_case(fmus={**ours, "controller": theirs})
    page = " ".join((ROOT / "docs" / "components.md").read_text().split())
    found = problems(cfg)
    assert ("controller FMU their_controller.fmu lacks required output 'u_x' of the contract (role controller); "
            "closest: --rename controller.voltage_x=u_x") in found
    outputs = {"voltage_x": "u_x", "voltage_y": "u_y", "voltage_l": "u_l"}
    found = problems(replace(cfg, renames={"controller": outputs}))
    assert found[0] in page and found[-1] in page
    assert found[0].endswith("--rename controller.pos_x=x_meas (else y_meas)")
    allowed = Master(replace(cfg, renames={"controller": {**outputs, "pos_y": "y_meas"}},
                             allow_unconnected=("controller.pos_x",)))
    assert allowed.warnings[-1].startswith("allowed unconnected, kept at the start value: controller.pos_x = 0.0")
    assert "allowed unconnected, kept at the start value: controller.pos_x = 0.0" in page


def test_an_ssp_run_takes_allowed_inputs_too(fmus, tmp_path):
    """An SSP's connections are its author's: nothing is refused, and an allowed input is noted."""
    ssp = tmp_path / "crane.ssp"
    code, _, err = crane("export-ssp", "--out", ssp, "--fmu-dir", fmus["plant"].parent)
    assert code == 0, err
    code, _, err = crane("run", "--ssp", ssp, "--no-figures", "--stop-time", "0.5", "--out", tmp_path / "run",
                         "--allow-unconnected", "plant.f_wind_x")
    assert code == 0, err
    assert "crane: warning: allowed unconnected, kept at the start value: plant.f_wind_x = 0" in err
    code, _, err = crane("run", "--ssp", ssp, "--no-figures", "--stop-time", "0.5", "--out", tmp_path / "bad",
                         "--allow-unconnected", "plant.f_wnd_x")
    assert code == 2 and error_line(err) == ("allowed unconnected input plant.f_wnd_x does not exist (no such "
                                             "component input) (did you mean 'plant.f_wind_x' or 'plant.f_wind_y'?)")
