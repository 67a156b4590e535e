"""Sweep throughput on Dask: a 200-run sweep on 1 and on 2 workers against a plain loop.

The sweep: fast Scenario III with one repetition (two transitions, 18 s simulated, 1800
steps), load mass 0.2-2 kg, friction +-50 %, motor constants +-10 %, encoder noise 0-2 counts.
The same tasks run

- in a plain loop in this process (``orchestration.sweep.run_plain``: Master + metrics per run),
- in two plain loops in two processes, half of the tasks each (no Dask: the machine's own
  ceiling for two CPU-bound processes),
- on a LocalCluster of 1 worker process, and of 2 (``orchestration.sweep.execute``).

Reported: runs per second, the speed-up of 2 workers over 1, the start-up of a cluster
(processes, imports) apart from the runs, and the per-run overhead of Dask: (time on 1 worker -
plain loop) / runs.  Per-run results are checked equal across the three (timing aside).

Run:  .venv/bin/python bench/bench_sweep.py [--runs 200] [--repeat 1]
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

from orchestration.scenarios import default_fmus  # noqa: E402
from orchestration.sweep import TIMING_COLUMNS, execute, load_sweep_file, make_tasks, run_plain  # noqa: E402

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
    from orchestration import master, metrics  # noqa: F401


def two_plain_processes(tasks) -> float:
    """Seconds for two plain loops in two processes (no Dask), each half of the tasks: what this
    machine gives two CPU-bound processes at best (start-up excluded)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        list(pool.map(_warm, range(2)))
        t = time.perf_counter()
        halves = list(pool.map(run_plain, (tasks[0::2], tasks[1::2])))
        elapsed = time.perf_counter() - t
    assert len(halves[0]) + len(halves[1]) == len(tasks)
    return elapsed, halves[0] + halves[1]


def strip(rows):
    return [{k: v for k, v in r.items() if k not in TIMING_COLUMNS} for r in rows]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--repeat", type=int, default=1, help="repeat each measurement, report medians")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench.toml"
        fmus = "\n".join(f'{role} = "{p}"' for role, p in default_fmus().items())
        path.write_text(SWEEP.format(runs=args.runs, fmus=fmus))
        tasks = make_tasks(load_sweep_file(path))
    n = len(tasks)
    load_before = os.getloadavg()[0]
    plain, one, two = [], [], []
    reference = None
    others = {"plain": [], "pair": [], 1: [], 2: []}
    pair = []
    master_ms = {"plain": [], "pair": [], 1: [], 2: []}
    for _ in range(args.repeat):
        before = cpu_of_others()
        t = time.perf_counter()
        rows = run_plain(tasks)
        plain.append(time.perf_counter() - t)
        others["plain"].append(others_since(before))
        master_ms["plain"].append(1e3 * statistics.mean(r["wall_time_s"] for r in rows))
        reference = strip(rows)
        before = cpu_of_others()
        elapsed, pair_rows = two_plain_processes(tasks)
        pair.append(elapsed)
        master_ms["pair"].append(1e3 * statistics.mean(r["wall_time_s"] for r in pair_rows))
        others["pair"].append(others_since(before))
        for workers, store in ((1, one), (2, two)):
            before = cpu_of_others()
            run = execute(tasks, workers=workers)
            others[workers].append(others_since(before))
            master_ms[workers].append(1e3 * statistics.mean(r["wall_time_s"] for r in run.rows))
            assert strip(run.rows) == reference, f"results on {workers} worker(s) differ from the plain loop"
            store.append(run)
    complete = sum(r["status"] == "complete" for r in reference)
    t_plain = statistics.median(plain)
    t1 = statistics.median(r.run_s for r in one)
    t2 = statistics.median(r.run_s for r in two)
    s1 = statistics.median(r.startup_s for r in one)
    s2 = statistics.median(r.startup_s for r in two)
    print(f"sweep of {n} runs (fast III, 1 repetition, 1800 steps each; {complete} complete), "
          f"median of {args.repeat}")
    med = statistics.median
    print("| what | runs/s | time [s] | master time per run [ms] | CPU of other processes + steal meanwhile [s] |")
    print("|---|---|---|---|---|")
    print(f"| plain loop, this process | {n / t_plain:.2f} | {t_plain:.1f} | {med(master_ms['plain']):.0f} "
          f"| {med(others['plain']):.1f} |")
    t_pair = statistics.median(pair)
    print(f"| two plain loops in two processes, no Dask | {n / t_pair:.2f} | {t_pair:.1f} | {med(master_ms['pair']):.0f} | "
          f"{med(others['pair']):.1f} |")
    print(f"| Dask, 1 worker | {n / t1:.2f} | {t1:.1f} (+ {s1:.1f} cluster start) | {med(master_ms[1]):.0f} "
          f"| {med(others[1]):.1f} |")
    print(f"| Dask, 2 workers | {n / t2:.2f} | {t2:.1f} (+ {s2:.1f} cluster start) | {med(master_ms[2]):.0f} "
          f"| {med(others[2]):.1f} |")
    print(f"speed-up 2 workers / 1 worker: {t1 / t2:.2f}x (runs only), "
          f"{(t1 + s1) / (t2 + s2):.2f}x (with cluster start); target >= 1.8x. Two plain processes reach "
          f"{t_plain / t_pair:.2f}x over one: Dask's 2 workers get {100 * t_pair / t2:.0f} % of that")
    print(f"Dask overhead per run (1 worker - plain loop): {1e3 * (t1 - t_plain) / n:.1f} ms "
          f"({100 * (t1 - t_plain) / t_plain:.1f} %), of which the run itself is slower in the worker by "
          f"{med(master_ms[1]) - med(master_ms['plain']):.1f} ms")
    print("per-run results identical in the plain loop, on 1 and on 2 workers")
    print(f"1-minute load average: {load_before:.2f} before, {os.getloadavg()[0]:.2f} after "
          f"(other processes on the {os.cpu_count()} cores distort the figures)")


if __name__ == "__main__":
    main()
