"""The progress bar appears only on runs that take longer than a second."""
import io

from orchestration.cosim import progress as cli


class Terminal(io.StringIO):
    def isatty(self):
        return True


def test_progress_is_silent_for_a_second_then_draws(monkeypatch):
    clock = iter([100.0, 100.5, 101.5, 102.0])
    monkeypatch.setattr(cli.time, "perf_counter", lambda: next(clock))
    stream = Terminal()
    bar = cli.Progress("fast-III", stream)          # started at 100.0 s
    bar(10.0, 54.0)                                 # 0.5 s later: nothing yet
    assert stream.getvalue() == ""
    bar(27.0, 54.0)                                 # 1.5 s later: half done
    assert "fast-III [" + "#" * 15 + " " * 15 + "]" in stream.getvalue()
    assert "t =   27.00 s" in stream.getvalue()
    bar.close()
    assert stream.getvalue().endswith("\n")


def test_no_progress_bar_into_a_log_file(monkeypatch):
    clock = iter([100.0, 105.0])
    monkeypatch.setattr(cli.time, "perf_counter", lambda: next(clock))
    stream = io.StringIO()
    bar = cli.Progress("fast-III", stream)
    bar(27.0, 54.0)
    bar.close()
    assert stream.getvalue() == ""


def test_progress_in_other_units(monkeypatch):
    clock = iter([0.0, 2.0])
    monkeypatch.setattr(cli.time, "perf_counter", lambda: next(clock))
    stream = Terminal()
    bar = cli.Progress("animate", stream, unit="frames")
    bar(675, 1351)
    assert stream.getvalue() == "\ranimate [" + "#" * 14 + " " * 16 + "] 675 of 1351 frames (  2.0 s wall)"
