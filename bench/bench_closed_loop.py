"""Closed-loop cost of the paper's fast Scenario III beside the floor of the same master.

The floor: three trivial pythonfmu FMUs, built here, with exactly the variables (names,
types, causalities) of our three FMUs and a doStep that does nothing, run by the same
master with the same connections for the same number of steps.  What our FMUs add on top
of it is their computation.  Also times a whole ``crane run`` process.

Run:  .venv/bin/python bench/bench_closed_loop.py [--repeat 5]
"""
import argparse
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

from orchestration.build import FmuBuilder  # noqa: E402  (the installed pythonfmu, see build.py)
from orchestration.master import Master  # noqa: E402
from orchestration.scenarios import default_fmus, paper_case  # noqa: E402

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


def build_trivial(role, source: Path, out: Path) -> Path:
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


def time_master(cfg, repeat):
    costs = []
    for _ in range(repeat):
        results = Master(cfg).run()
        costs.append(1e6 * results.wall_time / results.steps)
    return statistics.median(costs), results.steps


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    ours = paper_case("fast", "III")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        trivial = {role: build_trivial(role, path, tmp) for role, path in default_fmus().items()}
        cost, steps = time_master(ours, args.repeat)
        floor_cfg = replace(ours, components=trivial, parameters={}, init_links=(), stop_when=None,
                            stop_time=steps * ours.step_size)
        floor, _ = time_master(floor_cfg, args.repeat)
    print(f"fast Scenario III, {steps} steps of 0.01 s, Gauss-Seidel (median of {args.repeat} runs):")
    print(f"  our three FMUs:     {cost:6.1f} us per step   ({1e4 / cost:5.0f}x real time)")
    print(f"  trivial-FMU floor:  {floor:6.1f} us per step   ({1e4 / floor:5.0f}x real time)")
    print(f"  ratio to the floor: {cost / floor:6.2f}")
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
