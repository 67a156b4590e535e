"""A 3D animation of a run: ``animate(run_dir)``.

It reads a run folder's ``results.csv`` (or its ``results.partial.csv``; the title then says
"partial") and writes ``animation.gif`` beside it, or an MP4 when the output name ends in
``.mp4`` and ffmpeg is on PATH.  What a frame shows and how it is drawn is in
:mod:`orchestration.viz.scene`, how the frames are encoded in :mod:`orchestration.viz.writers`.

The output is written under a temporary name (``.<name>.tmp``) and renamed when it is whole.
"""
from __future__ import annotations

import json
import math
import shutil
from pathlib import Path
from typing import Callable, Optional

from orchestration.cosim.errors import ConfigError
from orchestration.cosim.results import Results
from orchestration.store import folder as output
from orchestration.store.files import commit, staged_path
from orchestration.viz.layout import heading
from orchestration.viz.scene import Scene
from orchestration.viz.writers import GifWriter, Mp4Writer, palette_of

__all__ = ["DEFAULT_NAME", "GIF_MAX_FPS", "animate"]

#: the animation's file name in a run folder (a partial run's carries the partial prefix)
DEFAULT_NAME = "animation.gif"
#: a GIF frame lasts a whole number of 1/100 s, and viewers slow frames under 2/100 s down
GIF_MAX_FPS = 50.0


def _source(run_dir: Path) -> tuple[Path, bool]:
    """(CSV to animate, partial?) of a run folder, or of a results CSV named directly.

    A folder with both files: the partial results when they are at least as new as the complete
    ones (a later run failed there), as ``crane plot`` does.
    """
    run_dir = Path(run_dir)
    if run_dir.is_file():
        return run_dir, run_dir.name == output.PARTIAL
    complete, partial = run_dir / output.RESULTS, run_dir / output.PARTIAL
    if not complete.exists() and not partial.exists():
        raise ConfigError(f"{run_dir} holds no {output.RESULTS} or {output.PARTIAL} (is it the output folder "
                          "of a crane run?)")
    use_partial = partial.exists() and (not complete.exists() or partial.stat().st_mtime >= complete.stat().st_mtime)
    return (partial, True) if use_partial else (complete, False)


def _check_number(name: str, value, upper: Optional[float] = None) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ConfigError(f"{name} must be a number, not {value!r}") from None
    if not math.isfinite(v) or v <= 0:
        raise ConfigError(f"{name} must be a finite number > 0, not {value!r}")
    if upper is not None and v > upper:
        raise ConfigError(f"{name} = {v:g} is above {upper:g}")
    return v


def _components(csv_path: Path) -> dict:
    """{role: FMU} of a complete run, from its metrics.json (empty if unknown)."""
    metrics = csv_path.parent / output.METRICS
    if csv_path.name != output.RESULTS or not metrics.exists():
        return {}
    try:
        return json.loads(metrics.read_text()).get("components") or {}
    except (OSError, ValueError, AttributeError):
        return {}


def animate(run_dir: str | Path, out: Optional[str | Path] = None, speed: float = 1.0, fps: float = 25.0,
            progress: Optional[Callable[[int, int], None]] = None, *, title: Optional[str] = None,
            fmus: Optional[dict] = None, results: Optional[Results] = None) -> Path:
    """Write the animation of a run; returns its path.

    Parameters
    ----------
    run_dir : path
        A run folder holding ``results.csv`` or ``results.partial.csv`` (or one of these files).
    out : path, optional
        ``*.gif`` (default: ``<run_dir>/animation.gif``, ``partial-animation.gif`` for partial
        results) or ``*.mp4`` (needs ffmpeg on PATH).
    speed : float
        Simulated seconds per second of animation.
    fps : float
        Frames per second of the animation (at most 50 for a GIF).
    progress : callable, optional
        ``progress(frame, total)`` after every frame written, frame = 1 .. total.
    title : str, optional
        Text after "Overhead crane" in the title; default ``(<folder name>)``, with "partial" for
        partial results, then the FMUs that ran when they are not the project's own.
    fmus : dict, optional
        ``{role: FMU path or file name}`` that ran (default: the ``components`` of the folder's
        ``metrics.json``); see :func:`orchestration.viz.layout.foreign_fmus`.
    results : Results, optional
        The run's results when the caller has them (they are then not read from the CSV, which
        must still be there: it says whether the results are partial).

    Raises :class:`ConfigError` (one readable line) for a missing run, a bad speed, fps or file
    name, an MP4 without ffmpeg, or results without the trolley's position.
    """
    csv_path, partial = _source(Path(run_dir))
    folder = csv_path.parent
    speed = _check_number("speed", speed)
    fps = _check_number("fps", fps)
    out = _output(out, folder, partial, fps)
    results = _results(csv_path, results)
    if title is None:
        title = f"({folder.name}, partial: {results.steps} steps)" if partial else f"({folder.name})"
    title = heading("", title, _components(csv_path) if fmus is None else fmus)
    scene = Scene(results, title=title, fps=fps, speed=speed)
    try:
        _write(scene, staged_path(out), out.suffix.lower(), fps, progress)
    finally:
        scene.close()
    return commit(staged_path(out), out)


def _output(out: Optional[str | Path], folder: Path, partial: bool, fps: float) -> Path:
    """The animation's file: ``out``, else the default name in ``folder``; ConfigError for a file
    that cannot be written (its kind, ffmpeg for an MP4, a GIF's frame rate, its folder)."""
    if out is None:
        prefix = output.PARTIAL_FIGURE_PREFIX if partial else ""
        out = folder / (prefix + DEFAULT_NAME)
    out = Path(out)
    kind = out.suffix.lower()
    if kind not in (".gif", ".mp4"):
        raise ConfigError(f"the animation is written as .gif or .mp4, not {out.name!r}")
    if kind == ".mp4" and shutil.which("ffmpeg") is None:
        raise ConfigError(f"writing {out.name} needs ffmpeg on PATH, and there is none; "
                          "install ffmpeg or write a .gif")
    if kind == ".gif" and fps > GIF_MAX_FPS:
        raise ConfigError(f"fps = {fps:g} is too high for a GIF (at most {GIF_MAX_FPS:g}: a GIF frame lasts "
                          "a whole number of 1/100 s and viewers slow shorter frames down); write an .mp4")
    if not out.parent.is_dir():
        raise ConfigError(f"cannot write {out}: {out.parent} is not a folder")
    return out


def _results(csv_path: Path, results: Optional[Results]) -> Results:
    """The results to animate: ``results``, else read from ``csv_path``; ConfigError without rows."""
    if results is None:
        try:
            results = output.read_csv(csv_path)
        except (OSError, ValueError, IndexError) as err:
            raise ConfigError(f"cannot read {csv_path}: {err}") from None
    if results.data.ndim != 2 or results.data.shape[0] == 0:
        raise ConfigError(f"{csv_path} holds no rows to animate")
    return results


def _write(scene: Scene, tmp: Path, kind: str, fps: float, progress: Optional[Callable[[int, int], None]]) -> None:
    """Every frame of ``scene`` into ``tmp`` (a GIF or, for ``kind`` ".mp4", an MP4); nothing is
    left of ``tmp`` if it fails."""
    total = len(scene)
    writer: GifWriter | Mp4Writer
    if kind == ".gif":
        picks = sorted({0, total // 4, total // 2, (3 * total) // 4, total - 1})
        writer = GifWriter(fps, palette_of([scene.render(i).copy() for i in picks]))
    else:
        writer = Mp4Writer(fps)
    try:
        writer.setup(scene.fig, str(tmp), dpi=scene.fig.dpi)
        for i in range(total):
            scene.render(i)
            writer.grab_frame()
            if progress is not None:
                progress(i + 1, total)
        writer.finish()
    except BaseException:
        writer.abandon()
        tmp.unlink(missing_ok=True)
        raise
