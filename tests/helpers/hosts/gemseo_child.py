"""Run the closed loop in gemseo-fmu's ``TimeSteppingSystem``; runs in gemseo-fmu's own environment.

gemseo-fmu needs other versions of numpy, scipy, matplotlib and FMPy than the project pins,
so :mod:`tests.helpers.hosts.gemseo_host` runs this file with the Python of a virtual
environment of its own.  It imports nothing of the project.

    python gemseo_child.py SPEC.json OUT.npz

SPEC holds ``fmus`` ({role: path}), ``inputs`` ({role: [connected input]}), ``outputs``
({role: [Real output]}), ``starts`` ({input: the value its producer outputs after
initialization}), ``step`` and ``stop`` [s].  OUT gets one array per output (one value per
step), ``wall`` [s], ``version`` and ``steps`` (the plant's doStep calls, (t, h) each).
"""
import json
import logging
import sys
import time
from importlib.metadata import version

import numpy as np


def main(spec_path: str, out_path: str) -> None:
    # after the arguments are read: gemseo takes seconds to import
    from gemseo_fmu.disciplines.do_step_fmu_discipline import DoStepFMUDiscipline
    from gemseo_fmu.disciplines.time_stepping_system import TimeSteppingSystem

    # one warning per step: its Jacobi MDA is given no iteration, which is the point here
    logging.getLogger("gemseo").setLevel(logging.ERROR)
    from fmpy.fmi2 import FMU2Slave

    # every doStep the plant is handed, as (t, h), for the parent's check of the grid
    steps: list = []
    do_step = FMU2Slave.doStep

    def recorded(self, currentCommunicationPoint, communicationStepSize, *args, **kwargs):
        if self.modelIdentifier == "CranePlant":
            steps.append((currentCommunicationPoint, communicationStepSize))
        return do_step(self, currentCommunicationPoint, communicationStepSize, *args, **kwargs)

    FMU2Slave.doStep = recorded
    spec = json.loads(open(spec_path).read())
    started = time.perf_counter()
    # gemseo-fmu reads every start value with float() and every variable as a Real: only the
    # connected (Real) inputs and the Real outputs are declared to it, never the parameters
    disciplines = [DoStepFMUDiscipline(spec["fmus"][role], input_names=spec["inputs"][role],
                                       output_names=spec["outputs"][role], name=role, time_step=spec["step"],
                                       final_time=spec["stop"], add_time_to_output_grammar=False)
                   for role in spec["fmus"]]
    system = TimeSteppingSystem(disciplines, spec["stop"], spec["step"], mda_name="MDAJacobi")
    # its first step runs on the inputs' declared start values: given the producers' outputs
    # after initialization instead
    data = system.execute({name: np.array([value]) for name, value in spec["starts"].items()})
    wall = time.perf_counter() - started
    arrays = {name: np.asarray(data[name], dtype=float)
              for role in spec["outputs"] for name in spec["outputs"][role]}
    np.savez(out_path, wall=wall, version=version("gemseo-fmu"), steps=np.array(steps, dtype=float), **arrays)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
