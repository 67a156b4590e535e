"""Endurance: a 1-hour simulated run (360 000 steps of 0.01 s) of the closed loop.

Fast Scenario III repeated 200 times (200 x 18 s = 3600 s).  The master streams its rows
to a sink in windows of 3600 steps (here a sink that keeps running maxima and drops the
rows, as a long monitoring run would; ``--csv FILE`` streams them to disk instead).
Prints the resident-memory growth from the first window to the end and the per-step
cost of the first and the last 10 % of the run.

Run:  .venv/bin/python bench/bench_endurance.py [--hours 1] [--csv FILE]
"""
import argparse
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from orchestration.cosim.master import Master  # noqa: E402
from orchestration.cosim.observers import RowSink  # noqa: E402
from orchestration.crane.scenarios import paper_case  # noqa: E402
from orchestration.store.folder import CsvSink  # noqa: E402

WINDOW = 3600


def rss_mb() -> float:
    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE") / 2 ** 20


class Monitor:
    """Running maxima of the swing; wall clock and memory at every window."""

    def __init__(self, forward=None):
        self.marks = []          # (steps so far, wall time, rss MB)
        self.peak_swing = 0.0
        self.forward = forward

    def __call__(self, first, columns, data):
        if self.forward is not None:
            self.forward(first, columns, data)
        cols = [columns.index("plant.theta_x"), columns.index("plant.theta_y")]
        self.peak_swing = max(self.peak_swing, float(np.abs(data[:, cols]).max()))
        self.marks.append((first + data.shape[0], time.perf_counter(), rss_mb()))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--hours", type=float, default=1.0)
    parser.add_argument("--csv", help="stream every row into this CSV as well")
    args = parser.parse_args()
    cycles = int(round(args.hours * 3600 / 18))
    cfg = paper_case("fast", "III")
    cfg.parameters.setdefault("planner", {})["repetitions"] = cycles
    cfg.stop_when, cfg.stop_time = None, cycles * 18.0
    csv = CsvSink(args.csv, cfg.step_size) if args.csv else None
    monitor = Monitor(csv)
    start = time.perf_counter()
    results = Master(cfg).run([RowSink(monitor, window=WINDOW)])
    wall = time.perf_counter() - start
    if csv is not None:
        csv.finish()
    marks = monitor.marks
    steps = np.array([m[0] for m in marks], float)
    walls = np.array([m[1] for m in marks])
    per_step = np.diff(walls) / np.diff(steps) * 1e6          # us per step in each window
    tenth = max(1, len(per_step) // 10)
    first, last = per_step[:tenth].mean(), per_step[-tenth:].mean()
    growth = marks[-1][2] - marks[0][2]
    print(f"{results.steps} steps ({results.steps * cfg.step_size:.0f} s simulated) in {wall:.1f} s wall "
          f"({results.steps * cfg.step_size / wall:.0f}x real time), peak swing {np.degrees(monitor.peak_swing):.2f} deg")
    print(f"  per step: first 10 % {first:.1f} us, last 10 % {last:.1f} us ({100 * (last / first - 1):+.1f} %)")
    print(f"  resident memory: {marks[0][2]:.1f} MB after the first window, {marks[-1][2]:.1f} MB at the end "
          f"(growth {growth:+.2f} MB)")


if __name__ == "__main__":
    main()
