"""CranePlanner: the FMI 2.0 co-simulation slave around :class:`planner_fmu.model.Planner`.

``doStep(t_k, T_s)`` samples the swing estimates at t_k, sets the outputs to sample k (held
over the step) and advances the planner to sample k + 1; any other h > 0 runs the samples
whose grid points fall in (t, t + h] and outputs the last (sample and hold); after
initialization the outputs already hold sample 0.  See the module docstring of ``planner_fmu.model`` for the
full timing convention.
"""
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.enums import Fmi2Status

from cranefmi.slave import TableSlave

from .model import Planner, PlannerParameters, make_plan
from .variables import INPUTS, PLAN_OUTPUTS, STEP_OUTPUTS, VARIABLES

_DEFAULT_PLAN = make_plan(PlannerParameters.paper())


class CranePlanner(TableSlave):
    """Reference generator, load swing control and real-time motion planning (paper sections 4.1, 5)."""

    VARIABLES = VARIABLES
    MODEL_NAME = "CranePlanner"
    DESCRIPTION = ("Motion planner of the 3D overhead crane of Khatamianfar & Savkin (Sensors 2019): "
                   "LSPB trolley references with a triangular hoist profile (Table 2, slow or fast), "
                   "repeated forward/return experiment, load swing control K_theta*H_theta^-1*theta_dot "
                   "in the accelerating and constant zones, real-time re-planning of the decelerating "
                   "zone within v_max and a_max (Fig. 6); reference model (24)-(25) at T_s = 0.01 s")
    OUTPUT_VARIABILITY = "discrete"
    # the paper's experiment, start to end, at the sampling time (pythonfmu reads the class attribute)
    default_experiment = DefaultExperiment(
        start_time=0.0, stop_time=_DEFAULT_PLAN.n_total * _DEFAULT_PLAN.T_s, step_size=_DEFAULT_PLAN.T_s)

    def __init__(self, **kwargs):
        # cheap and side-effect free: the builder instantiates the class once to write the XML
        super().__init__(**kwargs)
        self.core = None
        self._start_time = 0.0
        vr = self.vr
        self._in_block = self.block(INPUTS)
        # both output groups are contiguous in the table: write them as slices
        self._step_slice = slice(vr[STEP_OUTPUTS[0]], vr[STEP_OUTPUTS[-1]] + 1)
        self._plan_slice = slice(vr[PLAN_OUTPUTS[0]], vr[PLAN_OUTPUTS[-1]] + 1)

    def initialize(self, params: dict) -> None:
        # PlannerError and ReplanError are ModelErrors: TableSlave logs their message as the refusal
        core = Planner(PlannerParameters.from_mapping(params), t0=self._start_time)
        core.clock.notify = self.note
        for message in core.warnings:
            self.log(message, Fmi2Status.warning)
        self.store_outputs(self._plan_slice, core.plan.outputs())
        # sample 0 from the estimates set so far (one not valid yet is taken at its start value);
        # the first doStep computes sample 0 again from the estimates it reads
        self.store_outputs(self._step_slice, core.initial_outputs(*self.initialization_inputs(self._in_block)))
        self.core = core

    def step(self, t: float, h: float) -> None:
        # (called only once initialize has made the core)
        self.store_outputs(self._step_slice,
                           self.core.step_at(t, h, self.values[self._in_block]))  # type: ignore[union-attr]
