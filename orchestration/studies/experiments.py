"""Experiments: one run into its folder, and the paper's six cases side by side.

:func:`run_case` is what ``crane run`` does (validate, lock the folder, run, commit the
results, then metrics and figures, without ever losing or mixing files); :func:`compare`
is ``crane compare``.  Both are plain functions, for scripts as much as for the CLI.
"""
from __future__ import annotations

import csv
import sys
from pathlib import Path
from typing import Any, Optional, Sequence, TextIO

from orchestration.analysis.facts import wall_time_split
from orchestration.cosim import interrupts
from orchestration.cosim.config import SystemConfig
from orchestration.cosim.engine import Engine
from orchestration.cosim.errors import ConfigError, Interrupted, RunInterrupted, SimulationError
from orchestration.cosim.master import Master
from orchestration.cosim.observers import Observer
from orchestration.cosim.pacing import LiveStatus, Pacer, StatusLine
from orchestration.cosim.progress import Progress
from orchestration.cosim.results import Results
from orchestration.cosim.timing import Timed, spent
from orchestration.crane.naming import case_name
from orchestration.crane.scenarios import paper_case
from orchestration.crane.status import SwingGauge
from orchestration.interop.libcosim import LibcosimMaster
from orchestration.store import folder as output
from orchestration.store.identity import RunIdentity
from orchestration.store.recorder import Recorder, recorded_columns
from orchestration.viz import animate as draw_animation
from orchestration.viz import plots

ENGINES = ("fmpy", "libcosim")


def make_master(cfg: SystemConfig, engine: str = "fmpy") -> Engine:
    """The master of an engine: ours (fmpy) or libcosim's (Jacobi only); both are an
    :class:`orchestration.cosim.engine.Engine`."""
    if engine == "fmpy":
        return Master(cfg)
    if engine == "libcosim":
        return LibcosimMaster(cfg)
    raise ConfigError(f"unknown engine {engine!r}; choose one of {', '.join(ENGINES)}")


class PostProcessingError(Exception):
    """The run completed and its results are kept, but a metric or a figure failed.

    Attributes
    ----------
    message : str
        What failed, and which complete results file stays.
    """

    message: str

    def __init__(self, message: str):
        self.message = message
        super().__init__(message)


class RefusedError(Exception):
    """An FMU refused the configuration while it initialized (a parameter out of its range):
    a refused configuration like a ConfigError, found by the FMU rather than by the CLI.

    Attributes
    ----------
    message : str
        The FMU's refusal, as the simulation error put it.
    """

    message: str

    def __init__(self, message: str):
        self.message = message
        super().__init__(message)


def report_system(master: Engine, stream: Optional[TextIO] = None) -> None:
    """The warnings of a system and the presets it skipped, on stderr."""
    stream = stream if stream is not None else sys.stderr
    report = master.report()
    for warning in report["warnings"]:
        print(f"crane: warning: {warning}", file=stream)
    if report["presets_skipped"]:
        items = ", ".join(f"{s['preset']} ({s['reason']})" for s in report["presets_skipped"])
        print(f"crane: note: presets skipped: {items}", file=stream)


def run_case(name: str, cfg: SystemConfig, out_dir: Path, figures: bool = True, quiet: bool = False,
             engine: str = "fmpy", animate: bool = False, realtime: Optional[Pacer] = None,
             identity: Optional[RunIdentity] = None, overwrite: bool = True,
             progress: Optional[Progress] = None) -> tuple[Results, dict[str, Any], list[Path]]:
    """Run one configuration into ``out_dir``; returns (results, metrics, written paths).

    ``progress``: the bar to show the run on (a part of a longer command's), instead of its own.

    ``identity`` is the run's configuration (default: made from the arguments); the folder
    records it, and unless ``overwrite`` a folder holding another configuration's run is
    refused (ConfigError) before anything in it changes.

    The order makes sure that nothing is lost or mixed (see :mod:`orchestration.store.folder`):

    1. the system is validated, and the recording's options checked against its columns
       (ConfigError), and the folder locked (ConfigError if busy) before anything in it changes;
    2. the FMUs initialize: a refusal there (a parameter an FMU finds out of range) is a
       :class:`RefusedError` and the folder is unchanged;
    3. the run steps with SIGINT/SIGTERM deferred, its rows streamed to a temporary file (every
       ``cfg.output_interval``, the columns ``cfg.record`` selects) while the metrics are
       computed from every step; a failure or an interrupt leaves ``results.partial.csv`` and
       ``error.txt`` beside the earlier run's files;
    4. ``results.csv`` is committed as soon as the stepping completed, then the metrics and
       figures are written: a failure there keeps it, writes ``error.txt`` and raises
       :class:`PostProcessingError`.

    Both engines are driven alike: the recorder, the progress bar and, with ``realtime`` (a
    :class:`~orchestration.cosim.pacing.Pacer`), the pacer and its status line are the run's
    observers.  The returned Results hold the (bounded, possibly decimated) rows the figures are
    drawn from.
    """
    if realtime is not None and engine != "fmpy":
        raise ConfigError(f"--realtime paces the fmpy engine only, not {engine}")
    master = make_master(cfg, engine)
    recorder = Recorder(Path(out_dir) / output.RESULTS, cfg.step_size, cfg.start_time,
                        output_interval=cfg.output_interval, record=cfg.record)
    recorder.check(recorded_columns(master))
    if identity is None:
        pacing = None if realtime is None else {"factor": realtime.factor, "strict": realtime.strict}
        identity = RunIdentity.of(cfg, engine, pacing, figures)
    with interrupts.deferred(), output.RunFolder(out_dir, identity, overwrite) as folder:
        if not quiet:
            report_system(master)
        bar = progress if progress is not None else Progress(name)
        bar.end_column = _end_column(cfg)
        results = _step(master, _observers(recorder, quiet, realtime, bar, name), recorder, folder)
        folder.remove_earlier_run()
        final = recorder.finish(folder.file(output.RESULTS))
        folder.record_identity()
        shown, metrics, staged = _post_process(name, cfg, engine, master, results, recorder, folder, final,
                                               figures)
        written = folder.commit(staged) + [final]
        if animate:
            written.append(_animation(name, cfg, folder, shown, quiet))
        _completed_check(cfg, results)
    return shown, metrics, written


def _end_column(cfg: SystemConfig) -> Optional[str]:
    """The output that tells when a run that stops on a condition is expected to end (its
    configuration's ``stop_estimate``, the planner's end of its moves), for the progress bar."""
    if cfg.stop_time is not None or cfg.stop_estimate is None:
        return None
    return ".".join(cfg.stop_estimate)


def _observers(recorder: Recorder, quiet: bool, realtime: Optional[Pacer], bar: Progress,
               name: str) -> list[Observer]:
    """The observers of a ``crane run``: the recorder, then the progress bar, or the pacer and its
    status line (simulated time, real-time factor, the load's swing, late steps) instead of it."""
    # each timed apart, so that the metrics tell the stepping from the writing, pacing, showing
    timed = Timed(recorder, "recording")
    if realtime is None:
        return [timed] if quiet else [timed, Timed(bar, "display")]
    # the pacer asks for small windows, so that each hand-over of rows to the recorder stays
    # well inside one step's slot
    shown: list[Observer] = [] if quiet else [Timed(LiveStatus(realtime, StatusLine(name), [SwingGauge()]),
                                                    "display")]
    return [timed, Timed(realtime, "pacing"), *shown]


def _step(master: Engine, observers: Sequence[Observer], recorder: Recorder, folder: output.RunFolder) -> Results:
    """The run, its rows in the recorder; what a failure or an interrupt leaves in the folder."""
    try:
        results = master.run(observers)
        results.meta["observers_s"] = spent(observers)
    except (SimulationError, RunInterrupted) as err:
        if isinstance(err, SimulationError) and err.during_startup:
            recorder.abandon(None)
            raise RefusedError(str(err)) from None
        kept = recorder.abandon(folder.file(output.PARTIAL)) is not None
        folder.fail(str(err), keep_partial=kept)
        raise
    except BaseException:
        recorder.abandon(None)
        raise
    # a signal after the last step is found by the post-processing: the run itself completed
    return results


def _post_process(name: str, cfg: SystemConfig, engine: str, master: Engine, results: Results,
                  recorder: Recorder, folder: output.RunFolder, final: Path, figures: bool
                  ) -> tuple[Results, dict[str, Any], dict[Path, Path]]:
    """The metrics and the figures of a completed run, staged in the folder: (the figures' rows,
    metrics, {final path: staged file}); a failure keeps ``final`` and says so."""
    try:
        interrupts.check()
        system = master.report()
        identity = folder.identity
        metrics = {"name": name, "command": identity.command if identity else None,
                   "config_hash": identity.config_hash if identity else None,
                   "engine": engine, "coupling": results.meta.get("coupling", cfg.coupling),
                   "components": {k: str(v) for k, v in cfg.components.items()},
                   "warnings": system["warnings"], "presets_skipped": system["presets_skipped"],
                   "renames": system["renames"], "stop_rule": system["stop"], **recorder.metrics(results)}
        metrics["time_s"] = wall_time_split(results)
        if "realtime" in results.meta:
            metrics["realtime"] = results.meta["realtime"]
        shown = recorder.figure_results(results)
        staged: dict[Path, Path] = {}
        if figures:
            drawn, omitted = plots.figures(shown, folder.path, title=f"({name})", fmus=cfg.components)
            staged.update(drawn)
            metrics["figures_omitted"] = omitted
        staged[folder.file(output.METRICS)] = output.write_json(metrics, folder.file(output.METRICS))
        interrupts.check()
    except Interrupted as stop:
        message = (f"interrupted after the run completed, before its metrics and figures were written; "
                   f"{final} is complete")
        folder.fail(message, earlier_note=False)
        raise RunInterrupted(_end(cfg, results), stop.signum, completed=True) from None
    except Exception as err:  # the completed run stays; the failure is reported, not hidden
        message = f"post-processing failed ({type(err).__name__}: {err}); {final} is complete"
        folder.fail(message, earlier_note=False)
        raise PostProcessingError(message) from None
    return shown, metrics, staged


def _end(cfg: SystemConfig, results: Results) -> float:
    """The time the completed run ended at [s]: t_0 + N h after its N steps."""
    return cfg.start_time + results.steps * cfg.step_size


def _completed_check(cfg: SystemConfig, results: Results) -> None:
    """:class:`RunInterrupted` (completed) for a signal that came while the run's last files were written."""
    signum = interrupts.pending()
    if signum is not None:
        raise RunInterrupted(_end(cfg, results), signum, completed=True)


def _animation(name: str, cfg: SystemConfig, folder: output.RunFolder, shown: Results, quiet: bool) -> Path:
    bar = Progress(f"{name} animation", unit="frames") if not quiet else None
    try:
        return draw_animation(folder.path, results=shown, fmus=cfg.components, title=f"({name})", progress=bar)
    finally:
        if bar:
            bar.close()


#: what the paper reports (section 6.2, Figs 10-13); None where it gives no number
PAPER = {
    ("fast", "I"): {"peak_swing_deg": "~5", "end_error_mm": "> 1 (clearly worse)"},
    ("fast", "II"): {"peak_swing_deg": "~5", "end_error_mm": "< 1"},
    ("fast", "III"): {"peak_swing_deg": "~2", "end_error_mm": "< 1"},
    ("slow", "I"): {"peak_swing_deg": "largest of slow (Fig. 11a)", "end_error_mm": "> 1 (worse)"},
    ("slow", "II"): {"peak_swing_deg": "reduced (Fig. 11b)", "end_error_mm": "< 1"},
    ("slow", "III"): {"peak_swing_deg": "smallest of slow (Fig. 11c)", "end_error_mm": "< 1"},
}


def compare(out: Path, coupling: str = "gauss-seidel", figures: bool = True) -> list[Path]:
    """The paper's six cases, each in its own folder under ``out``, and the table beside the
    paper's numbers (``compare.csv``, ``compare.md``, ``fig11_swing_by_scenario.png``); returns
    the files written."""
    with interrupts.deferred():          # a Ctrl-C between two cases stops at the next one's start
        runs, rows = _paper_cases(out, coupling, figures)
        with output.RunFolder(out) as folder:
            header = list(rows[0])
            tmp_csv = folder.file(".compare.csv.tmp")
            with open(tmp_csv, "w", newline="") as f:
                writer = csv.DictWriter(f, fieldnames=header)
                writer.writeheader()
                writer.writerows(rows)
            lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
            lines += ["| " + " | ".join(str(r[h]) for h in header) + " |" for r in rows]
            tmp_md = folder.file(".compare.md.tmp")
            tmp_md.write_text("\n".join(lines) + "\n")
            tmp_png = plots.compare_swing(runs, folder.file("fig11_swing_by_scenario.png"))
            interrupts.check()
            staged = {folder.file(name): tmp for name, tmp in (("fig11_swing_by_scenario.png", tmp_png),
                                                              ("compare.md", tmp_md), ("compare.csv", tmp_csv))}
            return folder.commit(staged)


def _paper_cases(out: Path, coupling: str, figures: bool):
    """Run the six cases into ``out/<case>``; returns ({case: Results}, table rows)."""
    runs, rows = {}, []
    cases = [(trajectory, scenario) for trajectory in ("slow", "fast") for scenario in ("I", "II", "III")]
    bar = Progress("compare")                 # one bar over the six runs
    for i, (trajectory, scenario) in enumerate(cases):
        name = case_name(trajectory, scenario)
        cfg = paper_case(trajectory, scenario, coupling=coupling)
        results, m, _ = run_case(name, cfg, out / name, figures=figures,
                                 progress=bar.part(i, len(cases), label=f"compare {name}"))
        runs[name] = results
        paper = PAPER[(trajectory, scenario)]
        rows.append({
            "case": name,
            "paper_peak_swing_deg": paper["peak_swing_deg"],
            "sim_peak_swing_deg": round(m["peak_swing_deg"], 2),
            "sim_swing_amplitude_end_constant_deg": round(m["max_swing_amplitude_end_constant_deg"], 2),
            "paper_end_error_mm": paper["end_error_mm"],
            "sim_end_error_mm": round(m["max_end_of_transition_error_mm"], 3),
            "sim_rms_tracking_moving_mm_x": round(m["rms_tracking_error_moving_mm"]["x"], 2),
            "sim_rms_tracking_moving_mm_y": round(m["rms_tracking_error_moving_mm"]["y"], 2),
            "paper_max_u_V": "within +-24",
            "sim_max_u_V": round(max(m["max_abs_u_V"].values()), 1),
            "paper_observer_error_deg": "+-0.1 (vs encoder)",
            "sim_observer_error_deg": round(m["max_swing_observer_error_deg"], 3),
            "sim_observer_error_vs_encoder_deg": round(m["max_swing_observer_error_vs_encoder_deg"], 3),
            "replanned_zones": m["replan_count"],
        })
        bar.clear()                           # the line is the table's, on stdout
        print(f"{name}: peak swing {m['peak_swing_deg']:.2f} deg, end error "
              f"{m['max_end_of_transition_error_mm']:.3f} mm, max |u| {max(m['max_abs_u_V'].values()):.1f} V")
    return runs, rows
