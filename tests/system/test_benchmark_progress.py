"""The benchmark shows one progress bar with an ETA on a terminal: over its table's runs, then over
its robustness runs (which used to run for over a minute without a word)."""
import io
import itertools

import pytest

from orchestration.cosim import progress
from orchestration.studies import benchmark


class Terminal(io.StringIO):
    def isatty(self):
        return True


@pytest.fixture(scope="module")
def strategy_fmus(build):
    """{CATALOGUE key: path} of every FMU the benchmark uses."""
    return {key: build(key) for key in benchmark.FMU_KEYS}


def test_the_table_and_the_robustness_runs_show_a_bar(strategy_fmus, tmp_path, monkeypatch):
    ticks = itertools.count(0.0, 0.75)             # every reading of the clock 0.75 s later: the bar shows
    monkeypatch.setattr(progress.time, "perf_counter", lambda: next(ticks))
    stream = Terminal()
    benchmark.run_benchmark("fast", fmus=strategy_fmus, out=tmp_path, strategies=["paper-II", "ZVD-fixed"],
                            points=2, workers=1, figures=False, stream=stream, axes=["mass"])
    text = stream.getvalue()
    # the table: one bar over both strategies, each line of the table's log in place of the bar
    assert "\rbenchmark fast: paper-II [" in text and ", 1 of 2 (" in text and ", 2 of 2 (" in text
    assert "\r\x1b[Kbenchmark fast: paper-II       1/2 (" in text
    # the robustness runs: 2 strategies x 2 masses, counted with an ETA
    assert "\rbenchmark fast robustness [" in text and "4 of 4 runs" in text
    assert "ETA " in text.split("benchmark fast robustness [")[-1]
