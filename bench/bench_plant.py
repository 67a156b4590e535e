"""Benchmark of the CranePlant FMU: microseconds per doStep through fmpy, and accuracy.

Prints the median cost of one 0.01 s communication step (doStep alone, and with the
set/get of the contract's inputs and outputs that a master does), over >= 5000 steps of
a closed-loop-like voltage profile with friction on, and the error of the accuracy test
(friction off, steps and ramps on all three axes for 10 s) against scipy DOP853.

Run:  .venv/bin/python bench/bench_plant.py [--fmu fmus/CranePlant.fmu]
"""
import argparse
import math
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from orchestration.fmu import FmuInstance  # noqa: E402
from tests.plant.profiles import accuracy_profile  # noqa: E402

H = 0.01


def time_steps(path, n=6000):
    inst = FmuInstance(path, "bench")
    inst.initialize()
    fmu = inst.fmu
    u_vrs = [inst.vr(n_) for n_ in ("u_x", "u_y", "u_l", "f_wind_x", "f_wind_y")]
    out_vrs = [v.valueReference for v in inst.md.modelVariables if v.causality == "output"]
    step_only, full = [], []
    for k in range(n):
        t = k * H
        u = [6.0 * math.sin(0.7 * t), 5.0 * math.cos(0.5 * t), -0.98 + 0.5 * math.sin(t), 0.0, 0.0]
        t0 = time.perf_counter()
        fmu.setReal(u_vrs, u)
        t1 = time.perf_counter()
        fmu.doStep(t, H)
        t2 = time.perf_counter()
        fmu.getReal(out_vrs)
        t3 = time.perf_counter()
        step_only.append(t2 - t1)
        full.append(t3 - t0)
    inst.close()
    return statistics.median(step_only) * 1e6, statistics.median(full) * 1e6, len(out_vrs)


def accuracy(path):
    from tests.plant.test_accuracy import run_fmu_and_reference

    fmu, ref = run_fmu_and_reference(path)
    err = abs(fmu - ref).max(axis=0)
    return err[:3].max(), err[3:5].max()


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--fmu", default=str(ROOT / "fmus" / "CranePlant.fmu"))
    args = parser.parse_args()
    step, full, n_out = time_steps(args.fmu)
    print(f"CranePlant doStep (median of 6000, fmpy):      {step:6.1f} us per 0.01 s step")
    print(f"  with setReal(5 inputs) + getReal({n_out} outputs):  {full:6.1f} us")
    pos, ang = accuracy(args.fmu)
    print(f"accuracy vs solve_ivp DOP853 (rtol 1e-10), 10 s: max |dx,dy,dl| = {pos:.2e} m, "
          f"max |dtheta| = {ang:.2e} rad")


if __name__ == "__main__":
    main()
