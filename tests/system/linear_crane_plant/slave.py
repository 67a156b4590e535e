"""LinearCranePlant: the FMI 2.0 co-simulation slave around :class:`.model.LinearCrane`."""
from cranefmi.slave import ModelError, TableSlave

from .model import LinearCrane, LinearCraneError
from .variables import INPUTS, OUTPUTS, VARIABLES


class LinearCranePlant(TableSlave):
    """Linearized 3D crane (small angles, no friction, decoupled axes), exact ZOH steps."""

    VARIABLES = VARIABLES
    MODEL_NAME = "LinearCranePlant"
    DESCRIPTION = ("Linearized 3D overhead crane (test double of the plant role): small-angle swing about "
                   "the initial rope length, friction-free PM DC drives with +-u_max limit, decoupled "
                   "axes, exact zero-order-hold state update; measurements are unquantized")
    OUTPUT_VARIABILITY = "continuous"

    def __init__(self, **kwargs):
        # cheap and side-effect free: the builder instantiates the class once to write the XML
        super().__init__(**kwargs)
        self.model = None
        self._in = self.block(INPUTS)
        self._out = self.block(OUTPUTS)

    def initialize(self, params):
        try:
            self.model = LinearCrane(params)
        except LinearCraneError as err:
            raise ModelError(str(err)) from None
        self.values[self._out] = self.model.outputs()

    def step(self, t, h):
        model = self.model
        model.set_inputs(*self.values[self._in])
        try:
            model.step(h, t)
        except LinearCraneError as err:
            raise ModelError(str(err)) from None
        self.values[self._out] = model.outputs()
