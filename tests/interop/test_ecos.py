"""ecos (``ecospy``) runs the SSP that ``crane export-ssp`` writes: fast Scenario III, all three FMUs.

ecos steps every FMU on the previous step's outputs (Jacobi), like libcosim, so its results
are compared with our master's ``coupling="jacobi"`` run, every output at every step.

As in libcosim (see ``test_libcosim.py``), ecos passes outputs on in initialization mode, so
at step 0 every FMU reads the others' outputs after initialization and no row shift is
needed; only the controller's row-0 position estimates differ, which it primes from the
inputs it was given in initialization mode (ecos: the plant's outputs there, the default
rig's ``x0``; our master: none, the inputs' start values).

ecos hands every FMU exactly ``h = 0.01`` (it accumulates its clock in double precision,
t += h, which no FMU's results depend on), so every later row agrees bit for bit: the
1e-14 residual of libcosim is its step-size rounding.

ecos's shared library needs the system package ``libtbb12``; ``make test`` installs it when
``ldconfig`` does not list ``libtbb.so.12``.  Without it (or without ecospy) these tests skip.
"""
import zipfile
from xml.etree import ElementTree as ET

import numpy as np
import pytest

from orchestration.master import Master
from orchestration.scenarios import paper_case
from orchestration.ssp import SSD, export_ssp
from tests.interop.test_libcosim import TOLERANCE, initialization_outputs

try:
    from ecospy.EcosSimulation import EcosSimulation
    from ecospy.lib import EcosLib
except ImportError as err:  # pragma: no cover - ecospy is a dependency of the project
    pytest.skip(f"ecospy is not installed ({err})", allow_module_level=True)
except OSError as err:  # pragma: no cover - libecosc.so links libtbb.so.12
    pytest.skip(f"ecospy's library cannot be loaded ({err}); it needs the system package libtbb12 "
                "(apt-get install libtbb12; make test installs it)", allow_module_level=True)


def run_ecos(ssp, columns, types, steps):
    """Outputs of ``columns`` after initialization and after each of ``steps`` ecos steps.

    Parameters
    ----------
    ssp : Path
        The archive.
    columns : list of str
        "component.variable" names; ecos addresses them as "component::variable".
    types : dict
        Column -> "Real", "Integer" or "Boolean".
    steps : int
        Number of steps of 0.01 s (``step(n)``: ``step_until`` may stop one step short,
        because ecos's clock accumulates rounding).

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        The times ecos reports and the rows, discrete values as floats.
    """
    EcosLib.set_log_level("warn")
    sim = EcosSimulation(ssp_path=str(ssp), step_size=0.01)
    try:
        assert sim.init(), EcosLib.get_last_error()
        getters = {"Real": sim.get_real, "Integer": sim.get_integer, "Boolean": sim.get_bool}
        reads = [(c.replace(".", "::", 1), getters[types[c]]) for c in columns]
        times = [sim.get_time()]
        rows = [[float(get(name)) for name, get in reads]]
        for _ in range(steps):
            times.append(sim.step(1))
            rows.append([float(get(name)) for name, get in reads])
        sim.terminate()
    finally:
        sim.free()
    return np.array(times), np.array(rows)


@pytest.fixture(scope="module")
def runs(fmus, tmp_path_factory):
    from fmpy import read_model_description

    cfg = paper_case("fast", "III", fmus=fmus, coupling="jacobi")
    ours = Master(cfg).run()
    ssp = export_ssp(cfg, tmp_path_factory.mktemp("ecos") / "crane.ssp")
    with zipfile.ZipFile(ssp) as z:
        stop = float(ET.fromstring(z.read("SystemStructure.ssd")).find(f"{{{SSD}}}DefaultExperiment").get("stopTime"))
    types = {f"{comp}.{v.name}": v.type for comp, path in cfg.components.items()
             for v in read_model_description(str(path)).modelVariables if v.causality == "output"}
    times, rows = run_ecos(ssp, ours.columns, types, int(round(stop / 0.01)))
    return ours, times, rows


def test_ecos_runs_the_whole_plan(runs):
    ours, times, rows = runs
    assert rows.shape == ours.data.shape
    # its clock drifts by accumulated rounding only
    assert np.max(np.abs(times - ours.time)) < 1e-9
    assert rows[-1, ours.columns.index("planner.finished")] == 1.0


def test_every_output_every_step_as_our_jacobi_master(runs, fmus):
    ours, _, rows = runs
    special = initialization_outputs(fmus)
    worst = 0.0
    for j, column in enumerate(ours.columns):
        first = 1 if column in special else 0
        diff = float(np.max(np.abs(rows[first:, j] - ours.data[first:, j])))
        assert diff <= TOLERANCE, f"{column}: ecos differs from our Jacobi master by {diff:.3g}"
        worst = max(worst, diff)
    assert worst == 0.0      # exact h: no rounding residual, unlike libcosim
    for column, (mine, theirs) in special.items():
        j = ours.columns.index(column)
        assert ours.data[0, j] == mine and rows[0, j] == theirs
