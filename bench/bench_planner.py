"""Benchmark of the CranePlanner FMU: microseconds per doStep through fmpy, and per re-planning step.

Runs whole experiments (>= 5000 steps of 0.01 s) with swing control on and swing-rate
estimates that make the reference drift, and prints the median cost of

* one doStep alone, over every step;
* one doStep with the setReal of the four swing inputs and the getReal of the contract's
  nine reference outputs that a master does;
* the doSteps that run the decelerating-zone re-planning (the first sample of every
  decelerating zone), for the paper's fast experiment (branch 0 everywhere), with drifts
  that extend t_b' (branch 1 on every forward transition) and on a short-blend plan where
  the cruise-speed fall-back runs (branch 3);
* the parts of a doStep: fmpy, ctypes, the status shim and pythonfmu's C++ calling into Python
  (every other step calls the slave's ``do_step`` from Python instead: the difference), the
  slave (``TableSlave.do_step`` and ``CranePlanner.step``) and the core (``Planner.step``,
  no FMI), and the floor: a trivial FMU with the same variables whose doStep does nothing.

Each FMU is timed in a child process of its own that imports nothing of this checkout before
loading it, so the code timed is the FMU's; the inputs of every case come from this
checkout's core (the same for any version: the planner's results do not change).
``--against`` times an older FMU in the same run, the children alternating.

Run:  .venv/bin/python bench/bench_planner.py [--fmu CranePlanner.fmu] [--against OLD.fmu]
      [--experiments 3] [--repeat 3]
(without --fmu, or if the file does not exist, the FMU is built fresh into a temporary folder)
"""
import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from live import live_slave, median_us  # bench/live.py, beside this script

ROOT = Path(__file__).resolve().parent.parent
H = 0.01
CONTRACT_OUTPUTS = ("x_ref", "v_x_ref", "y_ref", "v_y_ref", "l_ref", "v_l_ref", "a_x_cmd", "a_y_cmd", "a_l_cmd")
#: a plan with a short blend (t_b = 1 s), where the acceleration limit can bind
SHORT = dict(t_b=1.0, t_f=3.0, x0=0.0, xf=0.3, y0=0.1, yf=0.25, l_low=0.2, l_high=0.15)


def _wobble(k):
    """Small swing estimates that change every sample (theta [rad], omega [rad/s])."""
    phase = (k % 97) / 97.0 - 0.5
    return 0.02 * phase, 0.05 * phase, -0.015 * phase, -0.04 * phase


def _rates_paper(planner):
    return _wobble(planner.k)


def _rates_velocity(planner):
    from planner_fmu.variables import ZONE_ACCELERATING
    # forward transitions fall behind (Fig. 6, v_max branch), the returns only wobble
    tx, wx, ty, wy = _wobble(planner.k)
    if planner.transition % 2 == 1 and planner.zone == ZONE_ACCELERATING:
        return tx, -0.3, ty, -0.3
    return tx, wx, ty, wy


def _rates_both(planner):
    from planner_fmu.variables import ZONE_ACCELERATING, ZONE_CONSTANT
    tx, wx, ty, wy = _wobble(planner.k)
    if planner.transition % 2 == 1 and planner.zone == ZONE_ACCELERATING:
        return tx, -0.5, ty, -0.2
    if planner.zone == ZONE_CONSTANT:
        return tx, 0.0, ty, 0.0
    return tx, wx, ty, wy


CASES = {
    "paper fast experiment (branch 0)": ({}, _rates_paper),
    "fast, drift -> v_max branch (1)": ({}, _rates_velocity),
    "short blend, drift -> v_max + a_max fall-back (3)": (SHORT, _rates_both),
}


def inputs_of(params, rates):
    """This checkout's core through one experiment: the inputs per sample, {sample: branch} of the
    re-plannings."""
    from planner_fmu.model import Planner, PlannerParameters
    core = Planner(PlannerParameters.paper(**params))
    seq = []
    while not core.done:
        u = rates(core)
        seq.append(u)
        core.step(1, *u)
    return seq, {k: r.branch for k, r in core.replans}


def child(path, trivial, cases_file, experiments):
    """Time the FMU ``path`` (and the trivial FMU) on every case in this process; print JSON."""
    sys.path.insert(0, str(ROOT))
    from orchestration.cosim.fmu import FmuInstance
    # the master's packages import cranefmi: forget it, so that the FMU loads its own copy
    for name in [m for m in sys.modules if m == "cranefmi" or m.startswith("cranefmi.")]:
        del sys.modules[name]
    sys.path.remove(str(ROOT))
    cases = json.loads(Path(cases_file).read_text())
    clock = time.perf_counter
    out = {}

    floor = FmuInstance(trivial, "floor")
    floor.initialize()
    times = []
    for k in range(5400):
        t0 = clock()
        floor.fmu.doStep(k * H, H)
        times.append(clock() - t0)
    floor.close()
    out["floor"] = median_us(times)

    for c, (name, (params, seq, replans)) in enumerate(cases.items()):
        replans = {int(k): b for k, b in replans.items()}
        step_only, full, python = [], [], []
        replan = {str(b): [] for b in set(replans.values())}
        for e in range(experiments):
            # a name of its own per case and experiment: a freed slave may wait for the collector
            inst = FmuInstance(path, f"bench{c}-{e}")
            inst.initialize(**params)
            fmu = inst.fmu
            in_vrs = [v.valueReference for v in inst.md.modelVariables if v.causality == "input"]
            out_vrs = [inst.vr(n) for n in CONTRACT_OUTPUTS]
            set_real, get_real, do_step = fmu.setReal, fmu.getReal, fmu.doStep
            slave = live_slave("CranePlanner", f"bench{c}-{e}")
            slave_step = slave.do_step
            for k, u in enumerate(seq):
                if k % 2 and k not in replans:      # every other step from Python: the slave alone
                    set_real(in_vrs, u)
                    t0 = clock()
                    slave_step(k * H, H)
                    python.append(clock() - t0)
                    get_real(out_vrs)
                    continue
                t0 = clock()
                set_real(in_vrs, u)
                t1 = clock()
                do_step(k * H, H)
                t2 = clock()
                get_real(out_vrs)
                t3 = clock()
                step_only.append(t2 - t1)
                full.append(t3 - t0)
                if k in replans:
                    replan[str(replans[k])].append(t2 - t1)
            errors = inst.errors()
            inst.close()
            if errors:
                raise SystemExit(f"the planner refused a step: {errors[0]}")
        # the core alone: the FMU's own planner_fmu (its resources are on sys.path now)
        from planner_fmu.model import Planner, PlannerParameters
        core, costs = Planner(PlannerParameters.paper(**params)), []
        for u in seq:
            t0 = clock()
            core.step(1, *u)
            costs.append(clock() - t0)
        out[name] = dict(step=median_us(step_only), full=median_us(full), python=median_us(python),
                         core=median_us(costs), steps=len(step_only) + len(python),
                         replan={b: (median_us(v), max(v) * 1e6, len(v)) for b, v in sorted(replan.items())})
    print(json.dumps(out))


def run_child(path, trivial, cases_file, experiments):
    out = subprocess.run([sys.executable, __file__, "--child", str(path), str(trivial), str(cases_file),
                          str(experiments)], capture_output=True, text=True)
    if out.returncode:
        raise SystemExit(out.stderr[-3000:])
    return json.loads(out.stdout)


def _median_of(runs, case, key):
    return statistics.median(r[case][key] for r in runs)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--fmu", default=None)
    parser.add_argument("--against", default=None, help="another CranePlanner.fmu to time in the same run")
    parser.add_argument("--experiments", type=int, default=3, help="experiments per case (each >= 4700 steps)")
    parser.add_argument("--repeat", type=int, default=3, help="child processes per FMU, alternating")
    parser.add_argument("--child", nargs=4, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        path, trivial, cases_file, experiments = args.child
        return child(Path(path), Path(trivial), cases_file, int(experiments))
    sys.path.insert(0, str(ROOT))
    from bench.bench_closed_loop import build_trivial
    with tempfile.TemporaryDirectory(prefix="bench_planner_") as tmp:
        tmp = Path(tmp)
        path = Path(args.fmu) if args.fmu else None
        if path is None or not path.exists():
            from orchestration.build.fmus import build_fmu
            from orchestration.crane.fmus import CATALOGUE
            path = build_fmu(CATALOGUE["planner"], tmp)
        trivial = build_trivial("planner", path, tmp)
        cases_file = tmp / "cases.json"
        cases_file.write_text(json.dumps({name: (params, *inputs_of(params, rates))
                                          for name, (params, rates) in CASES.items()}))
        fmus = {"this": path, **({"against": Path(args.against)} if args.against else {})}
        runs = {label: [] for label in fmus}
        for _ in range(args.repeat):
            for label, fmu in fmus.items():
                runs[label].append(run_child(fmu, trivial, cases_file, args.experiments))
    this = runs["this"]
    print(f"CranePlanner via fmpy ({path.name}), medians in microseconds per 0.01 s step "
          f"({args.repeat} processes; a trivial FMU's whole doStep: {statistics.median(r['floor'] for r in this):.1f} us)")
    for name in CASES:
        step, full = _median_of(this, name, "step"), _median_of(this, name, "full")
        python, core = _median_of(this, name, "python"), _median_of(this, name, "core")
        print(f"  {name}:")
        print(f"    doStep                            {step:6.1f} us   (median of {this[0][name]['steps']} steps)")
        print(f"    setReal(4) + doStep + getReal(9)  {full:6.1f} us")
        for branch in this[0][name]["replan"]:
            median = statistics.median(r[name]["replan"][branch][0] for r in this)
            worst = max(r[name]["replan"][branch][1] for r in this)
            count = sum(r[name]["replan"][branch][2] for r in this)
            print(f"    re-planning doStep, branch {branch}     {median:6.1f} us   (median of {count}, max {worst:.1f} us)")
        print(f"    where a doStep goes: fmpy, ctypes, shim, pythonfmu's C++ {step - python:4.1f} us, "
              f"the slave {python - core:4.1f} us, the core (Planner.step) {core:4.1f} us")
        if "against" in runs:
            a = runs["against"]
            a_step, a_full = _median_of(a, name, "step"), _median_of(a, name, "full")
            print(f"    against {args.against}: doStep {a_step:.1f} us, with set/get {a_full:.1f} us, "
                  f"core {_median_of(a, name, 'core'):.1f} us; this / against {step / a_step:.2f}")


if __name__ == "__main__":
    main()
