"""CraneController: the FMI 2.0 co-simulation slave around :class:`controller_fmu.model.ControllerModel`."""
from typing import Optional

from cranefmi.slave import TableSlave

from .design import ControllerParameters
from .model import ControllerModel
from .variables import INPUTS, OUTPUTS, VARIABLES


class CraneController(TableSlave):
    """Discrete-time crane controller (Khatamianfar & Savkin 2019, eqs. 16-30) at T_s.

    ``doStep(t, h)``, any h > 0, samples the inputs at t and runs, with them held, the samples
    whose grid points fall in (t, t + h]; the outputs are the last sample's (u held, the
    estimates the observers' predictions for the next sample), or held if there is none.
    """

    VARIABLES = VARIABLES
    MODEL_NAME = "CraneController"
    DESCRIPTION = ("Discrete-time controller of the 3D overhead crane of Khatamianfar & Savkin "
                   "(Sensors 2019): per axis a ZOH drive model, state observer and state feedback "
                   "with computed-torque feedforward of the load disturbance, +-24 V clip, and a "
                   "high-gain swing angle observer; T_s = 0.01 s")
    OUTPUT_VARIABILITY = "discrete"

    def __init__(self, **kwargs):
        # cheap and side-effect free: the builder instantiates the class once to write the XML
        super().__init__(**kwargs)
        self.model: Optional[ControllerModel] = None
        self._step = None       # the model's step, once there is a model
        self._in = self.block(INPUTS)
        self._out = self.block(OUTPUTS)

    def initialize(self, params: dict) -> None:
        # a ControllerError is a ModelError: TableSlave logs its message as the refusal
        self.model = ControllerModel(ControllerParameters.from_mapping(params), t0=self._start_time)
        self.model.clock.notify = self.note
        # inputs set in initialization mode are available here: show the estimates the
        # observers start from (u stays 0 until the first sample, which starts them again
        # from the inputs it reads; an input not valid yet is shown as its start value)
        self.model.prime(self.initialization_inputs(self._in))
        self.store_outputs(self._out, self.model.outputs())
        self._step = self.model.step_at
        # the model's step is this slave's step (see step): doStep may call it directly
        self.use_kernel(self._step, self._in, self._out)

    def step(self, t: float, h: float) -> None:
        # (called once initialize has made the model, and only with valid inputs: TableSlave
        # checks them at fmi2SetReal and refuses a doStep while one is not) the core refuses a
        # sample that leaves any output non-finite, its own check every sample: what it returns
        # is stored as it is
        step = self._step       # (a function held by the instance: called as such, not as a method)
        self.values[self._out] = step(t, h, self.values[self._in], True)  # type: ignore[misc]
