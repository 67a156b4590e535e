"""syssimx: the loop as three ``FMUComponent`` of a syssimx ``System``, Jacobi algorithm.

syssimx orders the components by their direct feedthrough; our outputs declare none, so
all three form one generation and both its algorithms set every input before any step:
Jacobi.  It records each component's outputs after initialization and after each step.
Its clock adds 0.01 s 5400 times, so it hands our FMUs communication points off the grid
by up to about 2e-12 s, and ends with a step of the remainder (2.2e-12 s), whose row is left
out (the discrete FMUs hold their outputs through it).

syssimx's limitations, worked around here
    * In initialization mode it sets every input to its port's value, which is 0 (a port
      starts at 0, and the outputs of components not yet initialized are 0), not the
      input's declared start value: our controller is given a rope length of 0.  That
      push is left out, so each input keeps its declared start value until the first
      step's exchange, as FMI says it has until a master sets it.
    * After initialization it calls ``doStep(t0, 0)``, which FMI 2.0 does not allow
      (the step size must be > 0; our FMUs refuse it): that call is left out, so the
      outputs it reads are those of initialization.
"""
from __future__ import annotations

import time
from importlib.metadata import version

import numpy as np

from orchestration.crane.scenarios import ROLES
from tests.helpers.hosts.loop import ROWS, STEP, STOP, HostRun, Loop

COUPLING = "jacobi"


def _component():
    from syssimx.components.fmu import FMUComponent  # an optional host: imported when it runs

    class Component(FMUComponent):
        def __init__(self, name: str, path: str):
            super().__init__(name, path)
            self.steps: list[tuple[float, float]] = []

        def _apply_input_starts(self) -> None:
            pass

        def _do_step_internal(self, t: float, dt: float) -> None:
            if dt == 0:
                return
            self.steps.append((float(t), float(dt)))
            super()._do_step_internal(t, dt)

    return Component


def run(loop: Loop, ours=None) -> HostRun:
    """Run the loop in syssimx (``ours`` is not needed)."""
    # an optional host: imported when it runs
    from syssimx import Connection, System
    from syssimx.system.algorithms import JacobiAlgorithm

    component = _component()
    system = System(name="crane")
    parts = {role: component(role, str(loop.fmus[role])) for role in ROLES}
    for part in parts.values():
        system.add_component(part)
    for link in loop.links:
        system.add_connection(Connection(src_comp=link.source, src_port=link.output,
                                         dst_comp=link.target, dst_port=link.input))
    system.set_algorithm(JacobiAlgorithm())
    started = time.perf_counter()
    system.initialize(t0=0.0)
    result = system.run(t0=0.0, tf=STOP, dt=STEP)
    wall = time.perf_counter() - started
    values = {}
    for role in ROLES:
        _, history = result[role]
        for name, series in history.items():
            values[f"{role}.{name}"] = np.array([float(getattr(v, "magnitude", v)) for v in series[:ROWS]])
    return HostRun("syssimx", version("syssimx"), COUPLING, values, wall, steps=parts["plant"].steps)
