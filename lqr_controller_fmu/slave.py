"""CraneLqrController: the FMI 2.0 co-simulation slave around :class:`lqr_controller_fmu.model.LqrController`."""
from typing import Any

from cranefmi.slave import TableSlave

from .model import LqrController, LqrParameters
from .variables import INPUTS, OUTPUTS, VARIABLES


class CraneLqrController(TableSlave):
    """Gain-scheduled discrete LQR anti-sway control of the trolley, the paper's hoist loop, at T_s.

    ``doStep(t, h)``, any h > 0, samples the inputs at t and runs, with them held, the samples
    whose grid points fall in (t, t + h]; the outputs are the last sample's (u held, the
    estimates the observers' predictions for the next sample), or held if there is none.
    """

    VARIABLES = VARIABLES
    MODEL_NAME = "CraneLqrController"
    DESCRIPTION = ("Discrete LQR anti-sway controller for the 3D overhead crane of Khatamianfar & Savkin "
                   "(Sensors 2019): per trolley axis an LQR on the linearized drive and pendulum (state: "
                   "position and velocity error, swing angle and rate; input: the drive voltage), designed "
                   "from the Riccati equation at T_s = 0.01 s on a grid of rope lengths and interpolated on "
                   "the measured one, with a drive observer and a swing tracker on the encoder angle; the "
                   "paper's hoist loop; +-24 V clip")
    OUTPUT_VARIABILITY = "discrete"

    def __init__(self, **kwargs):
        # cheap and side-effect free: the builder instantiates the class once to write the XML
        super().__init__(**kwargs)
        self.model: Any = None                # the core, made at exitInitializationMode
        self._in = self.block(INPUTS)
        self._out = self.block(OUTPUTS)

    def initialize(self, params: dict[str, Any]) -> None:
        # LqrError is a ModelError: TableSlave logs its message as the refusal
        self.model = LqrController(LqrParameters.from_mapping(params), t0=self._start_time)
        self.model.clock.notify = self.note
        # the estimates the observers start from (the first sample starts them again)
        self.model.start(self.initialization_inputs(self._in))
        self.store_outputs(self._out, self.model.outputs())

    def step(self, t: float, h: float) -> None:
        self.model.step_at(t, h, self.values[self._in])
        self.store_outputs(self._out, self.model.outputs())
