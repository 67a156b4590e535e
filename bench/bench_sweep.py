"""Sweep throughput on Dask against the plain closed loop, with and without kept FMU instances.

The sweep: fast Scenario III with one repetition (two transitions, 18 s simulated, 1800
steps), load mass 0.2-2 kg, friction +-50 %, motor constants +-10 %, encoder noise 0-2 counts.
The same tasks run

- as the plain closed loop: ``Master(config).run()`` per task in this process, new instances
  every run, no metrics (the rate a sweep worker is measured against), and the same on kept
  instances (``Master(config).run(session=...)``: the stepping alone, nearly);
- in plain loops of the sweep's worker function in this process: ``run_fresh`` (Master on new
  instances + metrics, what a worker did before it kept its instances) and ``run_one`` (the
  same on the instances the process keeps, reset between runs);
- on a LocalCluster of 1 worker process, with each of the two worker functions, and of 2;
- in two plain loops in two processes, half of the tasks each (no Dask: the machine's own
  ceiling for two CPU-bound processes).

The measurements of one repeat run one after the other, and the repeats interleave them, so
that the load of other processes hits each about alike; the medians are reported.  Reported:
runs per second, the ratio of 1 worker to the plain closed loop (target >= 0.85 with kept
instances), the speed-up of 2 workers over 1, the start-up of a cluster apart from the runs,
and the CPU other processes took meanwhile.  On a shared machine the wall times move with the
others' load, so the CPU seconds per run are reported too (of this process for a plain loop;
of the worker processes, their Dask threads included, between the first and the last result
for a cluster): the same ratios from them do not depend on that load.  Per-run results are
checked equal everywhere (timing aside).

Run:  .venv/bin/python bench/bench_sweep.py [--runs 200] [--repeat 1] [--no-two]
"""
import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from orchestration.cosim.master import Master, Session  # noqa: E402
from orchestration.crane.scenarios import default_fmus  # noqa: E402
from orchestration.studies.sweep import execute, load_sweep_file, make_tasks, run_fresh, run_one, run_plain  # noqa: E402

SWEEP = """
name = "bench"
trajectory = "fast"
scenario = "III"
runs = {runs}
seed = 2024
[parameters.planner]
repetitions = 1
[distributions]
"plant.m" = {{ uniform = [0.2, 2.0] }}
"plant.alpha*" = {{ scale = [0.5, 1.5] }}
"plant.K_e*" = {{ scale = [0.9, 1.1] }}
"plant.encoder_noise" = {{ uniform = [0, 2] }}
[fmus]
{fmus}
"""


VERBOSE = False


def _steal() -> float:
    """CPU seconds the hypervisor took from this machine since boot (/proc/stat; 0 if unknown)."""
    try:
        fields = Path("/proc/stat").read_text().splitlines()[0].split()
        return int(fields[8]) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return 0.0


def cpu_of_others() -> dict:
    """{pid: CPU seconds} of every process outside this one and its children, and the steal."""
    import psutil  # installed with distributed

    me = os.getpid()
    out = {"steal": _steal()}
    for proc in psutil.process_iter():
        try:
            if proc.pid == me or any(p.pid == me for p in proc.parents()):
                continue
            t = proc.cpu_times()
            out[proc.pid] = t.user + t.system
        except psutil.Error:
            pass
    return out


def others_since(before: dict) -> float:
    """CPU seconds other processes (and the hypervisor's steal) took since ``before``; processes
    that started and ended meanwhile are missed."""
    return sum(v - before.get(pid, 0.0) for pid, v in cpu_of_others().items())


def _warm(_):
    time.sleep(0.5)                          # keeps this process busy so the other one starts too
    from orchestration.analysis import metrics  # noqa: F401
    from orchestration.cosim import master  # noqa: F401


def two_plain_processes(tasks):
    """(seconds, rows) of two plain loops of ``run_one`` in two processes (no Dask), each half of
    the tasks: what this machine gives two CPU-bound processes at best (start-up excluded)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        list(pool.map(_warm, range(2)))
        t = time.perf_counter()
        halves = list(pool.map(run_plain, (tasks[0::2], tasks[1::2])))
        elapsed = time.perf_counter() - t
    assert len(halves[0]) + len(halves[1]) == len(tasks)
    rows = [None] * len(tasks)
    rows[0::2], rows[1::2] = halves
    return elapsed, rows


def plain_master_loop(tasks, session=None) -> tuple[float, float]:
    """(seconds, CPU seconds per run) of ``Master(config).run()`` of every task: the plain
    closed loop (with ``session``: on its kept instances)."""
    t, c = time.perf_counter(), time.process_time()
    for task in tasks:
        Master(task.config).run(session=session)
    return time.perf_counter() - t, (time.process_time() - c) / len(tasks)


class WorkerCpu:
    """``on_row`` of :func:`execute`: the CPU seconds of this process's children (the worker
    processes) from the first result to the last, per run in between."""

    def __init__(self, n: int):
        self.n, self.seen, self.first = n, 0, None
        self.per_run = None

    @staticmethod
    def _cpu() -> dict:
        import psutil

        out = {}
        for p in psutil.Process().children(recursive=True):
            try:
                t = p.cpu_times()
                out[p.pid] = t.user + t.system
            except psutil.Error:
                pass
        return out

    def __call__(self, row):
        self.seen += 1
        if self.seen == 1:
            self.first = self._cpu()
        elif self.seen == self.n:
            last = self._cpu()
            self.per_run = sum(v - self.first.get(pid, 0.0) for pid, v in last.items()) / (self.n - 1)


def strip(rows):
    return [r.without_timing() for r in rows]


class Measure:
    """The times of one measurement over the repeats, and what else ran meanwhile."""

    def __init__(self, label: str):
        self.label = label
        self.seconds: list[float] = []
        self.startup: list[float] = []
        self.others: list[float] = []
        self.run_ms: list[float] = []
        self.cpu_s: list[float] = []

    def record(self, seconds: float, before: dict, rows=None, startup=None, cpu_per_run=None):
        self.seconds.append(seconds)
        if VERBOSE:
            cpu = f", {1e3 * cpu_per_run:.0f} ms CPU per run" if cpu_per_run is not None else ""
            print(f"  {self.label}: {seconds:.2f} s{cpu}", file=sys.stderr, flush=True)
        if cpu_per_run is not None:
            self.cpu_s.append(cpu_per_run)
        self.others.append(others_since(before))
        if rows is not None:
            self.run_ms.append(1e3 * statistics.mean(r.wall_time_s for r in rows if r.wall_time_s is not None))
        if startup is not None:
            self.startup.append(startup)

    def line(self, n: int) -> str:
        t = statistics.median(self.seconds)
        start = f" (+ {statistics.median(self.startup):.1f} cluster start)" if self.startup else ""
        ms = f"{statistics.median(self.run_ms):.0f}" if self.run_ms else "-"
        cpu = f"{1e3 * statistics.median(self.cpu_s):.0f}" if self.cpu_s else "-"
        return (f"| {self.label} | {n / t:.2f} | {t:.1f}{start} | {ms} | {cpu} | "
                f"{statistics.median(self.others):.1f} |")

    def rate(self, n: int) -> float:
        return n / statistics.median(self.seconds)

    def cpu_rate(self) -> float:
        return 1.0 / statistics.median(self.cpu_s)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--repeat", type=int, default=1, help="repeat each measurement, report medians")
    ap.add_argument("--no-two", action="store_true", help="skip the 2-worker and two-process measurements")
    ap.add_argument("--verbose", action="store_true", help="each measurement on stderr as it ends")
    args = ap.parse_args()
    global VERBOSE
    VERBOSE = args.verbose
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench.toml"
        # absolute paths: a sweep file resolves relative ones from its own folder
        fmus = "\n".join(f'{role} = "{p.resolve()}"' for role, p in default_fmus().items())
        path.write_text(SWEEP.format(runs=args.runs, fmus=fmus))
        tasks = make_tasks(load_sweep_file(path))
    n = len(tasks)
    load_before = os.getloadavg()[0]
    m = {key: Measure(label) for key, label in (
        ("master", "plain closed loop: `Master(config).run()`, new instances, no metrics"),
        ("master_kept", "plain closed loop on kept instances: `run(session=...)`, no metrics"),
        ("plain_fresh", "plain loop of `run_fresh` (new instances + metrics: the worker before)"),
        ("plain_kept", "plain loop of `run_one` (kept instances + metrics: the worker now)"),
        ("dask1_fresh", "Dask, 1 worker, `run_fresh` (before)"),
        ("dask1_kept", "Dask, 1 worker, `run_one` (now)"),
        ("dask2_kept", "Dask, 2 workers, `run_one`"),
        ("pair", "two plain loops of `run_one` in two processes, no Dask"))}
    reference = None
    session = Session()
    plain_master_loop(tasks[:1])             # imports, the FMUs' own modules: not part of any figure
    run_one(tasks[0])
    for _ in range(args.repeat):
        before = cpu_of_others()
        seconds, cpu = plain_master_loop(tasks)
        m["master"].record(seconds, before, cpu_per_run=cpu)
        before = cpu_of_others()
        seconds, cpu = plain_master_loop(tasks, session)
        m["master_kept"].record(seconds, before, cpu_per_run=cpu)
        for key, worker in (("dask1_fresh", run_fresh), ("dask1_kept", run_one)):
            before = cpu_of_others()
            cpu_meter = WorkerCpu(n)
            run = execute(tasks, workers=1, worker=worker, on_row=cpu_meter)
            m[key].record(run.run_s, before, run.rows, run.startup_s, cpu_meter.per_run)
            reference = reference or strip(run.rows)
            assert strip(run.rows) == reference, f"{key}: results differ"
        for key, worker in (("plain_fresh", run_fresh), ("plain_kept", run_one)):
            before = cpu_of_others()
            t, c = time.perf_counter(), time.process_time()
            rows = run_plain(tasks, worker=worker)
            m[key].record(time.perf_counter() - t, before, rows, cpu_per_run=(time.process_time() - c) / n)
            assert strip(rows) == reference, f"{key}: results differ"
        if not args.no_two:
            before = cpu_of_others()
            run = execute(tasks, workers=2)
            m["dask2_kept"].record(run.run_s, before, run.rows, run.startup_s)
            assert strip(run.rows) == reference, "2 workers: results differ"
            before = cpu_of_others()
            elapsed, rows = two_plain_processes(tasks)
            m["pair"].record(elapsed, before, rows)
            assert strip(rows) == reference, "two processes: results differ"
    complete = sum(r.status == "complete" for r in reference)
    print(f"sweep of {n} runs (fast III, 1 repetition, 1800 steps each; {complete} complete), "
          f"median of {args.repeat}")
    print("| what | runs/s | time [s] | master time per run [ms] | CPU per run [ms] "
          "| CPU of other processes + steal meanwhile [s] |")
    print("|---|---|---|---|---|---|")
    for measure in m.values():
        if measure.seconds:
            print(measure.line(n))
    session.close()
    plain, kept = m["master"].rate(n), m["master_kept"].rate(n)
    print(f"1 Dask worker / plain closed loop, same run length: {m['dask1_kept'].rate(n) / plain:.2f}x with kept "
          f"instances, {m['dask1_fresh'].rate(n) / plain:.2f}x with new instances per run (target >= 0.85x); "
          f"against the plain closed loop on kept instances: {m['dask1_kept'].rate(n) / kept:.2f}x and "
          f"{m['dask1_fresh'].rate(n) / kept:.2f}x")
    print(f"the same from the CPU seconds per run (independent of the others' load): "
          f"{m['dask1_kept'].cpu_rate() / m['master'].cpu_rate():.2f}x and "
          f"{m['dask1_fresh'].cpu_rate() / m['master'].cpu_rate():.2f}x; against kept instances "
          f"{m['dask1_kept'].cpu_rate() / m['master_kept'].cpu_rate():.2f}x and "
          f"{m['dask1_fresh'].cpu_rate() / m['master_kept'].cpu_rate():.2f}x")
    print(f"kept instances over new ones: {m['plain_kept'].rate(n) / m['plain_fresh'].rate(n):.2f}x in a plain "
          f"loop, {m['dask1_kept'].rate(n) / m['dask1_fresh'].rate(n):.2f}x on 1 Dask worker")
    print(f"Dask overhead per run (1 worker - plain loop of the same worker function): "
          f"{1e3 * (1 / m['dask1_kept'].rate(n) - 1 / m['plain_kept'].rate(n)):.1f} ms")
    if not args.no_two:
        t1, t2 = statistics.median(m["dask1_kept"].seconds), statistics.median(m["dask2_kept"].seconds)
        s1, s2 = statistics.median(m["dask1_kept"].startup), statistics.median(m["dask2_kept"].startup)
        pair = statistics.median(m["pair"].seconds)
        one = statistics.median(m["plain_kept"].seconds)
        print(f"speed-up 2 workers / 1 worker: {t1 / t2:.2f}x (runs only), {(t1 + s1) / (t2 + s2):.2f}x (with "
              f"cluster start); target >= 1.8x. Two plain processes reach {one / pair:.2f}x over one: Dask's 2 "
              f"workers get {100 * pair / t2:.0f} % of that")
    print("per-run results identical in every measurement")
    print(f"1-minute load average: {load_before:.2f} before, {os.getloadavg()[0]:.2f} after "
          f"(other processes on the {os.cpu_count()} cores distort the figures)")


if __name__ == "__main__":
    main()
