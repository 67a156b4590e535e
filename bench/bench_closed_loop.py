"""Closed-loop cost of the paper's fast Scenario III beside the floor of the same master.

The floor: three trivial pythonfmu FMUs, built here, with exactly the variables (names,
types, causalities) of our three FMUs and a doStep that does nothing, run by the same
master with the same connections for the same number of steps.  What our FMUs add on top
of it is their computation.  Our FMUs are built from this checkout into a temporary folder
(``--fmus DIR`` takes prebuilt ones).  The runs of ours and of the floor alternate, so both
medians come from the same stretch of time on a shared machine.

Printed per step, as medians:

* the figures of bench/README.md: the run's wall time (unpacking, loading and
  initializing the FMUs included, as ``Results.wall_time``) over its steps, for ours and the
  floor, and their ratio; also the stepping loop alone (wall time minus start-up);
* the split of one more run of each: the time spent inside each FMU's Python callbacks
  (doStep, setReal, getReal, getInteger, getBoolean), measured by wrapping every callback of
  each slave instance in a timer for that run, and what is left, the master's own share (its
  loop, ctypes, pythonfmu's C++ and the status shim).  The timers' own cost, calibrated here,
  is taken off the callbacks and off the master's share (the timed run's loop is longer than
  an untimed one by about that much);
* a whole ``crane run`` process (fast III, with figures).

Run:  .venv/bin/python bench/bench_closed_loop.py [--repeat 5] [--fmus DIR] [--no-process]
"""
import argparse
import gc
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from fmpy import read_model_description  # noqa: E402

from orchestration.build.fmus import FmuBuilder, build_fmu  # noqa: E402  (the installed pythonfmu)
from orchestration.cosim import stepper as stepper_module  # noqa: E402
from orchestration.cosim.master import Master  # noqa: E402
from orchestration.crane.fmus import CATALOGUE  # noqa: E402
from orchestration.crane.scenarios import ROLES, paper_case  # noqa: E402

_TRIVIAL = '''
import ctypes

from pythonfmu import Fmi2Slave, Fmi2Causality, Fmi2Variability, Fmi2Initial, Real, Integer, Boolean

VARIABLES = {variables!r}
_TYPES = {{"Real": Real, "Integer": Integer, "Boolean": Boolean}}


class {cls}(Fmi2Slave):
    """Same variables as the project's FMU, no computation."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        # pythonfmu 0.7 releases a reference to this module's globals per instantiation
        # (see cranefmi.slave): give it back, as the project's FMUs do
        ctypes.pythonapi.Py_IncRef(ctypes.py_object(globals()))
        for name, kind, causality, start in VARIABLES:
            setattr(self, name, start)
            kw = dict(causality=Fmi2Causality[causality])
            if causality == "output":
                kw.update(initial=Fmi2Initial.exact, variability=Fmi2Variability.discrete)
            elif causality == "parameter":
                kw.update(variability=Fmi2Variability.fixed)
            elif kind != "Real":
                kw.update(variability=Fmi2Variability.discrete)
            self.register_variable(_TYPES[kind](name, **kw))

    def do_step(self, current_time, step_size):
        return True


_REFERENCE_MARGIN = (globals(),) * 4
'''

#: the Python callbacks of a slave that a master's step calls (pythonfmu looks them up by name)
CALLBACKS = ("do_step", "set_real", "get_real", "get_integer", "get_boolean")


def build_trivial(role, source: Path, out: Path) -> Path:
    """A pythonfmu FMU with the variables of the FMU ``source`` and a doStep that does nothing."""
    md = read_model_description(str(source))
    variables = []
    for v in md.modelVariables:
        start = {"Real": 0.0, "Integer": 0, "Boolean": False}[v.type]
        if v.causality == "parameter" and v.start is not None:
            start = {"Real": float, "Integer": int, "Boolean": lambda s: str(s).lower() == "true"}[v.type](v.start)
        variables.append((v.name, v.type, v.causality, start))
    cls = f"Trivial{role.capitalize()}"
    script = out / f"{cls}.py"
    script.write_text(textwrap.dedent(_TRIVIAL.format(variables=variables, cls=cls)))
    return FmuBuilder.build_FMU(script, dest=out)


def run_once(cfg):
    """(us per step by wall time, us per step of the loop alone, steps) of one run."""
    results = Master(cfg).run()
    wall = results.wall_time
    loop = wall - (results.meta.get("startup_s") or 0.0)
    return 1e6 * wall / results.steps, 1e6 * loop / results.steps, results.steps


# -- the split: time inside each slave's callbacks during one run -------------------------------------
_clock = time.perf_counter_ns


def _timed(function, bucket):
    def timed(*args):
        t0 = _clock()
        result = function(*args)
        bucket[0] += _clock() - t0
        bucket[1] += 1
        return result
    return timed


def wrapper_cost_ns() -> tuple[float, float]:
    """(what a timed callback adds to its own bucket, what it adds in all) per call, in ns.

    Medians of 20 batches of 2000 calls of a bare callback, plain and timed.
    """
    def bare(*args):
        return True
    bucket = [0, 0]
    timed = _timed(bare, bucket)
    inside, total = [], []
    for _ in range(20):
        bucket[0] = 0
        t0 = _clock()
        for _ in range(2000):
            bare(0.0, 0.01)
        t1 = _clock()
        for _ in range(2000):
            timed(0.0, 0.01)
        t2 = _clock()
        inside.append((bucket[0] - (t1 - t0)) / 2000)
        total.append(((t2 - t1) - (t1 - t0)) / 2000)
    return max(0.0, statistics.median(inside)), max(0.0, statistics.median(total))


def split(cfg):
    """{instance: {callback: ns per step}} and the loop's ns per step, of one run with timed callbacks.

    The callbacks of every slave of the run are replaced, on the instance (pythonfmu finds the
    instance's attribute first), by timed ones just before the loop starts.
    """
    buckets: dict = {}
    loop_ns = [0]
    original = stepper_module.Stepper.loop

    def loop(self, *args, **kwargs):
        names = {c.name for c in self.instances}
        # slaves of earlier runs may still wait for the garbage collector (pythonfmu's variables
        # refer back to their slave): they share the buckets of their name, and are never called
        gc.collect()
        for obj in gc.get_objects():
            if any(k.__name__ == "Fmi2Slave" for k in type(obj).__mro__[1:]) and obj.instance_name in names:
                mine = buckets.setdefault(obj.instance_name, {name: [0, 0] for name in CALLBACKS})
                for name in CALLBACKS:
                    setattr(obj, name, _timed(getattr(obj, name), mine[name]))
        t0 = _clock()
        try:
            return original(self, *args, **kwargs)
        finally:
            loop_ns[0] = _clock() - t0

    stepper_module.Stepper.loop = loop
    try:
        results = Master(cfg).run()
    finally:
        stepper_module.Stepper.loop = original
    return buckets, loop_ns[0], results.steps


def print_split(label_runs, wrapper):
    """Print the split of each (label, (buckets, loop ns, steps)) side by side, in us per step."""
    inside, total = wrapper
    columns = []
    for label, (buckets, loop_ns, steps) in label_runs:
        per_fmu, calls = {}, 0
        for role in ROLES:
            b = buckets.get(role, {})
            calls += sum(c for _, c in b.values())
            per_fmu[role] = sum(ns - count * inside for ns, count in b.values()) / steps / 1e3
        wrappers = calls * total / steps / 1e3
        rest = loop_ns / steps / 1e3 - sum(per_fmu.values()) - wrappers
        columns.append((label, per_fmu, rest, loop_ns / steps / 1e3, wrappers))
    print("  split of one timed run of each, us per step: inside each FMU's Python callbacks, and the rest")
    print(f"    {'':34s}" + "".join(f"{label:>9s}" for label, *_ in columns) + "  difference")
    rows = [(f"{role} (doStep, set/get)", [c[1][role] for c in columns]) for role in ROLES]
    rows.append(("master (loop, ctypes, C++, shim)", [c[2] for c in columns]))
    rows.append(("timers (taken off the above)", [c[4] for c in columns]))
    rows.append(("loop of the timed run", [c[3] for c in columns]))
    for name, values in rows:
        print(f"    {name:34s}" + "".join(f"{v:9.1f}" for v in values) + f"{values[0] - values[-1]:+12.1f}")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=5, help="runs of ours and of the floor, alternating")
    parser.add_argument("--fmus", type=Path, default=None, help="a folder with prebuilt CranePlant.fmu, "
                        "CraneController.fmu, CranePlanner.fmu (default: build them from this checkout)")
    parser.add_argument("--no-process", action="store_true", help="skip timing a whole `crane run`")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench_closed_loop_") as tmp:
        tmp = Path(tmp)
        if args.fmus is not None:
            fmus = {role: args.fmus / f"{CATALOGUE[role].model_name}.fmu" for role in ROLES}
        else:
            fmus = {role: build_fmu(CATALOGUE[role], tmp / "ours") for role in ROLES}
        trivial = {role: build_trivial(role, path, tmp) for role, path in fmus.items()}
        ours = paper_case("fast", "III", fmus=fmus)
        _, _, steps = run_once(ours)                # warm-up: imports, first loads
        floor_cfg = replace(ours, components=trivial, parameters={}, init_links=(), stop_when=None,
                            stop_time=steps * ours.step_size)
        run_once(floor_cfg)
        figures = {"ours": [], "floor": []}
        for _ in range(args.repeat):
            figures["ours"].append(run_once(ours)[:2])
            figures["floor"].append(run_once(floor_cfg)[:2])
        wrapper = wrapper_cost_ns()
        timed = [("ours", split(ours)), ("floor", split(floor_cfg))]
    wall = {k: statistics.median(w for w, _ in v) for k, v in figures.items()}
    loop = {k: statistics.median(lp for _, lp in v) for k, v in figures.items()}
    ratios = [o[0] / f[0] for o, f in zip(figures["ours"], figures["floor"])]
    print(f"fast Scenario III, {steps} steps of 0.01 s, Gauss-Seidel (medians of {args.repeat} runs each, "
          "alternating):")
    print(f"  our three FMUs:     {wall['ours']:6.1f} us per step   ({1e4 / wall['ours']:5.0f}x real time)"
          f"   loop alone {loop['ours']:6.1f} us")
    print(f"  trivial-FMU floor:  {wall['floor']:6.1f} us per step   ({1e4 / wall['floor']:5.0f}x real time)"
          f"   loop alone {loop['floor']:6.1f} us")
    print(f"  ratio to the floor: {wall['ours'] / wall['floor']:6.2f}   (loop alone {loop['ours'] / loop['floor']:.2f};"
          f" run by run {min(ratios):.2f}-{max(ratios):.2f})")
    print_split(timed, wrapper)
    if not args.no_process:
        times = []
        with tempfile.TemporaryDirectory() as tmp:
            for _ in range(3):
                t0 = time.perf_counter()
                subprocess.run([str(ROOT / ".venv" / "bin" / "crane"), "run", "--out", tmp], check=True,
                               capture_output=True)
                times.append(time.perf_counter() - t0)
        print(f"  `crane run` as a whole process (fast III, with figures): {statistics.median(times):.2f} s")


if __name__ == "__main__":
    main()
