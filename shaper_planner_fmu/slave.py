"""CraneShaperPlanner: the FMI 2.0 co-simulation slave around :class:`shaper_planner_fmu.model.ShaperPlanner`.

``doStep(t_k, T_s)`` sets the outputs to sample k (held over the step) and advances the planner
to sample k + 1; any other h > 0 runs the samples whose grid points fall in (t, t + h] and
outputs the last (sample and hold); after initialization the outputs already hold sample 0.  The FMU has no
inputs: a shaped reference is open loop.
"""
from typing import Any

from pythonfmu.default_experiment import DefaultExperiment

import planner_fmu.slave  # noqa: F401  (see below)
from cranefmi.slave import TableSlave

from .model import ShaperParameters, ShaperPlanner, make_shaped_plan
from .variables import PLAN_OUTPUTS, STEP_OUTPUTS, VARIABLES

# ``planner_fmu`` ships in this FMU and in CranePlanner.fmu, and a host process holds one copy of it:
# the first FMU that imports it.  Its folder is that FMU's unpacked resources, which a host may
# remove when it frees the instance; a module of the package imported only later (CranePlanner's
# ``planner_fmu.slave``) would then be looked for in a folder that is gone.  So this FMU imports the
# whole package (``planner_fmu.slave`` imports the rest) while its own copy exists.
_DEFAULT_PLAN = make_shaped_plan(ShaperParameters.paper())


class CraneShaperPlanner(TableSlave):
    """The paper's LSPB moves and hoist profile, the trolley references shaped by ZV, ZVD or EI."""

    VARIABLES = VARIABLES
    MODEL_NAME = "CraneShaperPlanner"
    DESCRIPTION = ("Input-shaping motion planner for the 3D overhead crane of Khatamianfar & Savkin "
                   "(Sensors 2019): the LSPB trolley moves of Table 2 convolved with a ZV, ZVD or EI "
                   "(V_tol = 5 %) shaper for the undamped pendulum, designed at a fixed rope length or "
                   "scheduled on the reference rope length; the paper's hoist profile, repetitions and "
                   "dwell; references consistent with the reference model (24)-(25) at T_s = 0.01 s")
    OUTPUT_VARIABILITY = "discrete"
    default_experiment = DefaultExperiment(
        start_time=0.0, stop_time=_DEFAULT_PLAN.n_total * _DEFAULT_PLAN.T_s, step_size=_DEFAULT_PLAN.T_s)

    def __init__(self, **kwargs):
        # cheap and side-effect free: the builder instantiates the class once to write the XML
        super().__init__(**kwargs)
        self.core: Any = None                # the core, made at exitInitializationMode
        self._step_slice = self.block(STEP_OUTPUTS)
        self._plan_slice = self.block(PLAN_OUTPUTS)

    def initialize(self, params: dict[str, Any]) -> None:
        # ShaperError (and the paper planner's PlannerError) are ModelErrors: TableSlave logs the refusal
        core = ShaperPlanner(ShaperParameters.from_mapping(params), t0=self._start_time)
        core.clock.notify = self.note
        self.store_outputs(self._plan_slice, core.shaped.outputs())
        self.store_outputs(self._step_slice, core.initial_outputs())
        self.core = core

    def step(self, t: float, h: float) -> None:
        self.store_outputs(self._step_slice, self.core.step_at(t, h))
