"""Studies of the crane system: one run end to end, the paper's six cases, sweeps, the benchmark.

* :mod:`.experiments`: one run into its folder (:func:`run_case`) and the paper's cases
  (:func:`compare`);
* :mod:`.sweep`: Monte Carlo sweeps on Dask (:func:`~orchestration.studies.sweep.run_sweep`);
* :mod:`.benchmark`: the anti-sway strategies compared
  (:func:`~orchestration.studies.benchmark.run_benchmark`).
"""
from orchestration.studies import benchmark, sweep
from orchestration.studies.experiments import ENGINES, PostProcessingError, RefusedError, compare, run_case

__all__ = ["run_case", "compare", "ENGINES", "PostProcessingError", "RefusedError", "sweep", "benchmark"]
