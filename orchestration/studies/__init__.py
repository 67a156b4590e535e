"""Studies of the crane system: one run end to end, the paper's six cases, sweeps, the benchmark.

* :mod:`.experiments`: one run into its folder (:func:`run_case`) and the paper's cases
  (:func:`compare`);
* :mod:`.compare_runs`: run folders of one's own overlaid, with a table of their metrics
  (:func:`compare_runs`);
* :mod:`.sweep`: Monte Carlo sweeps on Dask (:func:`~orchestration.studies.sweep.run_sweep`);
* :mod:`.benchmark`: the anti-sway strategies compared
  (:func:`~orchestration.studies.benchmark.run_benchmark`).
"""
from orchestration.studies import benchmark, sweep
from orchestration.studies.compare_runs import compare_runs
from orchestration.studies.experiments import ENGINES, PostProcessingError, RefusedError, compare, run_case

__all__ = ["run_case", "compare", "compare_runs", "ENGINES", "PostProcessingError", "RefusedError", "sweep", "benchmark"]
