"""The connection rules of an FMI importer, on FMUs that differ from ours as a stranger's do.

Every FMU here is only a model description (``tests.helpers.descriptions``): the master
validates a system completely before it loads a binary, so each rule is checked with the
exact message a user sees.
"""
from dataclasses import replace

import pytest

from cranefmi import contract
from orchestration.cosim.errors import ConfigError
from orchestration.cosim.master import Master
from orchestration.cosim.rules import NO_RULES
from orchestration.cosim.system import connect, load_component
from orchestration.crane.rules import CRANE_RULES, CraneRules
from orchestration.crane.scenarios import FREE_INPUTS, paper_case
from tests.helpers.descriptions import description_fmu

#: what a PD position controller declares: measurements and references in, voltages out
PD_ROWS = ("x_meas", "y_meas", "l_meas", "x_ref", "v_x_ref", "y_ref", "v_y_ref", "l_ref", "v_l_ref",
           "u_x", "u_y", "u_l")


@pytest.fixture
def ours(tmp_path):
    """Description-only twins of our three FMUs, with every unit."""
    return {role: description_fmu(tmp_path, f"Our{role.capitalize()}", role) for role in contract.ROLES}


def problems(cfg) -> list[str]:
    with pytest.raises(ConfigError) as err:
        Master(cfg)
    return err.value.problems


def test_our_system_connects_every_contract_signal_once(ours):
    infos = [load_component(role, path) for role, path in ours.items()]
    wiring = connect(infos, FREE_INPUTS, CRANE_RULES)
    pairs = sorted((str(c.source), str(c.target)) for c in wiring.connections)
    expected = sorted((f"{s.producer}.{s.name}", f"{consumer}.{s.name}") for s in contract.SIGNALS
                      if s.producer in contract.ROLES for consumer in s.consumers)
    assert pairs == expected and len(pairs) == 21
    assert wiring.warnings == []
    assert wiring.unfed == []           # the wind inputs are the scenario's: free, not unfed


def test_a_unitless_fmu_is_accepted_with_one_compact_unit_warning_after_the_unfed_inputs(ours, tmp_path):
    pd = description_fmu(tmp_path, "PD", "controller", keep=PD_ROWS, no_units=True)
    master = Master(paper_case(fmus={**ours, "controller": pd}))
    # the inputs kept at their start values first, then every unchecked connection on one line
    assert master.warnings[0].startswith("no producer, kept at the start value: planner.theta_x_est = 0.0")
    assert master.warnings[1:] == ["units not checked on 12 connections, PD.fmu declares none: x_meas, y_meas, "
                                   "l_meas, x_ref, v_x_ref, y_ref, v_y_ref, l_ref, v_l_ref, u_x, u_y, u_l"]
    assert not any("None" in w for w in master.warnings)
    assert {str(c.target) for c in master.connections} >= {"plant.u_x", "controller.x_ref"}


def test_two_unitless_fmus_share_the_one_unit_line(ours, tmp_path):
    plant = description_fmu(tmp_path, "Bare", "plant", no_units=True)
    zv = description_fmu(tmp_path, "ZV", "planner", no_units=True)
    master = Master(paper_case(fmus={**ours, "plant": plant, "planner": zv}))
    assert master.warnings == [
        "units not checked on 21 connections, Bare.fmu and ZV.fmu declare none: theta_x_est, omega_x_est, "
        "theta_y_est, omega_y_est, x_meas, y_meas, l_meas, theta_x_meas, theta_y_meas, x_ref, v_x_ref, y_ref, "
        "v_y_ref, l_ref, v_l_ref, a_x_cmd, a_y_cmd, a_l_cmd, u_x, u_y, u_l"]


def test_missing_optional_signals_keep_their_start_values_with_a_warning(ours, tmp_path):
    pd = description_fmu(tmp_path, "PD", "controller", keep=PD_ROWS)
    master = Master(paper_case(fmus={**ours, "controller": pd}))
    assert master.warnings == [
        "no producer, kept at the start value: planner.theta_x_est = 0.0, planner.omega_x_est = 0.0, "
        "planner.theta_y_est = 0.0, planner.omega_y_est = 0.0 (OurPlanner.fmu)"]
    # the planner's a_*_cmd have no consumer: recorded, never an error or a warning
    assert not any("a_x_cmd" in w for w in master.warnings)


def test_a_missing_required_signal_names_the_role_the_fmu_and_the_signal(ours, tmp_path):
    pd = description_fmu(tmp_path, "PD", "controller", keep=set(PD_ROWS) - {"u_y"})
    assert problems(paper_case(fmus={**ours, "controller": pd})) == [
        "controller FMU PD.fmu lacks required output 'u_y' of the contract (role controller)"]
    plant = description_fmu(tmp_path, "NoUy", "plant", drop={"u_y"})
    assert problems(paper_case(fmus={**ours, "plant": plant})) == [
        "plant FMU NoUy.fmu lacks required input 'u_y' of the contract (role plant)"]


def test_the_contract_is_the_crane_rules_and_the_core_alone_knows_none(ours, tmp_path):
    pd = description_fmu(tmp_path, "PD", "controller", keep=set(PD_ROWS) - {"u_y"})
    crane = paper_case(fmus={**ours, "controller": pd})
    assert crane.rules == CraneRules() and problems(crane) == [
        "controller FMU PD.fmu lacks required output 'u_y' of the contract (role controller)"]
    # the same system under an FMI importer's rules only: no role, so nothing is required; the
    # plant's u_y, fed by nothing, keeps its start value with a warning, and so does the wind
    plain = Master(replace(crane, rules=NO_RULES, free_inputs=()))
    assert all(info.role is None for info in plain.infos)
    assert plain.warnings[-1] == ("no producer, kept at the start value: plant.u_y = 0.0, plant.f_wind_x = 0.0, "
                                  "plant.f_wind_y = 0.0 (OurPlant.fmu)")
    # under the crane's rules an unscheduled wind is the normal case: no warning
    assert Master(replace(paper_case(fmus=ours), free_inputs=())).warnings == []
    # the crane's rules give each component its role by name
    assert [info.role for info in Master(paper_case(fmus=ours)).infos] == list(contract.ROLES)


def test_declared_units_that_differ_are_refused(ours, tmp_path):
    plant = description_fmu(tmp_path, "Millivolt", "plant", units={"u_x": "mV"})
    assert problems(paper_case(fmus={**ours, "plant": plant})) == [
        "unit mismatch: controller.u_x [V] feeds plant.u_x [mV] (OurController.fmu -> Millivolt.fmu)"]


def test_a_contract_output_in_another_unit_is_refused_even_unconsumed(ours, tmp_path):
    plant = description_fmu(tmp_path, "Millimetre", "plant", units={"x": "mm"})
    assert problems(paper_case(fmus={**ours, "plant": plant})) == [
        "unit mismatch: plant.x [mm], the contract's x is [m] (Millimetre.fmu)"]


def test_two_producers_are_refused(ours, tmp_path):
    plant = description_fmu(tmp_path, "Echo", "plant", rename={"x": "x_ref"})
    assert problems(paper_case(fmus={**ours, "plant": plant})) == [
        "input controller.x_ref is fed twice: by planner.x_ref and plant.x_ref"]


def test_an_explicit_parameter_on_an_fmu_that_lacks_it_is_an_error(ours, tmp_path):
    pd = description_fmu(tmp_path, "PD", "controller", keep=PD_ROWS)
    cfg = replace(paper_case(fmus={**ours, "controller": pd}), parameters={"controller": {"feedforward": True}})
    assert problems(cfg) == ["controller (PD.fmu) has no variable 'feedforward'"]


def test_every_problem_is_listed_at_once(ours, tmp_path):
    pd = description_fmu(tmp_path, "PD", "controller", keep=set(PD_ROWS) - {"u_y"})
    plant = description_fmu(tmp_path, "Millivolt", "plant", units={"u_x": "mV"}, no_units=False)
    cfg = replace(paper_case(fmus={"planner": ours["planner"], "controller": pd, "plant": plant}),
                  parameters={"plant": {"mass": 1.0}})
    with pytest.raises(ConfigError) as err:
        Master(cfg)
    assert err.value.problems == [
        "unit mismatch: controller.u_x [V] feeds plant.u_x [mV] (PD.fmu -> Millivolt.fmu)",
        "controller FMU PD.fmu lacks required output 'u_y' of the contract (role controller)",
        "plant (Millivolt.fmu) has no variable 'mass'",
    ]
    assert str(err.value) == "3 problems: (1) " + "; (2) ".join(err.value.problems[:2]) + "; (3) " \
        + err.value.problems[2]


def test_presets_apply_only_where_declared_and_are_reported(ours, tmp_path):
    pd = description_fmu(tmp_path, "PD", "controller", keep=PD_ROWS)
    zv = description_fmu(tmp_path, "ZV", "planner", keep=[s.name for s in contract.required("planner")],
                         stop_time=30.0)
    master = Master(paper_case("slow", "II", fmus={**ours, "controller": pd, "planner": zv}))
    assert master.skipped == [
        {"preset": "controller.feedforward", "value": True, "reason": "PD.fmu has no parameter 'feedforward'"},
        {"preset": "planner.swing_control", "value": False, "reason": "ZV.fmu has no parameter 'swing_control'"},
        {"preset": "planner.trajectory", "value": 0, "reason": "ZV.fmu has no parameter 'trajectory'"},
    ]
    assert master.parameters == {}
    # the plant still starts where the planner starts: both declare what the link needs
    assert master.init_links == list(paper_case().init_links)


def test_presets_apply_to_our_fmus(ours):
    master = Master(paper_case("slow", "I", fmus=ours))
    assert master.skipped == []
    assert master.parameters == {"controller": {"feedforward": False},
                                 "planner": {"swing_control": False, "trajectory": 0}}


def test_an_init_link_to_a_plant_without_start_parameters_is_skipped(ours, tmp_path):
    plant = description_fmu(tmp_path, "Fixed", "plant", drop={"x0", "y0"})
    master = Master(paper_case(fmus={**ours, "plant": plant}))
    assert [s["preset"] for s in master.skipped] == ["plant.x0 = planner.x_ref", "plant.y0 = planner.y_ref"]
    assert master.skipped[0]["reason"] == "plant has no parameter 'x0'"
    assert master.init_links == [("planner", "l_ref", "plant", "l0")]


def test_renames_map_an_fmus_names_to_the_contract(ours, tmp_path):
    volts = description_fmu(tmp_path, "Volts", "controller",
                            rename={"u_x": "voltage_x", "u_y": "voltage_y", "u_l": "voltage_l"})
    cfg = paper_case(fmus={**ours, "controller": volts})
    # refused, and the refusal names the FMU's own variable that is closest to each signal
    assert problems(cfg) == [f"controller FMU Volts.fmu lacks required output 'u_{a}' of the contract (role "
                             f"controller); closest: --rename controller.voltage_{a}=u_{a}" for a in "xyl"]
    master = Master(replace(cfg, renames={"controller": {"voltage_x": "u_x", "voltage_y": "u_y", "voltage_l": "u_l"}}))
    feeds = {str(c.target): (c.source.name, c.source.key) for c in master.connections}
    assert feeds["plant.u_x"] == ("voltage_x", "u_x") and feeds["plant.u_l"] == ("voltage_l", "u_l")
    assert master.renames == {"controller": {"voltage_x": "u_x", "voltage_y": "u_y", "voltage_l": "u_l"}}
    assert master.warnings == []


@pytest.mark.parametrize("renames,message", [
    ({"controller": {"volts": "u_x"}}, "rename controller.volts = 'u_x': controller FMU OurController.fmu has no "
                                       "variable 'volts'"),
    ({"controller": {"u_ff_x": "u_x"}}, "rename: controller FMU OurController.fmu would have two variables named "
                                        "'u_x': u_x, u_ff_x"),
    ({"crane": {"u_x": "v"}}, "rename: no component 'crane' (components: planner, controller, plant)"),
    ({"controller": {"u_x": "not a name"}}, "rename controller.u_x: 'not a name' is not a variable name"),
])
def test_bad_renames_are_refused(ours, renames, message):
    assert message in problems(replace(paper_case(fmus=ours), renames=renames))


def test_stop_rules(ours, tmp_path):
    master = Master(paper_case(fmus=ours))
    assert (master.stop_when, master.stop_time) == (("planner", "finished"), None)
    zv = description_fmu(tmp_path, "ZV", "planner", drop={"finished"}, stop_time=32.5)
    master = Master(paper_case(fmus={**ours, "planner": zv}))
    assert (master.stop_when, master.stop_time) == (None, 32.5)
    assert master.stop_rule == "the DefaultExperiment stopTime 32.5 s of planner FMU ZV.fmu"
    assert Master(replace(paper_case(fmus={**ours, "planner": zv}), stop_time=3.0)).stop_time == 3.0
    bare = description_fmu(tmp_path, "Bare", "planner", drop={"finished"})
    assert problems(paper_case(fmus={**ours, "planner": bare})) == [
        "planner FMU Bare.fmu has no Boolean output 'finished' and no DefaultExperiment stopTime: give the stop "
        "time (--stop-time SECONDS, or stop_time in a scenario file)"]


@pytest.mark.parametrize("stop_time,message", [
    (float("inf"), "stop_time = inf must be a finite number of seconds in (0, 1e+06] s"),
    (float("nan"), "stop_time = nan must be a finite number of seconds in (0, 1e+06] s"),
    (0.0, "stop_time = 0 s is outside its valid range [0.01, 1e+06] s (at least one and at most 1e+08 steps "
          "of 0.01 s)"),
    (2e6, "stop_time = 2e+06 s is outside its valid range [0.01, 1e+06] s (at least one and at most 1e+08 "
          "steps of 0.01 s)"),
    ("10", "stop_time = '10' must be a finite number of seconds in (0, 1e+06] s"),
])
def test_absurd_stop_times_are_refused_by_name(ours, stop_time, message):
    assert problems(replace(paper_case(fmus=ours), stop_time=stop_time)) == [message]
