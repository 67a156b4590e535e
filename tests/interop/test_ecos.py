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

The ``ecos`` command-line tool
    The same SSP runs in the ``ecos`` executable that the wheel ships (without its executable
    bit, so the test runs a copy), a process with no Python, in an environment with nothing
    of Python in it: no LD_PRELOAD, no PYTHONPATH or PYTHONHOME, PATH only ``/usr/bin:/bin``.
    The FMUs start the building Python by themselves (``resources/python_runtime.txt``, read
    by the status shim).  Same library, same exact 0.01 steps: its values are ours bit for
    bit, but its CSV prints every Real with ``std::to_string``, i.e. ``%f``, six decimals.
    So every printed value must be exactly ours printed the same way (both round correctly,
    ties to even); numerically that is agreement within 5e-7, half a unit of the sixth
    decimal, and 5.0e-7 is what it measures.  Row 0 agrees too, the controller's position
    estimates included (its inputs start at the plant's initial outputs), as in-process.
"""
import csv
import os
import shutil
import subprocess
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np
import pytest

from orchestration.cosim.master import Master
from orchestration.crane.scenarios import paper_case
from orchestration.interop.ssp import SSD, export_ssp
from tests.helpers.interop import TOLERANCE, initialization_outputs

try:
    from ecospy.EcosSimulation import EcosSimulation
    from ecospy.lib import EcosLib
except ImportError as err:  # pragma: no cover - ecospy is a dependency of the project
    pytest.skip(f"ecospy is not installed ({err})", allow_module_level=True)
except OSError as err:  # pragma: no cover - libecosc.so links libtbb.so.12
    pytest.skip(f"ecospy's library cannot be loaded ({err}); it needs the system package libtbb12 "
                "(apt-get install libtbb12; make test installs it)", allow_module_level=True)


pytestmark = pytest.mark.interop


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
def exported(fmus, tmp_path_factory):
    """(our Jacobi run, the exported SSP, its stop time, {column: FMI type} of every output)."""
    from fmpy import read_model_description

    cfg = paper_case("fast", "III", fmus=fmus, coupling="jacobi")
    ours = Master(cfg).run()
    ssp = export_ssp(cfg, tmp_path_factory.mktemp("ecos") / "crane.ssp")
    with zipfile.ZipFile(ssp) as z:
        stop = float(ET.fromstring(z.read("SystemStructure.ssd")).find(f"{{{SSD}}}DefaultExperiment").get("stopTime"))
    types = {f"{comp}.{v.name}": v.type for comp, path in cfg.components.items()
             for v in read_model_description(str(path)).modelVariables if v.causality == "output"}
    return ours, ssp, stop, types


@pytest.fixture(scope="module")
def runs(exported, tmp_path_factory):
    ours, ssp, stop, types = exported
    # ecos unpacks the SSP under TMPDIR and leaves it there: keep it in pytest's folders
    with pytest.MonkeyPatch.context() as env:
        env.setenv("TMPDIR", str(tmp_path_factory.mktemp("ecos-tmp")))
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


# --- the ecos command-line tool, a host without Python -------------------------------------

#: the environment of the ecos process: nothing that would give it a Python
BARE_ENV = {"PATH": "/usr/bin:/bin", "HOME": os.environ.get("HOME", "/"), "LC_ALL": "C"}


@pytest.fixture(scope="module")
def ecos_cli(tmp_path_factory):
    """Path of a runnable copy of the wheel's ``ecos`` executable (the wheel drops its x bit)."""
    import ecospy

    shipped = Path(ecospy.__file__).parent / "binaries" / "ecos"
    if not shipped.is_file():
        pytest.skip(f"the ecospy wheel has no ecos executable for this platform ({shipped})")
    exe = tmp_path_factory.mktemp("ecos-cli") / "ecos"
    shutil.copyfile(shipped, exe)
    exe.chmod(0o755)
    probe = subprocess.run([str(exe), "--version"], capture_output=True, text=True, env=BARE_ENV)
    if probe.returncode != 0:
        pytest.skip(f"the ecos executable does not run here (exit code {probe.returncode}: "
                    f"{(probe.stderr or probe.stdout).strip()}); it needs libtbb.so.12 (apt-get install libtbb12)")
    return exe


def run_ecos_cli(exe, ssp, stop, workdir, log_level="warn"):
    """Run ``ecos simulate`` on ``ssp`` in ``workdir`` with :data:`BARE_ENV`.

    Returns (completed process, CSV path): ecos writes ``<ssp stem>.csv`` into its working
    directory, one row after initialization and one after every step.  It unpacks the SSP
    under TMPDIR and leaves it there, so TMPDIR is a folder of ``workdir``.
    """
    scratch = workdir / "tmp"
    scratch.mkdir(parents=True, exist_ok=True)
    done = subprocess.run([str(exe), "simulate", "--path", str(ssp), "--stepSize", "0.01",
                           "--stopTime", repr(stop), "--logLevel", log_level],
                          cwd=workdir, env={**BARE_ENV, "TMPDIR": str(scratch)},
                          capture_output=True, text=True, timeout=600)
    return done, workdir / f"{Path(ssp).stem}.csv"


def read_ecos_csv(path):
    """(header, rows) with ecos's "component::variable[TYPE]" header as "component.variable"."""
    with open(path, newline="") as f:
        table = list(csv.reader(f, skipinitialspace=True))
    header = [h.rsplit("[", 1)[0].replace("::", ".", 1) for h in table[0]]
    return header, table[1:]


def printed(value, kind):
    """``value`` as ecos's CSV prints a variable of FMI type ``kind`` (std::to_string, or 0/1)."""
    return f"{value:f}" if kind == "Real" else str(int(value))


@pytest.fixture(scope="module")
def cli_run(exported, ecos_cli, tmp_path_factory):
    ours, ssp, stop, types = exported
    done, table = run_ecos_cli(ecos_cli, ssp, stop, tmp_path_factory.mktemp("ecos-cli-run"))
    return ours, types, done, table


def test_ecos_cli_starts_python_by_itself_and_exits_cleanly(cli_run):
    _, _, done, table = cli_run
    assert done.returncode == 0, f"ecos exited with {done.returncode}: {done.stderr[-2000:]}"
    assert "fmi2Fatal" not in done.stdout + done.stderr
    assert table.is_file()


def test_ecos_cli_prints_our_jacobi_run(cli_run, fmus):
    ours, types, _, table = cli_run
    header, rows = read_ecos_csv(table)
    assert len(rows) == ours.data.shape[0]
    times = np.array([float(r[header.index("time")]) for r in rows])
    assert np.max(np.abs(times - ours.time)) < 1e-9
    special = initialization_outputs(fmus)
    worst = 0.0
    for j, column in enumerate(ours.columns):
        i = header.index(column)
        first = 1 if column in special else 0
        theirs = [r[i] for r in rows]
        for k in range(first, len(rows)):
            expected = printed(ours.data[k, j], types[column])
            assert theirs[k] == expected, (f"{column}, row {k}: ecos printed {theirs[k]}, "
                                           f"our Jacobi master's {ours.data[k, j]!r} prints {expected}")
        worst = max(worst, float(np.max(np.abs(np.array(theirs[first:], float) - ours.data[first:, j]))))
    assert worst <= 5e-7 + 1e-12   # what printing to six decimals leaves (+ reading them back)
    for column, (mine, init_mode) in special.items():
        j, i = ours.columns.index(column), header.index(column)
        assert ours.data[0, j] == mine and rows[0][i] == printed(init_mode, "Real")


def test_ecos_cli_names_what_is_missing_without_the_python_record(exported, ecos_cli, tmp_path):
    """An FMU that cannot find its Python says why, through the importer's logger."""
    _, ssp, _, _ = exported
    stripped = tmp_path / "stripped.ssp"
    with zipfile.ZipFile(ssp) as src, zipfile.ZipFile(stripped, "w") as out:
        for info in src.infolist():
            data = src.read(info)
            if info.filename.endswith(".fmu"):
                data = _without_member(data, "resources/python_runtime.txt", tmp_path / "fmu.zip")
            out.writestr(info, data)
    # ten steps: ecos 0.7.2 divides by a tenth of the step count for its progress lines
    done, _ = run_ecos_cli(ecos_cli, stripped, 0.1, tmp_path / "run", log_level="debug")
    log = done.stdout + done.stderr
    assert done.returncode == 0, log[-3000:]
    assert "this process has no Python" in log and "python_runtime.txt names no Python library" in log, log[-3000:]


def _without_member(archive: bytes, member: str, scratch: Path) -> bytes:
    scratch.write_bytes(archive)
    with zipfile.ZipFile(scratch) as src:
        kept = {info: src.read(info) for info in src.infolist() if info.filename != member}
    with zipfile.ZipFile(scratch, "w") as out:
        for info, data in kept.items():
            out.writestr(info, data)
    return scratch.read_bytes()
