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
* the pure core's step (no FMI), for comparison.

Run:  .venv/bin/python bench/bench_planner.py [--fmu fmus/CranePlanner.fmu] [--experiments 3]
(without --fmu, or if the file does not exist, the FMU is built fresh into a temporary folder)
"""
import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from orchestration.fmu import FmuInstance  # noqa: E402
from planner_fmu.model import Planner, PlannerParameters  # noqa: E402
from planner_fmu.variables import INPUTS, ZONE_ACCELERATING, ZONE_CONSTANT  # noqa: E402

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
    # forward transitions fall behind (Fig. 6, v_max branch), the returns only wobble
    tx, wx, ty, wy = _wobble(planner.k)
    if planner.transition % 2 == 1 and planner.zone == ZONE_ACCELERATING:
        return tx, -0.3, ty, -0.3
    return tx, wx, ty, wy


def _rates_both(planner):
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
    """The core's run of one experiment: inputs per sample, re-planning samples, core step times."""
    core = Planner(PlannerParameters.paper(**params))
    seq, costs = [], []
    clock = time.perf_counter
    while not core.done:
        u = rates(core)
        seq.append(u)
        t0 = clock()
        core.step(1, *u)
        costs.append(clock() - t0)
    replans = {k: r.branch for k, r in core.replans}
    return seq, replans, costs


def time_fmu(path, params, seq, replans, experiments):
    step_only, full = [], []
    replan = {branch: [] for branch in set(replans.values())}
    clock = time.perf_counter
    for e in range(experiments):
        inst = FmuInstance(path, f"bench{e}")
        inst.initialize(**params)
        fmu = inst.fmu
        in_vrs = [inst.vr(n) for n in INPUTS]
        out_vrs = [inst.vr(n) for n in CONTRACT_OUTPUTS]
        set_real, get_real, do_step = fmu.setReal, fmu.getReal, fmu.doStep
        for k, u in enumerate(seq):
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
                replan[replans[k]].append(t2 - t1)
        inst.close()
    return (statistics.median(step_only), statistics.median(full),
            {b: (statistics.median(v), max(v), len(v)) for b, v in sorted(replan.items())}, len(step_only))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--fmu", default=None)
    parser.add_argument("--experiments", type=int, default=3, help="experiments per case (each >= 5400 steps)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench_planner_") as tmp:
        path = Path(args.fmu) if args.fmu else None
        if path is None or not path.exists():
            from orchestration.build import RECIPES, build_fmu
            path = build_fmu(RECIPES["planner"], Path(tmp))
        print(f"CranePlanner via fmpy ({path.name}), medians in microseconds per 0.01 s step")
        for name, (params, rates) in CASES.items():
            seq, replans, core_costs = inputs_of(params, rates)
            step, full, replan, n = time_fmu(path, params, seq, replans, args.experiments)
            print(f"  {name}:")
            print(f"    doStep                            {step * 1e6:6.1f} us   (median of {n} steps)")
            print(f"    setReal(4) + doStep + getReal(9)  {full * 1e6:6.1f} us")
            for branch, (median, worst, count) in replan.items():
                print(f"    re-planning doStep, branch {branch}     {median * 1e6:6.1f} us   "
                      f"(median of {count}, max {worst * 1e6:.1f} us)")
            print(f"    pure core step (no FMI)           {statistics.median(core_costs) * 1e6:6.1f} us")


if __name__ == "__main__":
    main()
