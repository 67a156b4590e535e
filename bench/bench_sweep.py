"""Sweep throughput on Dask: a 200-run sweep on 1 and on 2 workers against a plain loop.

The sweep: fast Scenario III with one repetition (two transitions, 18 s simulated, 1800
steps), load mass 0.2-2 kg, friction +-50 %, motor constants +-10 %, encoder noise 0-2 counts.
The same tasks run

- in a plain loop in this process (``orchestration.sweep.run_plain``: Master + metrics per run),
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
    for _ in range(args.repeat):
        t = time.perf_counter()
        rows = run_plain(tasks)
        plain.append(time.perf_counter() - t)
        reference = strip(rows)
        for workers, store in ((1, one), (2, two)):
            run = execute(tasks, workers=workers)
            assert strip(run.rows) == reference, f"results on {workers} worker(s) differ from the plain loop"
            store.append(run)
    complete = sum(r["status"] == "complete" for r in reference)
    t_plain = statistics.median(plain)
    t1 = statistics.median(r.run_s for r in one)
    t2 = statistics.median(r.run_s for r in two)
    s1 = statistics.median(r.startup_s for r in one)
    s2 = statistics.median(r.startup_s for r in two)
    per_run = statistics.median(r["wall_time_s"] for r in rows if r.get("wall_time_s") is not None)
    print(f"sweep of {n} runs (fast III, 1 repetition, 1800 steps each; {complete} complete), "
          f"median of {args.repeat}")
    print(f"| what | runs/s | time [s] |")
    print(f"|---|---|---|")
    print(f"| plain loop, this process | {n / t_plain:.2f} | {t_plain:.1f} |")
    print(f"| Dask, 1 worker | {n / t1:.2f} | {t1:.1f} (+ {s1:.1f} cluster start) |")
    print(f"| Dask, 2 workers | {n / t2:.2f} | {t2:.1f} (+ {s2:.1f} cluster start) |")
    print(f"speed-up 2 workers / 1 worker: {t1 / t2:.2f}x (runs only), "
          f"{(t1 + s1) / (t2 + s2):.2f}x (with cluster start); target >= 1.8x")
    print(f"Dask overhead per run (1 worker - plain loop): {1e3 * (t1 - t_plain) / n:.1f} ms "
          f"({100 * (t1 - t_plain) / t_plain:.1f} % of a run; a run's own master time: {1e3 * per_run:.0f} ms)")
    print("per-run results identical in the plain loop, on 1 and on 2 workers")
    print(f"1-minute load average: {load_before:.2f} before, {os.getloadavg()[0]:.2f} after "
          f"(other processes on the {os.cpu_count()} cores distort the figures)")


if __name__ == "__main__":
    main()
