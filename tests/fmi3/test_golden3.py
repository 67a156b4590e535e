"""The FMI 3.0 builds give the FMI 2.0 builds' results bit for bit: the paper's cases against ``tests/golden``."""
import numpy as np
import pytest

from orchestration.analysis import compute
from orchestration.cosim.master import Master
from orchestration.crane.scenarios import paper_case
from tests.golden import CASES, differences, load, summary


@pytest.mark.parametrize("case", list(CASES))
def test_fmi3_run_matches_the_golden_file(fmus3, case):
    trajectory, scenario, coupling = CASES[case]
    results = Master(paper_case(trajectory, scenario, fmus=fmus3, coupling=coupling)).run()
    problems = differences(load(case), summary(results, compute(results)))
    assert problems == [], "\n".join(problems[:20])


@pytest.mark.parametrize("fmi3_roles", [("plant",), ("planner", "controller")])
def test_fmi2_and_fmi3_fmus_mix_with_the_same_results(fmus, fmus3, fmi3_roles):
    mixed = {role: (fmus3 if role in fmi3_roles else fmus)[role] for role in fmus}
    one = Master(paper_case("fast", "III", fmus=fmus)).run()
    other = Master(paper_case("fast", "III", fmus=mixed)).run()
    assert other.complete and other.columns == one.columns
    assert np.array_equal(other.data, one.data)
    assert other.meta["components"]["plant"] == str(mixed["plant"])
