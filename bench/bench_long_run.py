"""Memory of a long run through the recorder: a 10^6-step run against a 5400-step one.

Fast Scenario III repeated (the planner's ``repetitions`` raised to cover the stop time, and the
stop time set instead of the planner's ``finished``) runs through
``orchestration.store.recorder.Recorder`` as the master's sink, in windows of 4096 steps: every row
is written to the CSV (output interval = one step, every column, ``%.17g``), the metrics are
computed from the stream and the decimated copy for the figures is kept.  Each run is measured
in a fresh subprocess: its peak resident memory (``ru_maxrss``) at the end, after the metrics
and the figure copy.  The claim: the 10^6-step run stays within 50 MB of the 5400-step run.

Run:  .venv/bin/python bench/bench_long_run.py [--steps 1000000] [--base 5400] [--keep DIR]

``child --steps N --out DIR [--fmus JSON] [--output-interval S]`` is one measurement; it prints
one JSON line (used by this script and by tests/orchestration/test_recorder.py).
"""
import argparse
import json
import math
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

WINDOW = 4096
CYCLE_S = 18.0          # one forward-dwell-return-dwell cycle of the fast trajectory


def child(steps: int, out: Path, fmus=None, output_interval=None) -> dict:
    """One run of ``steps`` steps into ``out``; what it cost."""
    from orchestration.cosim.master import Master
    from orchestration.crane.scenarios import paper_case
    from orchestration.store.recorder import Recorder, recorded_columns

    cfg = paper_case("fast", "III", fmus={k: Path(v) for k, v in (fmus or {}).items()})
    cfg.stop_when = None
    cfg.stop_time = steps * cfg.step_size
    cfg.parameters = {"planner": {"repetitions": int(math.ceil(cfg.stop_time / CYCLE_S)) + 1}}
    out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    master = Master(cfg)
    recorder = Recorder(out / "results.csv", cfg.step_size, cfg.start_time,
                        output_interval=cfg.step_size if output_interval is None else output_interval, window=WINDOW)
    recorder.check(recorded_columns(master))
    try:
        results = master.run([recorder])
    except BaseException:
        recorder.abandon(None)
        raise
    csv = recorder.finish()
    metrics = recorder.metrics(results)
    figure = recorder.figure_results(results)
    wall = time.perf_counter() - started
    return {"steps": results.steps, "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
            "wall_s": wall, "csv_bytes": csv.stat().st_size, "csv_rows": recorder.rows_written,
            "figure_rows": int(figure.data.shape[0]), "decimated": figure.meta.get("decimated"),
            "transitions": len(metrics.get("transitions", [])), "peak_swing_deg": metrics.get("peak_swing_deg")}


def measure(steps: int, out: Path, fmus=None, output_interval=None) -> dict:
    """``child`` in a fresh interpreter."""
    command = [sys.executable, str(Path(__file__).resolve()), "child", "--steps", str(steps), "--out", str(out)]
    if fmus:
        command += ["--fmus", json.dumps({k: str(v) for k, v in fmus.items()})]
    if output_interval is not None:
        command += ["--output-interval", repr(output_interval)]
    done = subprocess.run(command, capture_output=True, text=True, check=False)
    if done.returncode:
        raise RuntimeError(f"the run of {steps} steps failed:\n{done.stderr}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command")
    one = sub.add_parser("child")
    one.add_argument("--steps", type=int, required=True)
    one.add_argument("--out", type=Path, required=True)
    one.add_argument("--fmus", default=None, help="JSON {role: path}")
    one.add_argument("--output-interval", type=float, default=None)
    parser.add_argument("--steps", type=int, default=1_000_000)
    parser.add_argument("--base", type=int, default=5400)
    parser.add_argument("--keep", type=Path, default=None, help="leave the CSVs in this folder")
    args = parser.parse_args()
    if args.command == "child":
        fmus = json.loads(args.fmus) if args.fmus else None
        print(json.dumps(child(args.steps, args.out, fmus, args.output_interval)))
        return
    folder = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="bench_long_run_"))
    try:
        base = measure(args.base, folder / f"run-{args.base}")
        long = measure(args.steps, folder / f"run-{args.steps}")
    finally:
        if args.keep is None:
            shutil.rmtree(folder, ignore_errors=True)
    for r in (base, long):
        print(f"{r['steps']:>9} steps: peak RSS {r['peak_rss_mb']:7.1f} MB, wall {r['wall_s']:7.1f} s "
              f"({1e6 * r['wall_s'] / r['steps']:.0f} us per step), CSV {r['csv_bytes'] / 2 ** 20:8.1f} MB "
              f"({r['csv_rows']} rows), figure copy {r['figure_rows']} rows {r['decimated'] or ''}, "
              f"{r['transitions']} transitions")
    difference = long["peak_rss_mb"] - base["peak_rss_mb"]
    print(f"difference: {difference:+.1f} MB (bound: 50 MB) -> {'ok' if difference <= 50 else 'EXCEEDED'}")


if __name__ == "__main__":
    main()
