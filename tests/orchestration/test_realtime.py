"""Real-time pacing (``crane run --realtime``): the pacer against a fake clock, then one short
paced run of the real FMUs.

The fake clock makes every number exact whatever the machine's load: reading it costs
``tick`` ns (1 us), sleeping advances it by exactly the time asked (plus a chosen overshoot),
and a step's computation is ``clock.work(ns)``.
"""
import io
import math
import signal

import numpy as np
import pytest

from orchestration.cosim import interrupts
from orchestration.cosim import pacing as realtime
from orchestration.cosim.errors import ConfigError, DeadlineMissed, SimulationError
from orchestration.cosim.master import Master
from orchestration.cosim.observers import Observer, RunInfo
from orchestration.cosim.pacing import SLICE_NS, SPIN_NS, LatenessHistogram, LiveStatus, Pacer, StatusLine
from orchestration.cosim.results import Results
from orchestration.crane.scenarios import paper_case
from orchestration.crane.status import SwingGauge

MS = 1_000_000
US = 1_000


class FakeClock:
    """Integer nanoseconds; each read costs ``tick``; ``sleep`` lasts what is asked + ``overshoot``."""

    def __init__(self, start=5_000 * MS, tick=US):
        self.now, self.tick = start, tick
        self.reads = 0
        self.last_read = None
        self.sleeps = []            # (duration [s], the clock value it was asked to end at [ns])
        self.overshoot = 0          # ns added to every sleep (or a callable of the sleep's number)

    def clock(self):
        self.reads += 1
        self.last_read = self.now
        self.now += self.tick
        return self.last_read

    def sleep(self, seconds):
        ns = round(seconds * 1e9)
        self.sleeps.append((seconds, self.last_read + ns))
        extra = self.overshoot(len(self.sleeps) - 1) if callable(self.overshoot) else self.overshoot
        self.now += ns + extra

    def work(self, ns):
        self.now += ns


def pacer(clock, factor=1.0, h=0.01, **kw):
    kw.setdefault("interrupted", None)
    return Pacer(factor, h, clock=clock.clock, sleep=clock.sleep, **kw)


def run(p, clock, works):
    """Steps 0, 1, ... computing ``works[k]`` ns each, paced by ``p``."""
    for k, ns in enumerate(works):
        p.wait(k)
        clock.work(ns)
        p.done(k)


# -- waiting ---------------------------------------------------------------------------------
def test_step_zero_starts_at_once_and_fixes_t0():
    clock = FakeClock()
    p = pacer(clock)
    p.wait(0)
    assert clock.sleeps == [] and p.start_ns == 5_000 * MS
    assert p.scheduled(0) == 5_000 * MS and p.scheduled(7) == 5_000 * MS + 70 * MS


@pytest.mark.parametrize("factor, budget_ms", [(1.0, 10.0), (2.0, 5.0), (0.5, 20.0), (4.0, 2.5)])
def test_sleeps_until_exactly_one_millisecond_before_each_scheduled_start(factor, budget_ms):
    clock = FakeClock()
    p = pacer(clock, factor)
    run(p, clock, [round(budget_ms * MS) // 10] * 6)       # a tenth of the budget each
    t0 = p.start_ns
    # one sleep per step after the first, each asked to end exactly at S_k - 1 ms
    ends = [end for _, end in clock.sleeps]
    assert ends == [t0 + round(k * budget_ms * MS) - SPIN_NS for k in range(1, 6)]
    assert p.budget_ns == pytest.approx(budget_ms * MS)


def test_the_last_millisecond_is_spin_waited_to_the_scheduled_start():
    clock = FakeClock()
    p = pacer(clock)
    p.wait(0)
    clock.work(2 * MS)
    p.done(0)
    reads_before, sleeps_before = clock.reads, len(clock.sleeps)
    p.wait(1)
    assert len(clock.sleeps) == sleeps_before + 1
    # one read before the sleep, one after it (at S_1 - 999 us: the sleep loop ends), then the
    # clock is read without sleeping again, 1 us per read, until it reaches S_1: 999 reads
    assert clock.reads - reads_before == 1 + 1 + 999
    assert p._started_ns == p.scheduled(1)           # released exactly on time
    assert p.lateness.max == 0


def test_a_sleep_that_overshoots_less_than_a_millisecond_is_absorbed_by_the_spin():
    clock = FakeClock()
    clock.overshoot = 600 * US              # the OS wakes the master 0.6 ms late
    p = pacer(clock)
    run(p, clock, [MS] * 20)
    assert p.lateness.max == 0 and p.report()["max_lateness_ms"] == 0.0


def test_a_sleep_that_overshoots_more_than_a_millisecond_makes_the_step_late_to_start():
    clock = FakeClock()
    clock.overshoot = 1_500 * US
    p = pacer(clock)
    run(p, clock, [MS] * 5)
    # the sleep ends at S_k - 1 ms + 1.5 ms (+ one read): each step starts 0.5 ms + 1 us late
    assert p.lateness.max == 501 * US
    assert p.report()["late_steps"] == 0           # still ended within its slot


def test_an_overdue_step_starts_at_once():
    clock = FakeClock()
    p = pacer(clock)
    p.wait(0)
    clock.work(30 * MS)                   # three slots
    p.done(0)
    sleeps = len(clock.sleeps)
    p.wait(1)
    assert len(clock.sleeps) == sleeps    # no sleep, no spin
    assert p.lateness.max == p._started_ns - p.scheduled(1) == 20 * MS + 2 * US


def test_long_waits_sleep_in_slices_and_see_a_signal(monkeypatch):
    clock = FakeClock()
    p = pacer(clock, factor=0.01)          # 1 s per step
    run(p, clock, [MS] * 2)
    slices = [s for s, _ in clock.sleeps]
    assert max(slices) <= SLICE_NS / 1e9 and len(slices) == 20
    assert clock.sleeps[-1][1] == p.scheduled(1) - SPIN_NS       # the last slice ends on time
    # a SIGINT recorded while it sleeps stops the wait after that slice
    clock = FakeClock()
    answers = iter([None, None, signal.SIGINT])
    p = pacer(clock, factor=0.01, interrupted=lambda: next(answers))
    p.wait(0)
    p.done(0)
    with pytest.raises(interrupts.Interrupted) as err:
        p.wait(1)
    assert err.value.signum == signal.SIGINT and len(clock.sleeps) == 3


def test_schedule_does_not_drift():
    clock = FakeClock()
    p = pacer(clock, factor=3.0)           # a budget of 3.333... ms, not a whole number of ns
    p.wait(0)
    assert p.scheduled(3_000_000) - p.start_ns == 10_000 * 1_000_000_000      # 10 000 s, to the ns


# -- late steps ------------------------------------------------------------------------------
WORKS = [2 * MS, 2 * MS, 15 * MS, 2 * MS, 2 * MS, 25 * MS, 2 * MS, 2 * MS, 2 * MS, 2 * MS]


def test_late_steps_are_the_ones_that_end_after_their_slot():
    clock = FakeClock()
    p = pacer(clock)
    run(p, clock, WORKS)
    r = p.report()
    # step 2 (15 ms) overruns its slot by 5 ms; step 3 starts 5 ms late but ends in its slot.
    # step 5 (25 ms) overruns by 15 ms; step 6 starts after its slot has ended, so it is late
    # too (by 7 ms); step 7 starts 7 ms late and ends in time.
    assert r["late_steps"] == 3 and r["first_late_step"] == 2
    assert r["max_overrun_ms"] == pytest.approx(15.0, abs=0.01)
    assert r["max_lateness_ms"] == pytest.approx(15.0, abs=0.01)      # the start of step 6
    assert p.steps == r["steps"] == 10


def test_a_step_exactly_filling_its_slot_is_not_late():
    clock = FakeClock(tick=0)
    clock.overshoot = SPIN_NS               # sleeps end on S_k itself: no spin needed with tick 0
    p = pacer(clock)
    run(p, clock, [10 * MS] * 5)            # each step ends exactly at S_k+1
    assert p.report()["late_steps"] == 0
    p.wait(5)                               # ... and one nanosecond more is late
    clock.work(10 * MS + 1)
    p.done(5)
    assert p.report()["late_steps"] == 1 and p.max_overrun_ns == 1


def test_strict_mode_raises_at_the_first_late_step():
    clock = FakeClock()
    p = pacer(clock, strict=True)
    with pytest.raises(DeadlineMissed) as err:
        run(p, clock, WORKS)
    e = err.value
    assert isinstance(e, SimulationError)          # the master's failure path keeps the partial results
    assert e.step == 2 and p.steps == 3 and p.late_steps == 1
    assert e.component == "realtime" and e.time == pytest.approx(0.02)
    assert e.overrun_ns == pytest.approx(5 * MS, abs=10 * US)
    text = str(e)
    assert "\n" not in text
    assert text.startswith("real-time deadline missed at t = 0.02 s: step 2 ended 5.00")
    assert "ms after the end of its 10.000 ms slot" in text and "--realtime-strict" in text


def test_strict_mode_is_silent_while_on_time():
    clock = FakeClock()
    p = pacer(clock, strict=True)
    run(p, clock, [9 * MS] * 50)
    assert p.report()["late_steps"] == 0 and p.steps == 50


def test_done_without_wait_is_a_programming_error():
    clock = FakeClock()
    p = pacer(clock)
    p.wait(0)
    with pytest.raises(RuntimeError):
        p.done(1)


# -- the report ------------------------------------------------------------------------------
def test_p99_and_max_lateness():
    clock = FakeClock()
    # 200 steps; the sleeps before steps 50, 100, 150 overshoot so that they start 3, 5 and
    # 4 ms late (+ the 1 us read); every other step starts on time
    lateness = {50: 3 * MS, 100: 5 * MS, 150: 4 * MS}
    clock.overshoot = lambda i: SPIN_NS + lateness[i + 1] if i + 1 in lateness else 0
    p = pacer(clock)
    run(p, clock, [MS] * 200)
    r = p.report()
    assert r["max_lateness_ms"] == 5.001
    # nearest rank: the 198th of 200 values is 3.001 ms, in the 1 us bin [3.001, 3.002) ms,
    # reported as its upper edge
    assert r["p99_lateness_ms"] == 3.002
    assert r["mean_lateness_ms"] == round((3.001 + 5.001 + 4.001) / 200, 3)
    assert r["late_steps"] == 0


def test_report_numbers():
    clock = FakeClock()
    p = pacer(clock, factor=2.0)              # budget 5 ms
    works = [MS, 2 * MS, 3 * MS, 4 * MS]
    run(p, clock, works)
    r = p.report()
    # a step's computation is what it did plus the clock read that released it (1 us)
    busy = [w + US for w in works]
    assert r["mean_load"] == round(sum(busy) / (4 * 5 * MS), 4)
    assert r["max_load"] == round(busy[-1] / (5 * MS), 4)
    assert r["budget_ms"] == 5.0 and r["factor"] == 2.0 and r["strict"] is False
    assert r["steps"] == 4 and r["late_steps"] == 0 and r["first_late_step"] is None
    assert r["max_lateness_ms"] == 0.0 and r["p99_lateness_ms"] == 0.0 and r["max_overrun_ms"] == 0.0
    assert r["wall_s"] == round((15 * MS + busy[-1]) / 1e9, 6)      # T_0 to the end of step 3
    assert r["measured_factor"] == 2.0
    assert "late step" in r["definitions"]


def test_summary_line():
    clock = FakeClock()
    p = pacer(clock)
    run(p, clock, WORKS)
    # 10 steps: the nearest-rank p99 is the largest, step 6 (15 ms + 2 us of clock reads);
    # the load is 56 ms of work (+ 1 us per step) over 10 slots of 10 ms
    assert realtime.summary_line(p.report()) == ("real time x1: 3 late steps of 10, lateness p99 15.002 ms, "
                                                 "max 15.002 ms, mean load 0.560 of the 10 ms budget")


def test_empty_report():
    r = pacer(FakeClock()).report()
    assert r["steps"] == 0 and r["mean_load"] == 0.0 and r["p99_lateness_ms"] == 0.0
    assert r["measured_factor"] is None


def test_histogram_percentiles_against_the_exact_ones():
    rng = np.random.default_rng(1)
    values = np.concatenate([rng.integers(0, 2 * MS, 5000), rng.integers(10 * MS, 900 * MS, 30),
                             rng.integers(2_000 * MS, 3_000 * MS, 3)])
    hist = LatenessHistogram()
    for v in values:
        hist.add(int(v))
    assert hist.n == values.size and hist.max == values.max()
    for q, resolution in ((50, US), (90, US), (99, US), (99.5, 100 * US), (99.9, 100 * US),
                          (99.99, 10 * MS), (100, 0)):
        exact = int(np.percentile(values, q, method="inverted_cdf"))
        got = hist.percentile(q)
        assert 0 <= got - exact <= resolution, (q, got, exact)
    assert LatenessHistogram().percentile(99) == 0


def test_histogram_is_bounded():
    hist = LatenessHistogram()
    for v in (0, 9_999_999, 10_000_000, 999_999_999, 1_000_000_000, 99_999_999_999, 10**15, -5):
        hist.add(v)
    assert len(hist.counts) == 29_801 and sum(hist.counts) == 8
    assert hist.counts[0] == 2 and hist.counts[-1] == 1
    assert hist.upper_edge(0) == US and hist.upper_edge(9_999) == 10 * MS
    assert hist.upper_edge(10_000) == 10 * MS + 100 * US and hist.upper_edge(19_900) == 1_010 * MS
    assert hist.upper_edge(29_799) == 100_000 * MS and math.isinf(hist.upper_edge(29_800))
    assert hist.percentile(100) == 10**15


# -- the status line -------------------------------------------------------------------------
def test_status_line_text():
    clock = FakeClock(tick=0)
    clock.overshoot = SPIN_NS
    p = pacer(clock, factor=2.0, t0=10.0)
    assert p.status(10.0) == "t =    10.00 s | real time x  -- (target x2) | late steps 0"
    assert p.status(10.0, "swing    -- deg") == ("t =    10.00 s | real time x  -- (target x2) | swing    -- deg "
                                                  "| late steps 0")
    run(p, clock, [MS] * 101)
    assert p.status(11.01, "swing  1.23 deg") == ("t =    11.01 s | real time x2.00 (target x2) | swing  1.23 deg "
                                                  "| late steps 0")
    run_late = [30 * MS]
    p.wait(101)
    clock.work(run_late[0])
    p.done(101)
    assert p.status(11.02, "a", "b").endswith("| a | b | late steps 1")


def run_shown(p, status, clock, works):
    """``run`` with the status line after each step, as the master calls its observers."""
    for k, ns in enumerate(works):
        p.before_step(k)
        clock.work(ns)
        p.after_step(k)
        status.after_step(k)


class Steady(Observer):
    """A gauge that always shows the same text, and notes the run it was told of."""

    def __init__(self):
        self.run = None

    def started(self, run):
        self.run = run

    def text(self):
        return "swing  0.50 deg"


def test_status_line_is_shown_every_quarter_second_of_wall_time():
    clock = FakeClock()
    lines, gauge = [], Steady()
    p = pacer(clock)
    status = LiveStatus(p, lines.append, [gauge])
    status.started(RunInfo(("plant.x",), 0.0, 0.01, 100))
    assert gauge.run.max_steps == 100                  # the gauges hear of the start through the status line
    run_shown(p, status, clock, [MS] * 100)           # one second at real time
    assert len(lines) == 4                     # after steps 0, 25, 50 and 75
    assert lines[0].startswith("t =     0.01 s |") and lines[1].startswith("t =     0.26 s |")
    assert all(line.endswith("| swing  0.50 deg | late steps 0") for line in lines)


def test_the_pacer_reports_into_the_results_and_the_status_line_closes():
    clock = FakeClock()
    p = pacer(clock)
    run(p, clock, [MS] * 3)

    class Line(list):
        closed = False

        def close(self):
            self.closed = True

    line = Line()
    done = Results(np.zeros(1), [], np.zeros((1, 0)), True, 0.0, 3)
    p.finished(done)
    LiveStatus(p, line).finished(done)
    assert done.meta["realtime"] == p.report() and done.meta["realtime"]["steps"] == 3
    assert line.closed


def test_status_line_draws_on_a_terminal_only():
    class Terminal(io.StringIO):
        def isatty(self):
            return True

    tty = Terminal()
    line = StatusLine("fast-III", tty)
    line("t = 1.00 s | long text")
    line("t = 2.00 s")
    line.close()
    assert tty.getvalue() == ("\rfast-III t = 1.00 s | long text" + "\rfast-III t = 2.00 s" + " " * 12 + "\n")
    log = io.StringIO()
    line = StatusLine("fast-III", log)
    line("t = 1.00 s")
    line.close()
    assert log.getvalue() == ""


def test_the_swing_gauge_reads_the_latest_row():
    row = {"planner.x_ref": 9.0, "plant.theta_x": math.radians(1.5), "plant.theta_y": math.radians(-2.5)}
    gauge = SwingGauge()
    assert gauge.degrees() is None and gauge.text() == "swing    -- deg"          # before the run
    gauge.started(RunInfo(tuple(row), 0.0, 0.01, 10, latest=lambda c: (lambda: row[c]) if c in row else None))
    assert gauge.degrees() == pytest.approx(2.5) and gauge.text() == "swing  2.50 deg"
    row["plant.theta_x"] = math.radians(-4.0)                                      # the next row
    assert gauge.text() == "swing  4.00 deg"
    row["plant.theta_y"] = float("nan")
    assert gauge.text() == "swing    -- deg"
    other = SwingGauge()
    other.started(RunInfo(("plant.x",), 0.0, 0.01, 10, latest=lambda c: (lambda: 0.0) if c == "plant.x" else None))
    assert other.degrees() is None and other.text() == "swing    -- deg"      # a system without a swing


# -- bad input -------------------------------------------------------------------------------
@pytest.mark.parametrize("factor", [0, 0.0, -1, float("nan"), float("inf"), -float("inf"), "abc", None, True,
                                    1e-4, 1e4, "nan"])
def test_bad_factors_are_refused_in_one_line(factor):
    with pytest.raises(ConfigError) as err:
        Pacer(factor, 0.01)
    text = str(err.value)
    assert "\n" not in text and "--realtime FACTOR must be a finite number from 0.001 to 1000" in text


def test_good_factors():
    assert realtime.check_factor("2.5") == 2.5 and realtime.check_factor(1) == 1.0 and realtime.check_factor(1000) == 1000.0
    assert realtime.check_factor(0.001) == 0.001


# -- one real paced run ----------------------------------------------------------------------
FACTOR, STEPS = 20.0, 300          # a budget of 0.5 ms, some 3x what a step of the FMUs costs


@pytest.fixture(scope="module")
def short_case(fmus):
    cfg = paper_case("fast", "III", fmus=fmus)
    cfg.stop_when, cfg.stop_time = None, STEPS * cfg.step_size
    return cfg, Master(cfg).run()


def test_a_short_paced_run_keeps_its_schedule_and_its_results(short_case):
    cfg, free = short_case
    p = Pacer(FACTOR, cfg.step_size, t0=cfg.start_time)
    lines, gauge = [], SwingGauge()
    paced = Master(cfg).run([p, LiveStatus(p, lines.append, [gauge], refresh_s=0.0)])
    r = p.report()
    # a status line after every step, the swing read from the row just recorded
    assert len(lines) == STEPS
    swing = np.degrees(np.maximum(np.abs(free["plant.theta_x"]), np.abs(free["plant.theta_y"])))
    assert lines[-1].endswith(f"| swing {swing[-1]:5.2f} deg | late steps {r['late_steps']}")
    assert lines[99].startswith("t =     1.00 s") and f"| swing {swing[100]:5.2f} deg |" in lines[99]
    assert paced.steps == r["steps"] == STEPS
    np.testing.assert_array_equal(paced.data, free.data)           # pacing changes no result
    assert paced.meta["realtime"]["steps"] == STEPS
    # never ahead of the wall clock: the last step started no earlier than its slot
    assert r["wall_s"] >= (STEPS - 1) * cfg.step_size / FACTOR
    assert r["wall_s"] < 5.0
    assert 0 <= r["p99_lateness_ms"] <= r["max_lateness_ms"]
    assert 0 <= r["late_steps"] <= STEPS and 0 < r["mean_load"] <= r["max_load"]
    assert r["measured_factor"] <= FACTOR * 1.0001
