"""The ``crane`` command line: build the FMUs, run scenarios, compare the paper's cases, plot.

Every failure ends with exit code != 0 and one line on stderr that names what and where.
"""
from __future__ import annotations

import argparse
import json
import shlex
import sys
from dataclasses import replace
from pathlib import Path
from typing import Optional, Sequence

from orchestration.analysis import summary_lines
from orchestration.cli import describe
from orchestration.cli.about import version_text
from orchestration.cosim import interrupts
from orchestration.cosim.errors import ConfigError, RunInterrupted, SimulationError
from orchestration.cosim.pacing import Pacer, check_factor, summary_line
from orchestration.cosim.progress import Progress
from orchestration.crane.fmus import fmu_dir
from orchestration.crane.naming import case_name, options_suffix, run_name
from orchestration.crane.overrides import (
    parse_rename,
    parse_set,
    with_allowed_unconnected,
    with_parameters,
    with_renames,
)
from orchestration.crane.scenarios import default_fmus, load_scenario_file, paper_case
from orchestration.interop.osp import export_osp
from orchestration.interop.python_runtime import host_python
from orchestration.interop.ssp import SspSystem, export_ssp
from orchestration.store import folder as output
from orchestration.store.identity import RunIdentity, file_hash
from orchestration.store.recorder import parse_record
from orchestration.studies.benchmark import add_arguments as benchmark_arguments
from orchestration.studies.benchmark import run_benchmark_command
from orchestration.studies.compare_runs import compare_runs
from orchestration.studies.experiments import ENGINES, PostProcessingError, RefusedError, compare, run_case
from orchestration.studies.sweep import run_sweep
from orchestration.viz import animate, plots

DEFAULT_OUT = Path("results")

#: exit codes (also in ``crane --help`` and docs/cli.md)
EXIT_OK, EXIT_FAILED, EXIT_REFUSED = 0, 1, 2
EXIT_CODES_HELP = ("exit codes: 0 ok; 1 the simulation (or its post-processing) failed; 2 a refused "
                   "configuration (file, FMUs, connections, parameters, stop time; found by crane or by an "
                   "FMU while it initializes), a busy output folder or one holding another configuration's run; "
                   "130 interrupted by SIGINT (Ctrl-C), 143 by SIGTERM")


def _cmd_compare(args) -> int:
    """``crane compare``: the paper's six cases, or ``crane compare RUN_DIR RUN_DIR ...`` one's own runs."""
    if args.runs:
        if args.coupling:
            raise ConfigError("--coupling chooses how the paper's six cases run; crane compare RUN_DIR ... "
                              "runs nothing")
        bar = Progress("compare", unit="steps")
        try:
            table, written = compare_runs(args.runs, out=args.out, figures=not args.no_figures, progress=bar)
        finally:
            bar.close()
        print(table, end="")
    else:
        out = Path(args.out) if args.out else DEFAULT_OUT / "compare"
        written = compare(out, args.coupling or "gauss-seidel", figures=not args.no_figures)
    for path in written:
        print(f"wrote {path}")
    return 0


# -- commands ---------------------------------------------------------------------------------
def _cmd_build(args) -> int:
    out = fmu_dir(args.fmu_dir)
    if args.examples:
        # the builder (pythonfmu's) is dev-time: only `crane build` loads it
        from orchestration.build.examples import build_examples

        paths = build_examples(out / "examples")
    else:
        # the builder (pythonfmu's) is dev-time: only `crane build` loads it
        from orchestration.build import build_all, build_all3

        # the FMI 2.0 builds in <fmu-dir>, the FMI 3.0 builds of the same FMUs in <fmu-dir>/fmi3
        paths = build_all(out) + build_all3(out)
    for path in paths:
        print(path)
    return 0


def _config_from_args(args):
    """(run name, SystemConfig) of the command line; the name says what runs."""
    if args.config:
        name, cfg = load_scenario_file(args.config)
        if args.trajectory or args.scenario:
            raise ConfigError("--trajectory/--scenario and --config are exclusive: set them in the file")
    else:
        trajectory, scenario = args.trajectory or "fast", args.scenario or "III"
        cfg = paper_case(trajectory, scenario)
        name = case_name(trajectory, scenario)
    cfg = _with_fmu_dir(cfg, getattr(args, "fmu_dir", None))
    swaps = {role: Path(getattr(args, role)).resolve() for role in ("planner", "controller", "plant")
             if getattr(args, role)}
    if swaps:
        components = dict(cfg.components)
        components.update(swaps)
        cfg = replace(cfg, components=components)
    if getattr(args, "set", None):
        cfg = with_parameters(cfg, parse_set(args.set))
    if getattr(args, "rename", None):
        cfg = with_renames(cfg, parse_rename(args.rename))
    if getattr(args, "allow_unconnected", None):
        cfg = with_allowed_unconnected(cfg, args.allow_unconnected)
    if getattr(args, "stop_time", None) is not None:
        cfg = replace(cfg, stop_time=args.stop_time, stop_when=None)
    cfg = _recording(args, cfg)
    if args.coupling:
        cfg = replace(cfg, coupling=args.coupling)
    # a scenario file names its own coupling: the name notes one chosen over it
    name = run_name(name, swaps, args.coupling if args.config else cfg.coupling, getattr(args, "engine", None),
                    explicit_coupling=bool(args.config))
    return name, cfg


def _with_fmu_dir(cfg, folder: Optional[str]):
    """``--fmu-dir``: the project's own FMUs taken from ``folder`` (an FMU named by its path stays)."""
    if not folder:
        return cfg
    default, chosen = default_fmus(), default_fmus(folder)
    return replace(cfg, components={role: chosen[role] if role in chosen and path == default[role] else path
                                    for role, path in cfg.components.items()})


def _print_metrics(m: dict):
    for line in summary_lines(m):
        print(line)


def _cmd_run(args) -> int:
    if args.ssp:
        return _run_ssp(args)
    name, cfg = _config_from_args(args)
    return _run_and_report(args, name + _options_suffix(args), cfg)


def _options_suffix(args, ssp: Optional[bytes] = None) -> str:
    """The end of a run's name: every option given that changes what it writes (docs/cli.md)."""
    pacing = args.realtime is not None or args.realtime_strict
    return options_suffix(stop_time=args.stop_time, output_interval=args.output_interval,
                          record=parse_record(args.record) if args.record else None, parameters=args.set,
                          ssp=ssp,
                          realtime=check_factor(args.realtime if args.realtime is not None else 1.0) if pacing else None,
                          strict=args.realtime_strict, figures=not args.no_figures)


def _run_and_report(args, name: str, cfg, roots: Optional[dict] = None) -> int:
    """Run ``cfg`` into its folder (``--out``, default results/<name>) and print what it gives;
    ``roots`` names temporary folders in the configuration by what stays (see RunIdentity)."""
    pacer = _pacer(args, cfg)       # a bad factor is refused here, before the folder is touched
    out = Path(args.out) if args.out else DEFAULT_OUT / name
    pacing = None if pacer is None else {"factor": pacer.factor, "strict": pacer.strict}
    identity = RunIdentity.of(cfg, args.engine, pacing, not args.no_figures, roots=roots,
                              command=getattr(args, "command_line", None))
    _, metrics, written = run_case(name, cfg, out, figures=not args.no_figures, engine=args.engine,
                                   animate=args.animate, realtime=pacer, identity=identity,
                                   overwrite=args.overwrite)
    _print_metrics(metrics)
    if pacer is not None:
        print(summary_line(metrics["realtime"]))
    for path in written:
        print(f"  wrote {path}")
    return 0


def _run_ssp(args) -> int:
    others = [flag for flag in ("trajectory", "scenario", "config", "plant", "controller", "planner", "rename",
                                "fmu_dir") if getattr(args, flag)]
    if others:
        raise ConfigError(f"--ssp describes the whole system; drop --{others[0]} (edit the SSD instead)")
    with SspSystem(args.ssp, coupling=args.coupling) as system:
        cfg, name = system.config, system.name
        if args.set:
            cfg = with_parameters(cfg, parse_set(args.set))
        if args.allow_unconnected:
            cfg = with_allowed_unconnected(cfg, args.allow_unconnected)
        if args.stop_time is not None:
            cfg = replace(cfg, stop_time=args.stop_time)
        cfg = _recording(args, cfg)
        # the archive is extracted anew every time: it counts by its bytes, not by that folder
        archive = Path(args.ssp).read_bytes()
        name = run_name(name, coupling=args.coupling, engine=args.engine) + _options_suffix(args, archive)
        return _run_and_report(args, name, cfg, roots={system.folder: f"ssp-{file_hash(args.ssp)}"})


def _cmd_export_ssp(args) -> int:
    name, cfg = _config_from_args(args)
    path = export_ssp(cfg, Path(args.out), name=name)
    print(path)
    return 0


def _cmd_export_osp(args) -> int:
    name, cfg = _config_from_args(args)
    path = export_osp(cfg, Path(args.out))
    print(path)
    return 0


def _cmd_sweep(args) -> int:
    """``crane sweep``: the command's options go to :func:`orchestration.studies.sweep.run_sweep`."""
    return run_sweep(args.config, workers=args.workers, scheduler=args.scheduler, out=args.out, runs=args.runs)


def _cmd_benchmark(args) -> int:
    return run_benchmark_command(args)


def _cmd_env(args) -> int:
    """What a non-Python FMI tool needs in its environment to load these FMUs."""
    py = host_python()
    if py["libpython"] is None:
        raise ConfigError(f"this Python ({sys.executable}) has no shared libpython to preload; "
                          "FMI tools written in C/C++ need a Python built with --enable-shared")
    print(f"export LD_PRELOAD={py['libpython']}")
    print(f"export PYTHONPATH={py['paths'][0]}")
    return 0


def _cmd_plot(args) -> int:
    """Redraw the figures of a run folder; a failed run's partial results are drawn as such."""
    folder = Path(args.dir)
    complete, partial = folder / output.RESULTS, folder / output.PARTIAL
    if not complete.exists() and not partial.exists():
        raise ConfigError(f"{folder} holds no {output.RESULTS} or {output.PARTIAL} (is it the output folder "
                          "of a crane run?)")
    use_partial = partial.exists() and (not complete.exists()
                                        or partial.stat().st_mtime >= complete.stat().st_mtime)
    bar = Progress(f"plot {folder.name}", unit="figures")       # reading a long run's rows counts too
    with output.RunFolder(folder) as run_folder:
        results = plots.with_run_step(output.read_csv(partial if use_partial else complete), folder / output.METRICS)
        label = f"({folder.name}, partial: {results.steps} steps)" if use_partial else f"({folder.name})"
        try:
            staged, omitted = plots.figures(results, run_folder.path, title=label, fmus=_components_of(folder),
                                            progress=bar)
        finally:
            bar.close()
        if use_partial:     # beside a complete run's figures, never in their place
            staged = {final.with_name(output.PARTIAL_FIGURE_PREFIX + final.name): tmp
                      for final, tmp in staged.items()}
        for final in run_folder.commit(staged):
            print(f"wrote {final}")
    for item in omitted:
        print(f"crane: note: {item['figure']} not drawn: no {', '.join(item['missing'])}", file=sys.stderr)
    return 0


def _recording(args, cfg):
    """``--output-interval`` and ``--record`` (checked by the recorder before the run starts)."""
    if getattr(args, "output_interval", None) is not None:
        cfg = replace(cfg, output_interval=args.output_interval)
    if getattr(args, "record", None):
        cfg = replace(cfg, record=tuple(parse_record(args.record)))
    return cfg


def _pacer(args, cfg):
    """The Pacer of ``--realtime [FACTOR]`` / ``--realtime-strict`` (alone: factor 1), or None."""
    if getattr(args, "realtime", None) is None and not getattr(args, "realtime_strict", False):
        return None
    factor = check_factor(args.realtime if args.realtime is not None else 1.0)
    return Pacer(factor, cfg.step_size, strict=args.realtime_strict, t0=cfg.start_time)


def _components_of(folder: Path):
    """{role: FMU} that ran in a run folder, from its metrics.json (None if it has none)."""
    try:
        return json.loads((folder / "metrics.json").read_text()).get("components")
    except (OSError, ValueError, AttributeError):
        return None


def _cmd_animate(args) -> int:
    """``crane animate RUN_DIR``: a 3D view of the rig from a run's results, as GIF or MP4."""
    folder = Path(args.dir)
    with output.RunFolder(folder) as run_folder:
        bar = Progress(f"animate {folder.name}", unit="frames")
        try:
            path = animate(run_folder.path, out=args.out, speed=args.speed, fps=args.fps, progress=bar)
        finally:
            bar.close()
    print(f"wrote {path}")
    return 0


def _seconds(text: str) -> float:
    """A ``--stop-time`` value: a finite number of seconds (the master checks its range)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of seconds") from None
    if value != value or value in (float("inf"), float("-inf")):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number of seconds")
    return value


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error (the usage is one ``crane -h`` away)."""

    def error(self, message):
        self.exit(2, f"crane: error: {message}\n")


def make_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="crane", description="3D overhead crane co-simulation "
                                     "(Khatamianfar & Savkin 2019) with FMI 2.0 FMUs", epilog=EXIT_CODES_HELP)
    parser.add_argument("--version", action="version", version=version_text())
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    b = sub.add_parser("build", help="build the project's FMUs into ./fmus of the current folder (or --fmu-dir), their FMI 3.0 builds into its fmi3/")
    b.add_argument("--fmu-dir", "--out", dest="fmu_dir", metavar="DIR",
                   help="folder to write the FMUs to (default: ./fmus of the current folder, or $CRANE_FMU_DIR)")
    b.add_argument("--examples", action="store_true",
                   help="build the third-party examples of examples/ into <fmu-dir>/examples instead")
    b.set_defaults(func=_cmd_build)

    def system_options(p):
        p.add_argument("--trajectory", choices=("fast", "slow"), help="paper trajectory (default fast)")
        p.add_argument("--scenario", choices=("I", "II", "III"), help="paper scenario (default III)")
        p.add_argument("--config", help="TOML scenario file")
        p.add_argument("--fmu-dir", metavar="DIR", help="folder of the project's own FMUs, as crane build writes "
                                                        "them (default: ./fmus of the current folder, or "
                                                        "$CRANE_FMU_DIR)")
        for role in ("plant", "controller", "planner"):
            p.add_argument(f"--{role}", metavar="FMU", help=f"use this FMU as the {role}")
        p.add_argument("--rename", action="append", metavar="ROLE.NAME=CONTRACT",
                       help="map an FMU's own variable name to the contract's, e.g. controller.voltage_x=u_x "
                            "(repeatable)")
        p.add_argument("--allow-unconnected", action="append", metavar="ROLE.INPUT",
                       help="keep this input at its start value on purpose, although a contract signal could "
                            "feed it under another name (repeatable)")
        p.add_argument("--set", action="append", metavar="ROLE.PARAMETER=VALUE",
                       help="set a parameter, e.g. plant.m=1.2 (repeatable; an error if the FMU lacks it)")
        p.add_argument("--output-interval", type=_seconds, metavar="SECONDS",
                       help="record every n-th step only (a whole multiple of the 0.01 s step); the metrics "
                            "still see every step")
        p.add_argument("--record", metavar="PATTERN[,PATTERN]",
                       help="record only the columns <component>.<variable> matching these globs, e.g. "
                            "'plant.*,controller.u_*' (default: all)")
        p.add_argument("--stop-time", type=_seconds, metavar="SECONDS",
                       help="end of the run (default: when the planner reports `finished`, else the "
                            "planner FMU's DefaultExperiment stopTime)")

    def run_options(p):
        p.add_argument("--out", help="output folder")
        p.add_argument("--coupling", choices=("gauss-seidel", "jacobi"), help="default gauss-seidel")
        p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")

    r = sub.add_parser("run", help="run one scenario")
    system_options(r)
    r.add_argument("--ssp", help="run an SSP 1.0 archive (as written by crane export-ssp)")
    r.add_argument("--engine", choices=ENGINES, default="fmpy",
                   help="master: fmpy (ours, default) or libcosim (Jacobi)")
    r.add_argument("--animate", action="store_true", help="also write animation.gif (see crane animate)")
    r.add_argument("--realtime", nargs="?", const="1", metavar="FACTOR",
                   help="pace the steps to the wall clock, FACTOR times real time (default 1; from 0.001 to "
                        "1000); metrics.json reports the late steps, the lateness and the load")
    r.add_argument("--overwrite", action="store_true",
                   help="replace the output folder's run even if another configuration made it (without it "
                        "that is refused, exit 2)")
    r.add_argument("--realtime-strict", action="store_true",
                   help="end the run with an error (exit 1, partial results kept) at the first step that ends "
                        "after its slot (implies --realtime 1 unless --realtime is given)")
    run_options(r)
    r.set_defaults(func=_cmd_run)
    c = sub.add_parser("compare", help="run the paper's six cases and tabulate them beside the paper, or "
                                       "overlay run folders of one's own (RUN_DIR RUN_DIR ...)")
    c.add_argument("runs", nargs="*", metavar="RUN_DIR",
                   help="run folders to overlay (swing, tracking error, voltages) with a table of their "
                        "metrics; nothing runs (default out: results/compare-<run>-vs-<run>)")
    run_options(c)
    c.set_defaults(func=_cmd_compare)
    e = sub.add_parser("export-ssp", help="write the system of a scenario as an SSP 1.0 archive")
    system_options(e)
    e.add_argument("--coupling", choices=("gauss-seidel", "jacobi"), help=argparse.SUPPRESS)
    e.add_argument("--out", default="crane.ssp", help="archive to write (default crane.ssp)")
    e.set_defaults(func=_cmd_export_ssp)
    o = sub.add_parser("export-osp", help="write the system as an OspSystemStructure.xml (FMUs referenced)")
    system_options(o)
    o.add_argument("--coupling", choices=("gauss-seidel", "jacobi"), help=argparse.SUPPRESS)
    o.add_argument("--out", default="OspSystemStructure.xml", help="file to write")
    o.set_defaults(func=_cmd_export_osp)
    sw = sub.add_parser("sweep", help="Monte Carlo study on Dask: one closed-loop run per sample")
    sw.add_argument("--config", required=True, help="TOML sweep file (format: docs/sweeps.md)")
    sw.add_argument("--runs", type=int, default=None, help="number of runs instead of the file's (a new draw "
                                                           "from its seed), e.g. a quick look with --runs 8")
    sw.add_argument("--workers", type=int, default=None, help="local worker processes (default: cores)")
    sw.add_argument("--scheduler", help="address of an existing Dask scheduler (instead of a local cluster)")
    sw.add_argument("--out", help="output folder (default results/sweep-<name>)")
    sw.set_defaults(func=_cmd_sweep)

    bm = sub.add_parser("benchmark", help="anti-sway strategies (paper I-III, ZV/ZVD/EI fixed and scheduled, "
                                          "LQR) on one plant: table, figures, robustness curves on Dask")
    benchmark_arguments(bm)
    bm.set_defaults(func=_cmd_benchmark)
    en = sub.add_parser("env", help="print the environment a C/C++ FMI tool needs to load these FMUs")
    en.set_defaults(func=_cmd_env)
    pl = sub.add_parser("plot", help="redraw the figures of a run folder")
    pl.add_argument("dir")
    pl.set_defaults(func=_cmd_plot)
    an = sub.add_parser("animate", help="a 3D animation of a run: gantry, trolley, rope, load and its path")
    an.add_argument("dir", help="run folder (results.csv or results.partial.csv)")
    an.add_argument("--speed", type=float, default=1.0, help="simulated seconds per second of animation")
    an.add_argument("--fps", type=float, default=25.0, help="frames per second (default 25; a GIF at most 50)")
    an.add_argument("--out", help="file.gif or file.mp4 (MP4 needs ffmpeg; default <dir>/animation.gif)")
    an.set_defaults(func=_cmd_animate)
    describe.add_parser(sub)
    return parser


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = make_parser()
    args = parser.parse_args(argv)
    # what metrics.json records as the command that made a run
    args.command_line = shlex.join(["crane", *map(str, sys.argv[1:] if argv is None else argv)])
    try:
        return args.func(args)
    except (ConfigError, RefusedError) as err:
        print(f"crane: error: {err}", file=sys.stderr)
        return EXIT_REFUSED
    except (SimulationError, PostProcessingError) as err:
        print(f"crane: error: {err}", file=sys.stderr)
        return EXIT_FAILED
    except (RunInterrupted, interrupts.Interrupted) as err:
        print(f"crane: {err}", file=sys.stderr)
        return err.exit_code
    except KeyboardInterrupt:
        print("crane: interrupted", file=sys.stderr)
        return 130
    except Exception as err:  # one readable line, not a trace
        print(f"crane: error: {type(err).__name__}: {err}", file=sys.stderr)
        return 1

