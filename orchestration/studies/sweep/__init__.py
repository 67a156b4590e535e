"""Monte Carlo sweeps on Dask distributed: ``crane sweep --config sweep.toml``.

Each sample is one closed-loop run of a base case with some component parameters (and a wind
gust) drawn from the distributions of a TOML sweep file.  The file format, the outputs, the
folder rules and the cluster's settings are in ``docs/sweeps.md``.  One job per module:

* :mod:`.spec`: the sweep file and its parser (:func:`load_sweep_file` -> :class:`SweepSpec`);
* :mod:`.sampling`: the samples, each run's system and its :class:`Task` (:func:`make_tasks`);
* :mod:`.constraints`: the known constraints between parameters, checked on the drawn ranges;
* :mod:`.worker`: one run (:func:`run_one`: a :class:`Task` in, a :class:`Row` out), on FMU
  instances the worker process keeps from run to run;
* :mod:`.cluster`: the Dask executor (:func:`execute`), which takes the worker function;
* :mod:`.reports`: runs.csv, failures.csv, summary.json and the locked folder;
* :mod:`.figures`: the histograms and scatters, every run on them, categories as categories;
* :mod:`.command`: the command as a function (:func:`run_sweep`) and its options.
"""
from orchestration.cosim.config import Schedule, SystemConfig
from orchestration.cosim.errors import ConfigError
from orchestration.studies.sweep.cluster import DASK_SETTINGS, SweepRun, check_cluster_args, execute
from orchestration.studies.sweep.command import SweepInterrupted, default_out, run_sweep
from orchestration.studies.sweep.constraints import EQ43, check_constraints, eq43_margin
from orchestration.studies.sweep.distributions import DIST_KINDS, Distribution
from orchestration.studies.sweep.figures import LABELS, SUMMARISED, categories
from orchestration.studies.sweep.reports import (
    ERROR_TXT,
    FAILURES_CSV,
    PARTIAL_CSV,
    RUNS_CSV,
    SUMMARY_JSON,
    SWEEP_TOML,
    SweepFolder,
    flat_rows,
    judge,
    percentiles,
    prepare,
    stage_outputs,
    summarize,
    write_interrupted,
    write_outputs,
)
from orchestration.studies.sweep.sampling import draw_samples, gust_schedules, make_tasks, noise_seed_of, run_config
from orchestration.studies.sweep.spec import GUST_KEYS, GUST_TARGETS, SweepSpec, load_sweep_file
from orchestration.studies.sweep.worker import (
    METRICS,
    STATUSES,
    TIMING_COLUMNS,
    Row,
    Task,
    WorkerFunction,
    crashed_row,
    run_fresh,
    run_one,
    run_plain,
    worker_session,
)

__all__ = [
    # the file
    "load_sweep_file", "SweepSpec", "Distribution", "DIST_KINDS", "GUST_KEYS", "GUST_TARGETS",
    # samples and tasks
    "draw_samples", "noise_seed_of", "gust_schedules", "run_config", "make_tasks",
    # the known constraints between parameters
    "check_constraints", "eq43_margin", "EQ43",
    # the worker
    "Task", "Row", "WorkerFunction", "run_one", "run_fresh", "run_plain", "crashed_row", "worker_session",
    "METRICS", "STATUSES", "TIMING_COLUMNS",
    # the cluster
    "execute", "SweepRun", "check_cluster_args", "DASK_SETTINGS",
    # the outputs
    "judge", "flat_rows", "percentiles", "summarize", "stage_outputs", "write_outputs", "write_interrupted",
    "prepare", "SweepFolder", "categories", "SUMMARISED", "LABELS", "RUNS_CSV", "FAILURES_CSV", "SUMMARY_JSON", "SWEEP_TOML",
    "PARTIAL_CSV", "ERROR_TXT",
    # the command
    "run_sweep", "default_out", "SweepInterrupted",
    # what the module used to import under these names
    "ConfigError", "Schedule", "SystemConfig",
]
