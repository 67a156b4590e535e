"""µs per step of fast Scenario III in libcosim beside our master, in the same run.

Three figures per engine, medians of ``--repeat`` runs:

* a whole ``run()`` (what ``crane run`` pays: load, initialize, step, record), divided by the
  number of steps: our master with Gauss-Seidel and with Jacobi coupling, and
  :class:`orchestration.libcosim_engine.LibcosimMaster` (SSP written, loaded by libcosim,
  every output recorded);
* libcosim's stepping alone: one ``step(n)`` call on an execution loaded from the same SSP,
  without observers and with the time-series observer of every Real/Integer output.

The issue's target: our master at least 3x faster than libcosim.

Run:  .venv/bin/python bench/bench_libcosim.py [--repeat 5]
"""
import argparse
import statistics
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from orchestration.libcosim_engine import LibcosimMaster  # noqa: E402
from orchestration.master import Master  # noqa: E402
from orchestration.scenarios import paper_case  # noqa: E402
from orchestration.ssp import export_ssp  # noqa: E402


def per_step_of_runs(make, repeat):
    """Median µs per step of ``make().run()``, and the number of steps."""
    costs = []
    for _ in range(repeat):
        results = make().run()
        costs.append(1e6 * results.wall_time / results.steps)
    return statistics.median(costs), results.steps


def libcosim_stepping(ssp: Path, steps: int, observe: bool, repeat: int) -> float:
    """Median µs per step of libcosim's ``step(steps)`` alone (loading not counted)."""
    from libcosimpy.CosimEnums import CosimVariableCausality, CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver

    costs = []
    for _ in range(repeat):
        execution = CosimExecution.from_ssp_file(str(ssp))
        observer = None
        if observe:
            observer = CosimObserver.create_time_series()
            execution.add_observer(observer)
            for i in range(execution.num_slaves()):
                for v in execution.slave_variables(i):
                    if v.causality == CosimVariableCausality.OUTPUT.value and v.type in (0, 1):
                        observer.start_time_series(i, v.reference, CosimVariableType(v.type))
        started = time.perf_counter()
        if not execution.step(steps):
            raise RuntimeError("libcosim failed to step the system")
        costs.append(1e6 * (time.perf_counter() - started) / steps)
        del execution, observer
    return statistics.median(costs)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    case = paper_case("fast", "III")
    gauss_seidel, steps = per_step_of_runs(lambda: Master(case), args.repeat)
    jacobi_cfg = replace(case, coupling="jacobi")
    jacobi, _ = per_step_of_runs(lambda: Master(jacobi_cfg), args.repeat)
    libcosim, lc_steps = per_step_of_runs(lambda: LibcosimMaster(jacobi_cfg), args.repeat)
    with tempfile.TemporaryDirectory() as tmp:
        ssp = export_ssp(jacobi_cfg, Path(tmp) / "crane.ssp")
        bare = libcosim_stepping(ssp, lc_steps, False, args.repeat)
        observed = libcosim_stepping(ssp, lc_steps, True, args.repeat)
    print(f"fast Scenario III, {steps} steps of 0.01 s, median of {args.repeat} runs, µs per step:")
    print(f"  our master, Gauss-Seidel, whole run:        {gauss_seidel:7.1f}")
    print(f"  our master, Jacobi, whole run:              {jacobi:7.1f}")
    print(f"  libcosim (LibcosimMaster, SSP), whole run:  {libcosim:7.1f}")
    print(f"  libcosim stepping only, no observer:        {bare:7.1f}")
    print(f"  libcosim stepping only, outputs observed:   {observed:7.1f}")
    print(f"  ratio libcosim / our master: {libcosim / jacobi:.1f}x (Jacobi), {libcosim / gauss_seidel:.1f}x "
          f"(Gauss-Seidel); stepping only {bare / jacobi:.1f}x (target: our master at least 3x faster)")


if __name__ == "__main__":
    main()
