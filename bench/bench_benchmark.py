"""Wall time of the anti-sway benchmark (``crane benchmark``) on 1 and on 2 Dask workers.

The whole command for one trajectory: start-up (every strategy's system built and initialized
once), the table (the ten strategies on the paper's experiment, in this process) and the
robustness curves (mass, gust and, with a plant that has it, l_hook: ``points`` values times
ten strategies, one repetition each) on a LocalCluster of 1 worker process, then of 2.  The
table runs in the driver either way, so only the robustness part can gain from a second
worker.  The outputs of the two runs are compared: the table and the robustness CSV must be
identical.

Run:  .venv/bin/python bench/bench_benchmark.py [--trajectory fast] [--points 6] [--fmu-dir fmus]
"""
import argparse
import sys
import tempfile
import time
from pathlib import Path
from typing import Optional

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from orchestration.crane.fmus import fmu_dir, fmu_paths  # noqa: E402
from orchestration.studies.benchmark import FMU_KEYS, run_benchmark  # noqa: E402


def main(argv: Optional[list[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trajectory", choices=("fast", "slow"), default="fast")
    parser.add_argument("--points", type=int, default=6)
    parser.add_argument("--fmu-dir", default=str(fmu_dir()))
    args = parser.parse_args(argv)
    fmus = fmu_paths(FMU_KEYS, Path(args.fmu_dir))
    results = {}
    with tempfile.TemporaryDirectory(prefix="bench_benchmark_") as tmp:
        for workers in (1, 2):
            out = Path(tmp) / f"w{workers}"
            started = time.perf_counter()
            run = run_benchmark(args.trajectory, fmus=fmus, out=out, workers=workers, points=args.points)
            wall = time.perf_counter() - started
            results[workers] = (wall, run, {p.name: p.read_bytes() for p in out.glob("*.csv")})
            print(f"{args.trajectory}, {workers} worker{'s' if workers > 1 else ''}: {wall:6.1f} s in all "
                  f"(table of {len(run.table)} strategies {run.table_s:5.1f} s in this process, "
                  f"{len(run.robustness)} robustness runs {run.robustness_s:5.1f} s on Dask of which "
                  f"{run.cluster_startup_s:.1f} s the cluster's start, the rest validation and figures)", flush=True)
    (w1, r1, f1), (w2, r2, f2) = results[1], results[2]
    print(f"speed-up of 2 workers: {w1 / w2:.2f}x in all, {r1.robustness_s / r2.robustness_s:.2f}x on the "
          f"robustness runs")
    same = f1 == f2
    print(f"outputs identical on 1 and 2 workers: {same}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
