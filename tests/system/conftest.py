import pytest

from orchestration.analysis import compute
from orchestration.cosim.master import Master
from orchestration.crane.scenarios import paper_case
from tests.golden import CASES as GOLDEN_CASES


@pytest.fixture(scope="session")
def runs(fmus):
    """{(trajectory, scenario[, "jacobi"]): (Results, metrics)} of the paper's six cases and Jacobi fast III."""
    out = {}
    for trajectory, scenario, coupling in GOLDEN_CASES.values():
        results = Master(paper_case(trajectory, scenario, fmus=fmus, coupling=coupling)).run()
        key = (trajectory, scenario) if coupling == "gauss-seidel" else (trajectory, scenario, "jacobi")
        out[key] = (results, compute(results))
    return out
