"""The rig's fields, shared by the plant's and the controllers' parameter dataclasses."""
from dataclasses import fields

import pytest

from controller_fmu.variables import VARIABLES as CONTROLLER
from crane_plant_fmu.variables import VARIABLES as PLANT
from cranefmi.rig import AXES, RigParameters, drive_parameters
from lqr_controller_fmu.variables import VARIABLES as LQR


def test_the_fields_are_the_rows_of_table_1_then_mass_gravity_and_limit():
    rows = [v.name for axis in AXES for v in drive_parameters(axis)]
    assert [f.name for f in fields(RigParameters)] == rows + ["m", "g", "u_max"]


@pytest.mark.parametrize("table", [PLANT, CONTROLLER, LQR], ids=["plant", "controller", "lqr_controller"])
def test_every_fmu_that_builds_on_it_declares_each_field_as_a_parameter(table):
    parameters = {v.name for v in table if v.causality == "parameter"}
    assert {f.name for f in fields(RigParameters)} <= parameters
