"""Benchmark of the CraneController FMU: microseconds per doStep through fmpy, and where they go.

Over >= 5000 steps of a moving, swinging crane (0.01 s steps), prints the medians of

* one doStep through fmpy, and one with the setReal of the 14 inputs and the getReal of the
  19 outputs that a master does;
* the parts of that doStep: fmpy, ctypes, the status shim and pythonfmu's C++ calling into
  Python (the doStep through fmpy less the slave's ``do_step`` called from Python), the
  slave (``TableSlave.do_step`` and ``CraneController.step``: the checks, reading the inputs,
  storing the outputs), and the core (``ControllerModel.step``, one sample, called as the
  slave calls it);
* the floor of that path: a trivial FMU with the same variables whose doStep does nothing.

Each FMU is timed in child processes of its own that import nothing of this checkout before
loading it, so the code timed is the FMU's.  A process runs either fast or about 1.6 times
slower throughout (plain arithmetic too: its memory layout, it seems), so the figures are
those of the fastest process, and the ratio of the doStep to the floor measured in the same
process (which does not depend on the process) is printed too.  ``--against`` times an older
FMU (built from another checkout, say) in the same run, the children alternating: compare the
figures of one run, the machine is shared.

Run:  .venv/bin/python bench/bench_controller.py [--fmu CraneController.fmu] [--against OLD.fmu]
      [--steps 6000] [--repeat 5]
"""
import argparse
import inspect
import json
import math
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from live import live_slave, median_us  # bench/live.py, beside this script

ROOT = Path(__file__).resolve().parent.parent
H = 0.01


def inputs_at(k, names):
    """Inputs of a crane travelling at 0.2 m/s with a swinging load, in the order of ``names``."""
    t = k * H
    v = {
        "x_meas": 0.2 * t, "y_meas": 0.1 * t, "l_meas": 0.4 + 0.05 * math.sin(0.3 * t),
        "theta_x_meas": 0.03 * math.sin(7.0 * t), "theta_y_meas": 0.02 * math.cos(7.0 * t),
        "x_ref": 0.2 * t + 1e-3, "v_x_ref": 0.2, "y_ref": 0.1 * t, "v_y_ref": 0.1,
        "l_ref": 0.4 + 0.05 * math.sin(0.3 * t), "v_l_ref": 0.015 * math.cos(0.3 * t),
        "a_x_cmd": 0.1 * math.sin(t), "a_y_cmd": -0.1 * math.sin(t), "a_l_cmd": -0.0045 * math.sin(0.3 * t),
    }
    return [v[name] for name in names]


def child(path, trivial, n):
    """Time the FMU ``path`` (and the trivial FMU) in this process; print the medians as JSON."""
    sys.path.insert(0, str(ROOT))
    from orchestration.cosim.fmu import FmuInstance
    # the master's packages import cranefmi: forget it, so that the FMU loads its own copy
    for name in [m for m in sys.modules if m == "cranefmi" or m.startswith("cranefmi.")]:
        del sys.modules[name]
    sys.path.remove(str(ROOT))
    clock = time.perf_counter

    floor = FmuInstance(trivial, "floor")
    floor.initialize()
    times = []
    for k in range(n):
        t0 = clock()
        floor.fmu.doStep(k * H, H)
        times.append(clock() - t0)
    figures = {"floor": median_us(times)}

    inst = FmuInstance(path, "bench")
    inst.initialize()
    fmu = inst.fmu
    names = [v.name for v in inst.md.modelVariables if v.causality == "input"]
    in_vrs = [inst.vr(name) for name in names]
    out_vrs = [v.valueReference for v in inst.md.modelVariables if v.causality == "output"]
    rows = [inputs_at(k, names) for k in range(n)]
    step_only, full = [], []
    for k, row in enumerate(rows):
        t0 = clock()
        fmu.setReal(in_vrs, row)
        t1 = clock()
        fmu.doStep(k * H, H)
        t2 = clock()
        fmu.getReal(out_vrs)
        t3 = clock()
        step_only.append(t2 - t1)
        full.append(t3 - t0)
    # the slave's do_step called from Python: the doStep without fmpy, ctypes and pythonfmu's C++
    slave = live_slave("CraneController", "bench")
    python = []
    for k, row in enumerate(rows):
        fmu.setReal(in_vrs, row)
        t0 = clock()
        slave.do_step((n + k) * H, H)
        python.append(clock() - t0)
    errors = inst.errors()
    inst.close()
    if errors:
        raise SystemExit(f"the controller refused a step: {errors[0]}")
    # the core alone, called as the slave calls it: the FMU's own controller_fmu (its resources
    # are on sys.path now); a core that takes ``checked`` is told the inputs are checked
    from controller_fmu.design import ControllerParameters
    from controller_fmu.model import ControllerModel
    model = ControllerModel(ControllerParameters.paper())
    step = model.step
    checked = "checked" in inspect.signature(step).parameters
    core = []
    for row in rows:
        t0 = clock()
        if checked:
            step(H, row, True)
        else:
            step(H, row)
        core.append(clock() - t0)
    figures.update(step=median_us(step_only), full=median_us(full), python=median_us(python),
                   core=median_us(core), inputs=len(in_vrs), outputs=len(out_vrs))
    print(json.dumps(figures))


def run_child(path, trivial, n):
    out = subprocess.run([sys.executable, __file__, "--child", str(path), str(trivial), str(n)],
                         capture_output=True, text=True)
    if out.returncode:
        raise SystemExit(out.stderr[-3000:])
    return json.loads(out.stdout)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--fmu", default=None, help="an existing CraneController.fmu (default: build one)")
    parser.add_argument("--against", default=None, help="another CraneController.fmu to time in the same run")
    parser.add_argument("--steps", type=int, default=6000)
    parser.add_argument("--repeat", type=int, default=5, help="child processes per FMU, alternating")
    parser.add_argument("--child", nargs=3, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        return child(Path(args.child[0]), Path(args.child[1]), int(args.child[2]))
    n = max(args.steps, 5000)
    sys.path.insert(0, str(ROOT))
    from bench.bench_closed_loop import build_trivial
    with tempfile.TemporaryDirectory(prefix="bench_controller_") as tmp:
        tmp = Path(tmp)
        path = Path(args.fmu) if args.fmu else None
        if path is None:
            from orchestration.build.fmus import build_fmu
            from orchestration.crane.fmus import CATALOGUE
            path = build_fmu(CATALOGUE["controller"], tmp)
        trivial = build_trivial("controller", path, tmp)
        fmus = {"this": path, **({"against": Path(args.against)} if args.against else {})}
        runs = {label: [] for label in fmus}
        for _ in range(args.repeat):
            for label, fmu in fmus.items():
                runs[label].append(run_child(fmu, trivial, n))
    # A process runs fast, or about 1.6 times slower throughout (its memory layout, it seems: even
    # plain arithmetic is slower in it): the figures are those of each FMU's fastest process, and
    # its ratio to the floor measured in the same process does not depend on the process.
    best = {label: min(rs, key=lambda r: r["step"]) for label, rs in runs.items()}
    to_floor = {label: statistics.median(r["step"] / r["floor"] for r in rs) for label, rs in runs.items()}
    m = best["this"]
    print(f"CraneController ({path.name}), {n} steps of 0.01 s in each of {args.repeat} processes; medians of the "
          "fastest process:")
    print(f"  doStep via fmpy:                                     {m['step']:6.1f} us   "
          f"({to_floor['this']:.2f}x the floor, median of the processes)")
    print(f"  with setReal({m['inputs']:.0f} inputs) + getReal({m['outputs']:.0f} outputs):        {m['full']:6.1f} us")
    print("  where one doStep goes:")
    print(f"    fmpy, ctypes, status shim, pythonfmu's C++        {m['step'] - m['python']:6.1f} us"
          f"   (the floor, a trivial FMU's whole doStep: {m['floor']:.1f} us)")
    print(f"    the slave: TableSlave.do_step, CraneController    {m['python'] - m['core']:6.1f} us")
    print(f"    the core: ControllerModel.step, one sample        {m['core']:6.1f} us")
    if "against" in best:
        a = best["against"]
        print(f"  against {args.against}: doStep {a['step']:.1f} us ({to_floor['against']:.2f}x the floor), "
              f"with set/get {a['full']:.1f} us, slave {a['python'] - a['core']:.1f} us, core {a['core']:.1f} us")
        print(f"  this / against: doStep {m['step'] / a['step']:.2f} (by the ratios to the floor "
              f"{to_floor['this'] / to_floor['against']:.2f}), with set/get {m['full'] / a['full']:.2f}")


if __name__ == "__main__":
    main()
