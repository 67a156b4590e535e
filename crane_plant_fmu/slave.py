"""CranePlant: the FMI 2.0 co-simulation slave around :class:`crane_plant_fmu.model.PlantModel`."""
from cranefmi.slave import TableSlave

from .model import PlantModel, PlantParameters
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
        #: the core, from exitInitializationMode on
        self.model: PlantModel | None = None
        self._in = self.block(INPUTS)
        self._out = self.block(OUTPUTS)
        # hosts such as libcosim read and pass on outputs in initialization mode: hold the default rig's
        # valid state there, not zeros (a controller cannot step with l_meas = 0); exit_initialization_mode
        # overwrites it
        self.values[self._out] = PlantModel(PlantParameters.from_mapping(self.parameters())).outputs()

    def initialize(self, params: dict) -> None:
        # a PlantError is a ModelError: TableSlave logs its message as the refusal
        self.model = model = PlantModel(PlantParameters.from_mapping(params))
        model.set_time(getattr(self, "_start_time", 0.0))
        self.store_outputs(self._out, model.outputs())

    def step(self, t: float, h: float) -> None:
        model = self.model
        assert model is not None            # TableSlave.do_step steps only an initialized instance
        model.set_inputs(*self.values[self._in])
        model.step(h, t)
        self.store_outputs(self._out, model.outputs())
