"""Benchmark of the FMI 3.0 builds against the FMI 2.0 builds of the same FMUs.

Prints, for every FMU of the catalogue, the median microseconds of one doStep as the master
calls it (its step loop's function: for an FMI 2.0 FMU the binary's fmi2DoStep, for an FMI 3.0
FMU fmi3DoStep behind the master's small wrapper), over ``--steps`` steps of 0.01 s from the
defaults with the inputs at their start values; then the closed loop, the paper's fast III
(5400 steps, Gauss-Seidel, no recorder), in microseconds per step without the start-up
(unpacking, loading and initializing the FMUs, printed apart), on each catalogue.

Every measurement runs in a child process of its own, FMI 2.0 and FMI 3.0 alternating, and
``--repeat`` times: the machine is shared, so compare the two columns of one run, and read the
ratio FMI 3.0 / FMI 2.0 of the medians.  The FMI 3.0 builds give the FMI 2.0 builds' results bit
for bit (``tests/fmi3/test_golden3.py``): this measures only the cost of the other binary.

Run:  .venv/bin/python bench/bench_fmi3.py [--fmus fmus] [--steps 5000] [--repeat 5] [--no-loop]
"""
import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
H = 0.01
VERSIONS = ("fmi2", "fmi3")


def _path(folder: Path, version: str, file_name: str) -> Path:
    return folder / file_name if version == "fmi2" else folder / "fmi3" / file_name


def child_step(path: str, n: int) -> dict:
    """Median microseconds of ``n`` doSteps of the FMU at ``path``, through the master's loop function."""
    sys.path.insert(0, str(ROOT))
    from orchestration.cosim.fmu import FmuInstance

    inst = FmuInstance(path, "bench")
    inst.initialize()
    do_step, component = inst.loop_functions()[4], inst.component
    clock = time.perf_counter
    times = []
    for k in range(n):
        t0 = clock()
        status = do_step(component, k * H, H, 1)
        times.append(clock() - t0)
        if status > 1:
            raise SystemExit(f"{path}: doStep at step {k} returned {status}: {inst.last_message()}")
    inst.close()
    return {"us": 1e6 * statistics.median(times)}


def child_loop(folder: str) -> dict:
    """Microseconds per step of the paper's fast III on the role FMUs of ``folder`` (no recorder)."""
    sys.path.insert(0, str(ROOT))
    from orchestration.cosim.master import Master
    from orchestration.crane.fmus import fmu_paths
    from orchestration.crane.scenarios import ROLES, paper_case

    fmus = fmu_paths(ROLES, Path(folder))
    results = Master(paper_case("fast", "III", fmus=fmus)).run()
    loop = results.wall_time - (results.meta.get("startup_s") or 0.0)      # the stepping alone
    return {"us": 1e6 * loop / results.steps, "startup_s": results.meta.get("startup_s") or 0.0,
            "steps": results.steps, "last": results.data[-1].tolist()}


def _spawn(*args: str) -> dict:
    done = subprocess.run([sys.executable, __file__, "--child", *args], capture_output=True, text=True, cwd=ROOT)
    if done.returncode != 0:
        raise SystemExit(f"child {args} failed:\n{done.stderr[-2000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--fmus", default=str(ROOT / "fmus"),
                        help="folder of the FMI 2.0 builds, with the FMI 3.0 builds in its fmi3/ (default fmus)")
    parser.add_argument("--steps", type=int, default=5000, help="doSteps per FMU and process (default 5000)")
    parser.add_argument("--repeat", type=int, default=5, help="processes per FMU and version (default 5)")
    parser.add_argument("--no-loop", action="store_true", help="skip the closed loop")
    parser.add_argument("--child", nargs="+", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        kind, *rest = args.child
        print(json.dumps(child_step(rest[0], int(rest[1])) if kind == "step" else child_loop(rest[0])))
        return
    sys.path.insert(0, str(ROOT))
    from orchestration.crane.fmus import CATALOGUE

    folder = Path(args.fmus).resolve()
    print(f"doStep as the master calls it, median us over {args.steps} steps, {args.repeat} processes each "
          f"(FMI 2.0 and FMI 3.0 alternating)")
    for entry in CATALOGUE.values():
        got: dict[str, list[float]] = {v: [] for v in VERSIONS}
        for _ in range(args.repeat):
            for version in VERSIONS:
                got[version].append(_spawn("step", str(_path(folder, version, entry.file_name)),
                                           str(args.steps))["us"])
        two, three = (statistics.median(got[v]) for v in VERSIONS)
        print(f"  {entry.model_name:20s} FMI 2.0 {two:7.2f} us ({min(got['fmi2']):.2f}-{max(got['fmi2']):.2f})  "
              f"FMI 3.0 {three:7.2f} us ({min(got['fmi3']):.2f}-{max(got['fmi3']):.2f})  "
              f"FMI 3.0 / FMI 2.0 {three / two:.2f}")
    if args.no_loop:
        return
    loops: dict[str, list[dict]] = {v: [] for v in VERSIONS}
    for _ in range(args.repeat):
        for version in VERSIONS:
            loops[version].append(_spawn("loop", str(folder if version == "fmi2" else folder / "fmi3")))
    same = all(r["last"] == loops["fmi2"][0]["last"] for v in VERSIONS for r in loops[v])
    two, three = (statistics.median(r["us"] for r in loops[v]) for v in VERSIONS)
    print(f"closed loop, fast III, {loops['fmi2'][0]['steps']} steps, Gauss-Seidel, us per step without the "
          f"start-up (median of {args.repeat} processes each, alternating)")
    for version, median in zip(VERSIONS, (two, three)):
        spread = [r["us"] for r in loops[version]]
        startup = statistics.median(r["startup_s"] for r in loops[version])
        print(f"  {'FMI 2.0' if version == 'fmi2' else 'FMI 3.0'} builds  {median:7.1f} us "
              f"({min(spread):.1f}-{max(spread):.1f}); start-up {startup:.2f} s")
    print(f"  FMI 3.0 / FMI 2.0 {three / two:.2f}; last rows {'identical' if same else 'DIFFER'} in every run")


if __name__ == "__main__":
    main()
