"""Time to draw a run's nine figures against the time the run took to step.

    .venv/bin/python bench/bench_figures.py [--fmus DIR] [--hours 1] [--no-long] [--repeat 3] [--workers N]

Fast Scenario III (54 s, 5400 steps) runs through the recorder as ``crane run`` does (a CSV of
every step, the metrics, the copy for the figures), then ``orchestration.viz.plots.figures``
draws the nine PNGs from that copy (in ``--workers`` forked processes side by side, by default one
per core; ``--workers 1`` draws them in this process); the same for a run of ``--hours`` (the
planner's moves, then at rest until the stop time; its copy, of at most 8 000 rows, keeps every
step of the moves and each steady block's extremes).  Each is
timed by the wall clock and by the CPU time of the process and its workers, the best of
``--repeat`` drawings; the stepping time is the master's ``wall_time``.  The targets: the figures of the 54 s run within the run's own stepping
time, those of the long run within three times its stepping time.
"""
from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path
from typing import Optional

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from orchestration.cosim.master import Master  # noqa: E402
from orchestration.crane.fmus import fmu_paths  # noqa: E402
from orchestration.crane.scenarios import ROLES, paper_case  # noqa: E402
from orchestration.store.recorder import Recorder  # noqa: E402
from orchestration.viz import parallel, plots  # noqa: E402

#: the figures' time at most, in stepping times: the 54 s run's, the long run's
TARGETS = {"short": 1.0, "long": 3.0}


def _cpu() -> float:
    """CPU time [s] of this process and of its children that have ended (the figures' workers)."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def measure(cfg, out: Path, repeat: int, workers: Optional[int] = None) -> dict:
    """Step ``cfg`` through a recorder into ``out``, then draw its figures ``repeat`` times."""
    out.mkdir(parents=True, exist_ok=True)
    rec = Recorder(out / "results.csv", cfg.step_size)
    cpu = time.process_time()
    run = Master(cfg).run([rec])
    stepping_cpu = time.process_time() - cpu
    rec.finish()
    shown = rec.figure_results(run)
    walls, cpus = [], []
    for _ in range(repeat):
        wall, cpu = time.perf_counter(), _cpu()
        staged, omitted = plots.figures(shown, out, title="(bench)", workers=workers)
        walls.append(time.perf_counter() - wall)
        cpus.append(_cpu() - cpu)
        for tmp in staged.values():
            tmp.unlink()
    assert not omitted and len(staged) == 9
    return {"steps": run.steps, "stepping": run.wall_time, "stepping_cpu": stepping_cpu, "rows": shown.data.shape[0],
            "every": shown.meta.get("decimated", {}).get("every", 1), "wall": min(walls), "cpu": min(cpus)}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--fmus", help="folder of the built FMUs (default ./fmus)")
    p.add_argument("--hours", type=float, default=1.0, help="length of the long run (default 1)")
    p.add_argument("--no-long", action="store_true", help="the 54 s run only")
    p.add_argument("--repeat", type=int, default=3, help="drawings per run, the best counts (default 3)")
    p.add_argument("--workers", type=int, help="processes drawing the figures (default one per core; 1: here)")
    args = p.parse_args(argv)
    fmus = fmu_paths(ROLES, Path(args.fmus) if args.fmus else None)
    cfg = paper_case("fast", "III", fmus=fmus)
    runs = {"short": cfg}
    if not args.no_long:
        runs["long"] = replace(cfg, stop_time=3600.0 * args.hours, stop_when=None)
    tmp = Path(tempfile.mkdtemp(prefix="bench-figures-"))
    ok = True
    try:
        for kind, each in runs.items():
            m = measure(each, tmp / kind, args.repeat, args.workers)
            ratio = m["wall"] / m["stepping"]
            within = ratio <= TARGETS[kind]
            ok &= within
            rows = "every step" if m["every"] == 1 else f"every {m['every']}-th step"
            drawn = f"{parallel.worker_count(9, args.workers)} worker(s)"
            print(f"{kind}: {m['steps']} steps stepped in {m['stepping']:.2f} s wall ({m['stepping_cpu']:.2f} s CPU, "
                  f"with the recording); 9 figures from {m['rows']} rows ({rows}) by {drawn} in {m['wall']:.2f} s wall, "
                  f"{m['cpu']:.2f} s CPU: {ratio:.2f} x the stepping by the wall clock, "
                  f"{m['cpu'] / m['stepping_cpu']:.2f} x by CPU (target <= {TARGETS[kind]:g}) -> "
                  f"{'ok' if within else 'over'}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print("within the targets" if ok else "over a target")
    return 0


if __name__ == "__main__":
    sys.exit(main())
