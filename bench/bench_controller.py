"""Benchmark of the CraneController FMU: microseconds per doStep through fmpy.

Prints the median cost of one 0.01 s communication step (doStep alone, and with the
setReal of the 14 inputs and getReal of the outputs that a master does) over >= 5000
steps of a moving, swinging crane, plus the cost of one sample of the pure core.

Run:  .venv/bin/python bench/bench_controller.py [--fmu fmus/CraneController.fmu] [--steps 6000]
"""
import argparse
import math
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from controller_fmu.model import ControllerModel, ControllerParameters  # noqa: E402
from controller_fmu.variables import INPUTS  # noqa: E402
from orchestration.fmu import FmuInstance  # noqa: E402

H = 0.01


def inputs_at(k):
    """Inputs of a crane travelling at 0.2 m/s with a swinging load, in INPUTS order."""
    t = k * H
    v = {
        "x_meas": 0.2 * t, "y_meas": 0.1 * t, "l_meas": 0.4 + 0.05 * math.sin(0.3 * t),
        "theta_x_meas": 0.03 * math.sin(7.0 * t), "theta_y_meas": 0.02 * math.cos(7.0 * t),
        "x_ref": 0.2 * t + 1e-3, "v_x_ref": 0.2, "y_ref": 0.1 * t, "v_y_ref": 0.1,
        "l_ref": 0.4 + 0.05 * math.sin(0.3 * t), "v_l_ref": 0.015 * math.cos(0.3 * t),
        "a_x_cmd": 0.1 * math.sin(t), "a_y_cmd": -0.1 * math.sin(t), "a_l_cmd": -0.0045 * math.sin(0.3 * t),
    }
    return [v[name] for name in INPUTS]


def time_fmu(path, n):
    inst = FmuInstance(path, "bench")
    inst.initialize()
    fmu = inst.fmu
    in_vrs = [inst.vr(name) for name in INPUTS]
    out_vrs = [v.valueReference for v in inst.md.modelVariables if v.causality == "output"]
    rows = [inputs_at(k) for k in range(n)]
    step_only, full = [], []
    clock = time.perf_counter
    for k, row in enumerate(rows):
        t = k * H
        t0 = clock()
        fmu.setReal(in_vrs, row)
        t1 = clock()
        fmu.doStep(t, H)
        t2 = clock()
        fmu.getReal(out_vrs)
        t3 = clock()
        step_only.append(t2 - t1)
        full.append(t3 - t0)
    errors = inst.errors()
    inst.close()
    if errors:
        raise SystemExit(f"the controller refused a step: {errors[0]}")
    return statistics.median(step_only) * 1e6, statistics.median(full) * 1e6, len(out_vrs)


def time_core(n):
    model = ControllerModel(ControllerParameters.paper())
    rows = [inputs_at(k) for k in range(n)]
    costs = []
    clock = time.perf_counter
    for row in rows:
        t0 = clock()
        model.step(H, row)
        costs.append(clock() - t0)
    return statistics.median(costs) * 1e6


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--fmu", default=None, help="an existing CraneController.fmu (default: build one)")
    parser.add_argument("--steps", type=int, default=6000)
    args = parser.parse_args()
    n = max(args.steps, 5000)
    with tempfile.TemporaryDirectory(prefix="bench_controller_") as tmp:
        path = args.fmu
        if path is None:
            from orchestration.build import RECIPES, build_fmu
            path = build_fmu(RECIPES["controller"], Path(tmp))
        step, full, n_out = time_fmu(path, n)
    core = time_core(n)
    print(f"CraneController doStep (median of {n}, fmpy):          {step:6.1f} us per 0.01 s step")
    print(f"  with setReal({len(INPUTS)} inputs) + getReal({n_out} outputs):      {full:6.1f} us")
    print(f"  pure core, one sample (ControllerModel.step):         {core:6.1f} us")


if __name__ == "__main__":
    main()
