"""sofirpy: the loop in ``sofirpy.simulate`` (its fmpy backend), which couples Jacobi.

sofirpy steps every FMU, then sets every input from the outputs the step left: Jacobi, with
``doStep(k * h, h)`` (its clock is ``numpy.arange``).  It logs a row after initialization
and one per step.

sofirpy's limitation, worked around here
    It never passes the outputs of initialization on: the first step runs on the inputs'
    declared start values, which FMI leaves to the model, not to the producers' outputs.
    (Our controller's commanded accelerations start at 0 while the planner starts with
    0.075, 0.075, -0.1 m/s2.)  So every connected input is given, as a start value, the
    value its producer outputs after initialization: what a master that passes the
    outputs of initialization on hands the first step.
"""
from __future__ import annotations

import logging
import time
from importlib.metadata import version

import numpy as np

from tests.helpers.hosts.loop import STEP, STOP, HostRun, Loop, initial_outputs

COUPLING = "jacobi"


def run(loop: Loop, ours) -> HostRun:
    """Run the loop in sofirpy; ``ours`` (our run with :data:`COUPLING`) gives the outputs of initialization."""
    from sofirpy import simulate  # an optional host: imported when it runs

    connections = {target: [{"parameter_name": link.input, "connect_to_system": link.source,
                             "connect_to_external_parameter": link.output} for link in loop.inputs_of(target)]
                   for target in {link.target for link in loop.links}}
    logged = {role: loop.outputs(role) for role in loop.fmus}
    # sofirpy logs at INFO through the root logger and draws a progress bar (TQDM_DISABLE=1 hides it): keep the log quiet
    root = logging.getLogger()
    level = root.level
    root.setLevel(logging.WARNING)
    try:
        started = time.perf_counter()
        frame = simulate(stop_time=STOP, step_size=STEP, fmu_paths={r: str(p) for r, p in loop.fmus.items()},
                         connections_config=connections, start_values=initial_outputs(loop, ours),
                         parameters_to_log=logged, logging_step_size=STEP)
        wall = time.perf_counter() - started
    finally:
        root.setLevel(level)
    values = {column: frame[column].to_numpy(dtype=float) for column in frame.columns if column != "time"}
    times = frame["time"].to_numpy(dtype=float)
    return HostRun("sofirpy", version("sofirpy"), COUPLING, values, wall,
                   steps=[(float(t), STEP) for t in np.asarray(times[:-1])])
