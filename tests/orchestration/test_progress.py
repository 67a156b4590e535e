"""The progress bar appears only on a terminal, once the work has taken a second, with an ETA."""
import io

import pytest

from orchestration.cosim import progress as cli
from orchestration.cosim.observers import RunInfo


class Terminal(io.StringIO):
    def isatty(self):
        return True


def clock_at(monkeypatch, *times):
    clock = iter(times)
    monkeypatch.setattr(cli.time, "perf_counter", lambda: next(clock))


def last_line(stream):
    return stream.getvalue().split("\r")[-1]


def test_progress_is_silent_for_a_second_then_draws(monkeypatch):
    clock_at(monkeypatch, 100.0, 100.5, 101.5)
    stream = Terminal()
    bar = cli.Progress("fast-III", stream)          # started at 100.0 s
    bar(6.0, 54.0)                                  # 0.5 s later: nothing yet (the rate starts here)
    assert stream.getvalue() == ""
    bar(27.0, 54.0)                                 # 1.5 s later: half done, 21 s simulated in 1 s
    assert "fast-III [" + "#" * 15 + " " * 15 + "]" in stream.getvalue()
    assert "t =   27.00 s" in stream.getvalue()
    assert "(  1.5 s wall, ETA 1 s)" in stream.getvalue()          # 27 s left at 21 s per second
    bar.close()
    assert stream.getvalue().endswith("\n")


def test_no_progress_bar_into_a_log_file(monkeypatch):
    clock_at(monkeypatch, 100.0, 105.0)
    stream = io.StringIO()
    bar = cli.Progress("fast-III", stream)
    bar(27.0, 54.0)
    bar.close()
    assert stream.getvalue() == ""


def test_progress_in_other_units(monkeypatch):
    clock_at(monkeypatch, 0.0, 2.0, 4.0)
    stream = Terminal()
    bar = cli.Progress("animate", stream, unit="frames")
    bar(0, 1351)
    bar(675, 1351)
    assert last_line(stream) == "animate [" + "#" * 14 + " " * 16 + "] 675 of 1351 frames (  4.0 s wall, ETA 2 s)\x1b[K"


def test_the_eta_is_unknown_without_a_rate_or_past_an_estimate(monkeypatch):
    clock_at(monkeypatch, 0.0, 2.0, 3.0)
    stream = Terminal()
    bar = cli.Progress("run", stream)
    bar(10.0, 54.0)
    assert last_line(stream).endswith("ETA ?)\x1b[K")              # one update: no rate yet
    bar(60.0, 54.0)                                                  # past the expected end
    assert "[" + "#" * 30 + "]" in last_line(stream) and last_line(stream).endswith("ETA ?)\x1b[K")


def test_a_run_is_shown_against_its_expected_end(monkeypatch):
    clock_at(monkeypatch, 0.0, 1.0, 2.0, 3.0, 4.0)
    stream = Terminal()
    bar = cli.Progress("fast-III", stream, expected_end=54.0)
    bar.started(RunInfo(columns=(), start_time=0.0, step_size=0.01, max_steps=360000))
    assert bar.total == 54.0                          # not the horizon of 3600 s
    bar.stepped(100, 1.0)
    bar.stepped(2700, 27.0)
    assert "#" * 15 + " " * 15 in last_line(stream) and "ETA 1 s" in last_line(stream)
    assert cli.Progress("x").total == 0.0
    plain = cli.Progress("x", Terminal())
    plain.started(RunInfo(columns=(), start_time=0.0, step_size=0.01, max_steps=100))
    assert plain.total == 1.0                         # without an estimate: the horizon


def test_the_parts_of_a_whole_share_one_bar(monkeypatch):
    clock_at(monkeypatch, 0.0, 1.0, 3.0, 5.0)
    stream = Terminal()
    bar = cli.Progress("compare", stream)
    bar.part(0, 2, label="compare slow-I")(0.0, 10.0)
    bar(10.0, 10.0)                                   # half of the whole in 2 s
    assert "compare slow-I [" + "#" * 15 in last_line(stream) and ", 1 of 2" in last_line(stream)
    bar.close()
    assert not stream.getvalue().endswith("\n")       # the line goes on with the next part
    bar.part(1, 2, label="compare slow-II")(5.0, 10.0)
    assert "#" * 22 + " " * 8 in last_line(stream) and "ETA 1 s" in last_line(stream)
    bar.close()
    assert stream.getvalue().endswith("\n")


@pytest.mark.parametrize("seconds, text", [(0.4, "0 s"), (59.4, "59 s"), (61, "1:01"), (3723, "1:02:03")])
def test_clock(seconds, text):
    assert cli.clock(seconds) == text


def test_a_run_is_shown_against_the_end_an_output_names(monkeypatch):
    clock_at(monkeypatch, 0.0, 0.0)
    ends = iter([54.0, 54.0, 56.5])                   # a re-plan moves the end of the moves later
    info = RunInfo(columns=("planner.t_end",), start_time=0.0, step_size=0.01, max_steps=360000,
                   latest=lambda column: (lambda: next(ends)) if column == "planner.t_end" else None)
    bar = cli.Progress("fast-III", io.StringIO(), end_column="planner.t_end")
    bar.started(info)
    assert bar.total == 54.0
    bar.stepped(100, 1.0)
    bar.stepped(200, 2.0)
    assert bar.total == 56.5
    other = cli.Progress("x", io.StringIO(), end_column="planner.none")
    other.started(info)
    assert other.total == 3600.0                      # no such output: the horizon
