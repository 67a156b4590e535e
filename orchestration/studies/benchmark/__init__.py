r"""Anti-sway strategy benchmark: ``crane benchmark [--trajectory fast|slow] [--workers N] [--scheduler ADDR] [--out DIR]``.

The strategies
--------------
============== ============================ ============================ ===========================
name           planner                      controller                   presets
============== ============================ ============================ ===========================
paper-I        CranePlanner                 CraneController              Scenario I (no feedforward, no swing control)
paper-II       CranePlanner                 CraneController              Scenario II (feedforward)
paper-III      CranePlanner                 CraneController              Scenario III (feedforward, swing control)
ZV-fixed       CraneShaperPlanner, ZV       CraneController              Scenario II; shaper at l_design
ZVD-fixed      CraneShaperPlanner, ZVD      CraneController              Scenario II; shaper at l_design
EI-fixed       CraneShaperPlanner, EI       CraneController              Scenario II; shaper at l_design
ZV-scheduled   CraneShaperPlanner, ZV       CraneController              Scenario II; shaper on l_ref
ZVD-scheduled  CraneShaperPlanner, ZVD      CraneController              Scenario II; shaper on l_ref
EI-scheduled   CraneShaperPlanner, EI       CraneController              Scenario II; shaper on l_ref
LQR            CranePlanner                 CraneLqrController           Scenario II (swing control off)
============== ============================ ============================ ===========================

Every strategy runs the paper's experiment of the chosen trajectory (Table 2, three times
forward and back, 4 s dwell) on the same CranePlant.  A preset that an FMU lacks is skipped
(the shaping planner has no ``swing_control``).  ``l_design`` (``--l-design``) is the fixed
shapers' design length, default the mean of the trajectory's l_low and l_high.

One job per module:

* :mod:`.strategies`: the strategies above, the system each runs and their check at start-up;
* :mod:`.table`: the table of the strategies' runs (``benchmark.csv``, ``benchmark.md``);
* :mod:`.robustness`: the robustness runs on the sweep engine (``robustness.csv``);
* :mod:`.figures`: ``swing_overlay.png``, ``benchmark_bars.png``, ``robustness_<axis>.png``;
* :mod:`.command`: the command as a function (:func:`run_benchmark`) and its options.

Errors
------
An unknown strategy name, ``l_design <= 0``, a shaper that does not fit the move (the shaping
planner refuses it when it initializes) and every other configuration problem end the command
at start-up with one :class:`~orchestration.cosim.errors.ConfigError` line, before any run:
every strategy's system is built and initialized once first.
"""
from orchestration.studies.benchmark.command import (
    OUTPUTS,
    BenchmarkRun,
    add_arguments,
    run_benchmark,
    run_benchmark_command,
)
from orchestration.studies.benchmark.figures import figure_bars, figure_overlay, figure_robustness
from orchestration.studies.benchmark.robustness import (
    AXES,
    AXIS_LABELS,
    ROBUSTNESS_COLUMNS,
    plant_declares,
    robustness_csv,
    robustness_tasks,
    robustness_values,
)
from orchestration.studies.benchmark.strategies import (
    BY_NAME,
    FMU_KEYS,
    STRATEGIES,
    Strategy,
    check_l_design,
    select,
    strategy_config,
    validate,
)
from orchestration.studies.benchmark.table import (
    POSITION_MM,
    SWING_DEG,
    TABLE_COLUMNS,
    run_table,
    table_csv,
    table_markdown,
    table_metrics,
)

__all__ = [
    # the strategies
    "Strategy", "STRATEGIES", "BY_NAME", "FMU_KEYS", "select", "check_l_design", "strategy_config", "validate",
    # the table
    "table_metrics", "run_table", "table_csv", "table_markdown", "TABLE_COLUMNS", "POSITION_MM", "SWING_DEG",
    # robustness
    "robustness_tasks", "robustness_values", "robustness_csv", "plant_declares", "AXES", "AXIS_LABELS",
    "ROBUSTNESS_COLUMNS",
    # figures
    "figure_overlay", "figure_bars", "figure_robustness",
    # the command
    "run_benchmark", "run_benchmark_command", "add_arguments", "BenchmarkRun", "OUTPUTS",
]
