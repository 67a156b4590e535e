"""Pacing of a real-time run: fast Scenario III stepped against the wall clock.

At ``--factor 1`` the 5400 steps of fast III take 54 s of wall time.  The run is what ``crane
run --realtime`` does: the master with its recorder (the CSV streamed to a temporary file, the
metrics computed on the way, windows of ``--window`` steps), paced by
:class:`orchestration.cosim.pacing.Pacer`.  Prints the late steps, the max and p99 lateness, the
mean load and the load average of the machine while it ran (the figures are only meaningful on
an idle machine).

Run:  .venv/bin/python bench/bench_realtime.py                       # 54 s
      .venv/bin/python bench/bench_realtime.py --factor 10 --steps 1000   # a 1 s check
"""
import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from orchestration.cosim.errors import SimulationError  # noqa: E402
from orchestration.cosim.master import Master  # noqa: E402
from orchestration.cosim.pacing import WINDOW, Pacer  # noqa: E402
from orchestration.crane.scenarios import paper_case  # noqa: E402
from orchestration.store.recorder import Recorder  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--factor", type=float, default=1.0, help="real-time factor (default 1)")
    parser.add_argument("--steps", type=int, default=5400, help="steps of 0.01 s (default 5400: all of fast III)")
    parser.add_argument("--window", type=int, default=WINDOW, help="steps per window handed to the recorder "
                        f"(default {WINDOW}, as crane run --realtime; an unpaced run uses 4096)")
    parser.add_argument("--strict", action="store_true", help="stop at the first late step")
    parser.add_argument("--fifo", action="store_true", help="run under SCHED_FIFO priority 10 (needs the "
                        "privilege): what a real-time priority buys on a loaded machine")
    args = parser.parse_args()
    if args.fifo:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(10))
    cfg = paper_case("fast", "III")
    cfg.stop_when, cfg.stop_time = None, cfg.start_time + args.steps * cfg.step_size
    pacer = Pacer(args.factor, cfg.step_size, strict=args.strict, t0=cfg.start_time, window=args.window)
    print(f"fast Scenario III, {args.steps} steps of {cfg.step_size} s at {args.factor:g}x real time "
          f"({args.steps * cfg.step_size / args.factor:.1f} s of wall time), window {args.window}"
          f"{', SCHED_FIFO' if args.fifo else ''} ...", flush=True)
    load_before = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        recorder = Recorder(Path(tmp) / "results.csv", cfg.step_size, cfg.start_time)
        master = Master(cfg)
        started = time.perf_counter()
        try:
            master.run([recorder, pacer])
            recorder.finish()
        except SimulationError as err:
            print(f"stopped: {err}")
            recorder.abandon(None)
        wall = time.perf_counter() - started
    r = pacer.report()
    print(f"  steps                {r['steps']}")
    print(f"  late steps           {r['late_steps']}" + (f" (first: step {r['first_late_step']}, worst overrun "
                                                          f"{r['max_overrun_ms']:.3f} ms)" if r["late_steps"] else ""))
    print(f"  lateness max         {r['max_lateness_ms']:.3f} ms")
    print(f"  lateness p99         {r['p99_lateness_ms']:.3f} ms")
    print(f"  lateness mean        {r['mean_lateness_ms']:.3f} ms")
    print(f"  load mean / max      {r['mean_load']:.3f} / {r['max_load']:.3f} of the {r['budget_ms']:g} ms budget")
    print(f"  measured factor      {r['measured_factor']}")
    print(f"  wall time            {wall:.2f} s (with start-up)")
    print(f"  load average         {load_before:.2f} before, {os.getloadavg()[0]:.2f} after "
          f"({os.cpu_count()} cores)")


if __name__ == "__main__":
    main()
