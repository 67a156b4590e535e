"""Render time and size of the animation of a run (default: fast Scenario III, 54 s at 25 fps).

    .venv/bin/python bench/bench_animate.py [RUN_DIR] [--fps 25] [--speed 1.0] [--out FILE]

Without RUN_DIR it runs fast III into a temporary folder first (that run is not timed).
Prints the frames, the render time (the whole ``animate`` call, reading the CSV included),
the time per frame and the file size; the targets are < 60 s and < 15 MB on two cores.
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from orchestration.viz import animate  # noqa: E402

TIME_LIMIT_S = 60.0
SIZE_LIMIT_MB = 15.0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run_dir", nargs="?", help="a run folder (default: run fast III into a temporary one)")
    p.add_argument("--fps", type=float, default=25.0)
    p.add_argument("--speed", type=float, default=1.0)
    p.add_argument("--out", help="output file (.gif or .mp4; default: the run folder's animation.gif)")
    args = p.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        run_dir = Path(args.run_dir) if args.run_dir else Path(tmp) / "fast-III"
        if not args.run_dir:
            crane = Path(sys.executable).with_name("crane")
            subprocess.run([str(crane), "run", "--trajectory", "fast", "--scenario", "III", "--no-figures",
                            "--out", str(run_dir)], check=True, stdout=subprocess.DEVNULL)
        frames = []
        start = time.perf_counter()
        path = animate(run_dir, out=args.out, speed=args.speed, fps=args.fps,
                       progress=lambda i, n: frames.append((i, n)))
        elapsed = time.perf_counter() - start
        size_mb = path.stat().st_size / 1e6
        n = frames[-1][1] if frames else 0
        print(f"animation: {path.name}, {n} frames at {args.fps:g} fps, speed {args.speed:g}")
        per_frame = 1e3 * elapsed / max(n, 1)
        print(f"render time: {elapsed:.1f} s ({per_frame:.1f} ms per frame; limit {TIME_LIMIT_S:g} s)")
        print(f"file size: {size_mb:.2f} MB (limit {SIZE_LIMIT_MB:g} MB)")
        ok = elapsed < TIME_LIMIT_S and size_mb < SIZE_LIMIT_MB
        print("within the limits" if ok else "OVER THE LIMITS")
        return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
