"""Golden results: the metrics and column summaries of the paper's six cases and of Jacobi fast III.

``make golden`` (``python -m tests.golden``) runs the seven cases on the FMUs in ``fmus/`` and
writes one JSON file per case here.  ``tests/system/test_golden.py`` runs them again and
compares every number with a relative tolerance of 1e-9 (``RTOL``): the runs are deterministic
on this platform, so any change of a result, however small, is a decision to be made by
rewriting the golden files, never an accident.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from orchestration.crane.naming import case_name

FOLDER = Path(__file__).resolve().parent
#: relative tolerance of every comparison (absolute RTOL * 1e-9 around zero)
RTOL = 1e-9
#: cases: file stem -> (trajectory, scenario, coupling)
CASES = {case_name(t, s): (t, s, "gauss-seidel") for t in ("slow", "fast") for s in ("I", "II", "III")}
CASES["fast-III-jacobi"] = ("fast", "III", "jacobi")
#: metrics that measure the machine, not the run
MACHINE_KEYS = {"wall_time_s", "startup_s", "us_per_step", "real_time_factor"}


def summary(results, metrics: dict) -> dict:
    """What a golden file holds: the metrics (machine figures aside) and, per recorded column,
    its first and last value, minimum, maximum, sum and sum of squares."""
    columns = {}
    for j, name in enumerate(results.columns):
        x = results.data[:, j]
        columns[name] = [float(x[0]), float(x[-1]), float(x.min()), float(x.max()), float(x.sum()),
                         float(np.dot(x, x))]
    return {"metrics": {k: v for k, v in metrics.items() if k not in MACHINE_KEYS},
            "steps": int(results.steps), "columns": columns}


def differences(expected, actual, path: str = "", rtol: float = RTOL) -> list[str]:
    """Every place where ``actual`` departs from ``expected`` (nested dicts, lists, numbers)."""
    if isinstance(expected, dict) and isinstance(actual, dict):
        out = [f"{path}.{k}: missing" for k in expected if k not in actual]
        out += [f"{path}.{k}: not in the golden file" for k in actual if k not in expected]
        for k in expected:
            if k in actual:
                out += differences(expected[k], actual[k], f"{path}.{k}", rtol)
        return out
    if isinstance(expected, list) and isinstance(actual, list):
        if len(expected) != len(actual):
            return [f"{path}: {len(actual)} items, golden {len(expected)}"]
        return [d for i, (e, a) in enumerate(zip(expected, actual)) for d in differences(e, a, f"{path}[{i}]", rtol)]
    if isinstance(expected, (int, float)) and isinstance(actual, (int, float)) \
            and not isinstance(expected, bool) and not isinstance(actual, bool):
        if math.isclose(expected, actual, rel_tol=rtol, abs_tol=rtol * 1e-9):
            return []
        return [f"{path}: {actual!r}, golden {expected!r}"]
    return [] if expected == actual else [f"{path}: {actual!r}, golden {expected!r}"]


def path(case: str) -> Path:
    return FOLDER / f"{case}.json"


def load(case: str) -> dict:
    return json.loads(path(case).read_text())


def write_all(fmus=None) -> list[Path]:
    """Run the seven cases (on ``fmus``, default ``fmus/``) and write their golden files."""
    from orchestration.analysis import compute
    from orchestration.cosim.master import Master
    from orchestration.crane.scenarios import paper_case

    written = []
    for case, (trajectory, scenario, coupling) in CASES.items():
        results = Master(paper_case(trajectory, scenario, fmus=fmus, coupling=coupling)).run()
        target = path(case)
        target.write_text(json.dumps(summary(results, compute(results)), indent=1, sort_keys=True) + "\n")
        written.append(target)
    return written
