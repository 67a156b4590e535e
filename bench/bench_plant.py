"""Benchmark of the CranePlant FMU: microseconds per doStep through fmpy, where they go, and accuracy.

Prints medians over 6000 steps of a closed-loop-like voltage profile with friction on (the
drives stick and slip, the hoist mostly holds):

* the doStep of one 0.01 s communication step through fmpy, alone and with the set/get of the
  contract's inputs and outputs that a master does (setReal and getReal also on their own);
* the floor of that path: fmpy, the status shim and pythonfmu calling a doStep that does
  nothing (a trivial FMU with the same variables);
* the plant's core alone in Python (``set_inputs`` + ``step`` + ``outputs``, then ``step``
  on its own and one bare RK4 step), in a child process, so that ``--package`` can time the
  core of another checkout (before/after comparisons: pass its FMU with ``--fmu`` too);
* what is left of the doStep for the slave (cranefmi.slave.TableSlave and CranePlant) and the
  FMI call: doStep - floor - core;
* the error of the accuracy test (friction off, steps and ramps on all three axes for 10 s)
  against scipy DOP853.

Timings on a shared machine vary by several percent from run to run: compare figures of one run.
``--against OLD.fmu`` times an older plant FMU (built from another checkout, say) in the same
run: each FMU's doStep in child processes of its own (two plant FMUs in one process would share
one imported core), the children alternating, and prints both medians and their ratio.

Run:  .venv/bin/python bench/bench_plant.py [--fmu CranePlant.fmu] [--package DIR] [--against OLD.fmu]
      (default: an FMU built from this checkout into a temporary folder; DIR holds crane_plant_fmu)
"""
import argparse
import json
import math
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

# build_trivial imports pythonfmu's builder now, before an FMU is loaded: a loaded FMU puts its own
# copy of pythonfmu (without the binaries) first on sys.path (see orchestration/build/fmus.py)
from bench.bench_closed_loop import build_trivial  # noqa: E402
from orchestration.cosim.fmu import FmuInstance  # noqa: E402

H = 0.01
STEPS = 6000


def profile(k):
    """Inputs of step k: u_x, u_y, u_l [V], f_wind_x, f_wind_y [N]."""
    t = k * H
    return [6.0 * math.sin(0.7 * t), 5.0 * math.cos(0.5 * t), -0.98 + 0.5 * math.sin(t), 0.0, 0.0]


def time_steps(path, n=STEPS):
    """Medians [us] of setReal, doStep, getReal and their sum per step, and the number of outputs."""
    inst = FmuInstance(path, "bench")
    inst.initialize()
    fmu = inst.fmu
    u_vrs = [inst.vr(n_) for n_ in ("u_x", "u_y", "u_l", "f_wind_x", "f_wind_y")]
    out_vrs = [v.valueReference for v in inst.md.modelVariables if v.causality == "output"]
    setting, stepping, getting, full = [], [], [], []
    clock = time.perf_counter
    for k in range(n):
        u = profile(k)
        t0 = clock()
        fmu.setReal(u_vrs, u)
        t1 = clock()
        fmu.doStep(k * H, H)
        t2 = clock()
        fmu.getReal(out_vrs)
        t3 = clock()
        setting.append(t1 - t0)
        stepping.append(t2 - t1)
        getting.append(t3 - t2)
        full.append(t3 - t0)
    inst.close()
    med = [statistics.median(x) * 1e6 for x in (setting, stepping, getting, full)]
    return (*med, len(out_vrs))


def time_floor(path, n=STEPS):
    """Median [us] of a doStep that does nothing, through the same fmpy calls (a trivial FMU)."""
    with tempfile.TemporaryDirectory() as tmp:
        trivial = build_trivial("plant", Path(path), Path(tmp))
        inst = FmuInstance(trivial, "floor")
        inst.initialize()
        fmu, clock, times = inst.fmu, time.perf_counter, []
        for k in range(n):
            t0 = clock()
            fmu.doStep(k * H, H)
            times.append(clock() - t0)
        inst.close()
    return statistics.median(times) * 1e6


_CORE = r"""
import json, math, statistics, sys, time
sys.path.insert(0, sys.argv[1])
from crane_plant_fmu.model import PlantModel, PlantParameters
H, N = 0.01, int(sys.argv[2])
clock = time.perf_counter
def profile(k):
    t = k * H
    return (6.0 * math.sin(0.7 * t), 5.0 * math.cos(0.5 * t), -0.98 + 0.5 * math.sin(t), 0.0, 0.0)
model = PlantModel(PlantParameters.paper())
whole, step = [], []
for k in range(N):
    u = profile(k)
    t0 = clock(); model.set_inputs(*u); t1 = clock(); model.step(H, k * H); t2 = clock(); model.outputs(); t3 = clock()
    whole.append(t3 - t0); step.append(t2 - t1)
free = PlantModel(PlantParameters.paper(friction=False, theta_x0=0.1, theta_y0=-0.05))
free.set_inputs(3.0, -2.0, -1.2)
s, rk4 = free.s, []
for _ in range(N):
    t0 = clock(); free._rk4(s, H); rk4.append(clock() - t0)
print(json.dumps([statistics.median(x) * 1e6 for x in (whole, step, rk4)]))
"""


def time_core(package, n=STEPS):
    """Medians [us] of the core alone: set_inputs + step + outputs, step, one RK4 step."""
    out = subprocess.run([sys.executable, "-c", _CORE, str(package), str(n)], capture_output=True, text=True,
                         check=True)
    return json.loads(out.stdout)


def accuracy(path):
    from tests.plant.test_accuracy import run_fmu_and_reference

    fmu, ref = run_fmu_and_reference(path)
    err = abs(fmu - ref).max(axis=0)
    return err[:3].max(), err[3:5].max()


def against(new, old, repeat=3):
    """Median doStep [us] of the FMUs ``new`` and ``old``, each in ``repeat`` child processes, alternating."""
    figures: dict = {"new": [], "old": []}
    for _ in range(repeat):
        for label, path in (("new", new), ("old", old)):
            out = subprocess.run([sys.executable, __file__, "--child", str(path)], capture_output=True, text=True,
                                 check=True)
            figures[label].append(json.loads(out.stdout)[1])
    return statistics.median(figures["new"]), statistics.median(figures["old"]), figures


def main():
    if sys.argv[1:2] == ["--child"]:           # one FMU's figures in this fresh process, as JSON
        print(json.dumps(time_steps(Path(sys.argv[2]))))
        return
    parser = argparse.ArgumentParser()
    parser.add_argument("--fmu", help="the FMU to time (default: built from this checkout)")
    parser.add_argument("--package", default=str(ROOT), help="folder holding the crane_plant_fmu to time alone")
    parser.add_argument("--against", help="an older CranePlant.fmu to time in the same run")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        if args.fmu is None:
            from orchestration.build.fmus import build_fmu
            from orchestration.crane.fmus import CATALOGUE

            path, origin = build_fmu(CATALOGUE["plant"], Path(tmp)), "built from this checkout"
        else:
            path, origin = Path(args.fmu), "given"
        setting, step, getting, full, n_out = time_steps(path)
        floor = time_floor(path)
        whole, core_step, rk4 = time_core(args.package)
        print(f"CranePlant FMU ({origin}), medians of {STEPS} steps of 0.01 s, friction on:")
        print(f"  doStep via fmpy:                                 {step:6.1f} us")
        print(f"    with setReal(5 inputs) + getReal({n_out} outputs):  {full:6.1f} us"
              f"   (setReal {setting:.1f}, getReal {getting:.1f})")
        print(f"  fmpy + shim + pythonfmu floor (an empty doStep):  {floor:6.1f} us")
        print(f"  core alone: set_inputs + step + outputs:          {whole:6.1f} us   (step {core_step:.1f}; "
              f"one RK4 step, frictionless: {rk4:.1f})")
        print(f"  slave and FMI call (doStep - floor - core):       {step - floor - whole:6.1f} us")
        if args.against:
            new, old, figures = against(path, Path(args.against))
            print(f"  doStep against {args.against}, 3 child processes each, alternating: "
                  f"{new:.1f} us against {old:.1f} us, {new / old:.2f} of its time "
                  f"(new {', '.join(f'{x:.1f}' for x in figures['new'])}; "
                  f"old {', '.join(f'{x:.1f}' for x in figures['old'])})")
        pos, ang = accuracy(path)
    print(f"accuracy vs solve_ivp DOP853 (rtol 1e-10), 10 s: max |dx,dy,dl| = {pos:.2e} m, "
          f"max |dtheta| = {ang:.2e} rad")


if __name__ == "__main__":
    main()
