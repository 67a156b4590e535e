"""CranePlant: the FMI 2.0 co-simulation slave around :class:`crane_plant_fmu.model.PlantModel`."""
from cranefmi.slave import ModelError, TableSlave

from .model import PlantError, PlantModel, PlantParameters
from .variables import INPUTS, OUTPUTS, VARIABLES


class CranePlant(TableSlave):
    """Nonlinear 3D overhead crane (Khatamianfar & Savkin 2019, eqs. 1-15) with stiction and encoders."""

    VARIABLES = VARIABLES
    MODEL_NAME = "CranePlant"
    DESCRIPTION = ("Nonlinear 3D overhead crane of Khatamianfar & Savkin (Sensors 2019): trolley X/Y, "
                   "hoist and two swing angles, PM DC drives with +-24 V limit, Coulomb friction with "
                   "stiction, 4096-ppr encoders, wind force on the load")
    OUTPUT_VARIABILITY = "continuous"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.model = None
        self._in = self.block(INPUTS)
        self._out = self.block(OUTPUTS)
        # hosts such as libcosim read and pass on outputs in initialization mode: hold the default rig's
        # valid state there, not zeros (a controller cannot step with l_meas = 0); exit_initialization_mode
        # overwrites it
        self.values[self._out] = PlantModel(PlantParameters.from_mapping(self.parameters())).outputs()

    def initialize(self, params):
        try:
            self.model = PlantModel(PlantParameters.from_mapping(params))
        except PlantError as err:
            raise ModelError(str(err)) from None
        self.model.set_time(getattr(self, "_start_time", 0.0))
        self._write_outputs()

    def _write_outputs(self):
        self.store_outputs(self._out, self.model.outputs())

    def step(self, t, h):
        values = self.values
        model = self.model
        model.set_inputs(*values[self._in])
        try:
            model.step(h, t)
        except PlantError as err:
            raise ModelError(str(err)) from None
        self._write_outputs()
