"""The crane plugged into the co-simulation core as data.

* :mod:`.signals`: the crane's signals the orchestration reads by name, and the swing amplitude;
* :mod:`.rules`: its contract rules (the core's ``Rules``), :mod:`.status`: its live swing gauge;
* :mod:`.fmus`: the catalogue of the project's FMUs and where they are;
* :mod:`.scenarios`: the paper's cases and scenario files;
* :mod:`.overrides`, :mod:`.naming`: ``--set`` and ``--rename``, and the names of runs.
"""
from orchestration.crane.fmus import CATALOGUE, ROLE_KEYS, FmuEntry, fmu_dir, fmu_path, fmu_paths
from orchestration.crane.naming import case_name, run_name
from orchestration.crane.overrides import (
    merged,
    parse_rename,
    parse_set,
    with_allowed_unconnected,
    with_parameters,
    with_renames,
)
from orchestration.crane.rules import CRANE_RULES, CraneRules
from orchestration.crane.scenarios import PAPER_CASES, TRAJECTORIES, load_scenario_file, paper_case
from orchestration.crane.signals import ROLES, G, pendulum_length, swing_amplitude
from orchestration.crane.status import SwingGauge

__all__ = [
    "paper_case", "load_scenario_file", "PAPER_CASES", "TRAJECTORIES", "ROLES",
    "CATALOGUE", "FmuEntry", "ROLE_KEYS", "fmu_dir", "fmu_path", "fmu_paths",
    "CRANE_RULES", "CraneRules", "SwingGauge",
    "G", "pendulum_length", "swing_amplitude",
    "parse_set", "parse_rename", "merged", "with_parameters", "with_renames", "with_allowed_unconnected", "case_name", "run_name",
]
