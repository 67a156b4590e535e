"""µs per step of fast Scenario III in libcosim beside our master, in the same run.

Per engine, medians of ``--repeat`` runs:

* whole run: ``run()`` (what ``crane run`` pays: load, initialize, step, record) divided by
  the number of steps, for our master with Gauss-Seidel and with Jacobi coupling, and for
  :class:`orchestration.interop.libcosim.LibcosimMaster` (SSP written, checked, loaded by
  libcosim, every output recorded);
* per step: the marginal cost, (run to 54 s - run to 14 s) / 4000 steps, which leaves out
  every fixed cost (loading, initialization, writing the SSP);
* libcosim's stepping alone: one ``step(n)`` call on an execution loaded from the same SSP,
  without observers.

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

from orchestration.cosim.master import Master  # noqa: E402
from orchestration.crane.scenarios import paper_case  # noqa: E402
from orchestration.interop.libcosim import LibcosimMaster  # noqa: E402
from orchestration.interop.ssp import export_ssp  # noqa: E402


def per_step_of_runs(make, cfg, repeat, short=14.0):
    """Median µs per step of ``make(cfg).run()``: (whole run, marginal), and the number of steps."""
    whole, marginal = [], []
    for _ in range(repeat):
        full = make(cfg).run()
        part = make(replace(cfg, stop_time=short)).run()
        whole.append(1e6 * full.wall_time / full.steps)
        marginal.append(1e6 * (full.wall_time - part.wall_time) / (full.steps - part.steps))
    return statistics.median(whole), statistics.median(marginal), full.steps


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
    jacobi_cfg = replace(case, coupling="jacobi")
    rows = {}
    for label, make, cfg in (("our master, Gauss-Seidel", Master, case), ("our master, Jacobi", Master, jacobi_cfg),
                             ("libcosim (LibcosimMaster, SSP)", LibcosimMaster, jacobi_cfg)):
        rows[label] = per_step_of_runs(make, cfg, args.repeat)
    steps = rows["our master, Jacobi"][2]
    with tempfile.TemporaryDirectory() as tmp:
        ssp = export_ssp(jacobi_cfg, Path(tmp) / "crane.ssp")
        bare = libcosim_stepping(ssp, steps, False, args.repeat)
    print(f"fast Scenario III, {steps} steps of 0.01 s, median of {args.repeat} runs, µs per step:")
    print(f"  {'':32s} {'whole run':>10s} {'per step':>10s}")
    for label, (whole, marginal, _) in rows.items():
        print(f"  {label:32s} {whole:10.1f} {marginal:10.1f}")
    print(f"  {'libcosim step(n) alone, no observer':32s} {'':10s} {bare:10.1f}")
    lc_whole, lc_step, _ = rows["libcosim (LibcosimMaster, SSP)"]
    for label in ("our master, Jacobi", "our master, Gauss-Seidel"):
        whole, marginal, _ = rows[label]
        print(f"  libcosim / {label}: {lc_whole / whole:.1f}x whole run, {lc_step / marginal:.1f}x per step, "
              f"{bare / marginal:.1f}x against libcosim's bare stepping")
    print("  (target: our master at least 3x faster)")


if __name__ == "__main__":
    main()
