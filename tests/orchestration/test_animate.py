"""``orchestration.viz.animate`` (:mod:`orchestration.viz.animation`, :mod:`orchestration.viz.scene`): frames
drawn where the camera says, their number, partial runs, refusals.

The run is synthetic (0.4 s at h = 0.01 s): the trolley moves diagonally, the rope shortens and
the load swings, so the load crosses a good part of the frame.  Its recorded position is the
plant's formula applied to that state.  The load marker is found in the GIF's frames by its
colour, which no other artist uses.
"""
import json
import math
import os

import numpy as np
import pytest
from mpl_toolkits.mplot3d import proj3d
from PIL import Image

from cranefmi import contract
from orchestration.cosim.errors import ConfigError
from orchestration.cosim.results import Results
from orchestration.store import folder as output
from orchestration.viz import animation as anim
from orchestration.viz.scene import LOAD_COLOUR, frame_count, frame_times, project

H = 0.01
N = 40                                     # rows 0..40: 0.4 s


def c(name):
    return contract.column(name)


def state(t):
    x, y = 0.1 + 2.0 * t, 0.2 + 1.2 * t
    l = 0.4 - 0.25 * t
    tx, ty = 0.35 * np.sin(9.0 * t), 0.25 * np.cos(7.0 * t)
    return x, y, l, tx, ty


def load_of(x, y, l, tx, ty):
    return x + l * np.sin(tx) * np.cos(ty), y + l * np.sin(ty), -l * np.cos(tx) * np.cos(ty)


def columns(t=None):
    t = H * np.arange(N + 1) if t is None else t
    x, y, l, tx, ty = state(t)
    lx, ly, lz = load_of(x, y, l, tx, ty)
    zone = np.r_[1, np.where(t[1:] < 0.15, 1, np.where(t[1:] < 0.3, 2, 3))]      # sample k in row k+1
    return {c("x"): x, c("y"): y, c("l"): l, c("theta_x"): tx, c("theta_y"): ty,
            c("x_meas"): x, c("y_meas"): y,
            c("load_x"): lx, c("load_y"): ly, c("load_z"): lz,
            c("x_ref"): np.r_[x[0], x[1:] + 0.01], c("y_ref"): np.r_[y[0], y[1:] - 0.01],   # reference of sample k
            c("zone"): zone.astype(float)}


def results(drop=(), cols=None):
    cols = columns() if cols is None else cols
    names = [k for k in cols if k not in set(drop)]
    return Results(time=H * np.arange(N + 1), columns=names, data=np.column_stack([cols[k] for k in names]),
                   complete=True, wall_time=0.0, steps=N, meta={"step_size": H})


def run_folder(tmp_path, r=None, name=output.RESULTS, folder="run"):
    out = tmp_path / folder
    out.mkdir(exist_ok=True)
    os.replace(output.write_csv(results() if r is None else r, out / name), out / name)
    return out


def gif_frames(path):
    im = Image.open(path)
    frames = []
    for i in range(im.n_frames):
        im.seek(i)
        frames.append(np.asarray(im.convert("RGB")).astype(int))
    return frames, im


def legend_pixels(scene):
    """(columns, rows) slices of the legend, whose load entry has the load's colour."""
    box = scene.fig.legends[0].get_window_extent()
    return (slice(int(box.x0) - 1, int(box.x1) + 2),
            slice(int(scene.height - box.y1) - 1, int(scene.height - box.y0) + 2))


def marker_centre(frame, colour=LOAD_COLOUR, tol=40, outside=None):
    rgb = np.array([int(colour[i:i + 2], 16) for i in (1, 3, 5)])
    mask = np.abs(frame - rgb).max(axis=-1) <= tol
    if outside is not None:
        cols, rows = outside
        mask[rows, cols] = False
    rows, cols = np.nonzero(mask)
    assert rows.size > 20, "the load marker is not in the frame"
    return np.array([cols.mean() + 0.5, rows.mean() + 0.5]), rows.size


# -- the load is drawn where the camera projects it ---------------------------------------------------
def test_load_marker_follows_the_projection_of_the_load(tmp_path):
    folder = run_folder(tmp_path)
    path = anim.animate(folder, fps=10)
    assert path == folder / "animation.gif" and not list(folder.glob(".*.tmp"))
    frames, im = gif_frames(path)
    assert im.size == (576, 432)
    r = output.read_csv(folder / output.RESULTS)
    scene = anim.Scene(r, fps=10)
    legend = legend_pixels(scene)
    times = frame_times(0.0, 0.4, fps=10)
    assert len(frames) == len(times) == 5
    expected = project(np.column_stack(load_of(*state(times))), scene.camera)
    found = np.array([marker_centre(f, outside=legend)[0] for f in frames])
    assert np.max(np.hypot(*(found - expected).T)) < 1.5, (found, expected)
    # the load really moves across the frame: the check is not one spot five times
    assert np.hypot(*(expected[-1] - expected[0])) > 80


def test_project_is_matplotlibs_projection():
    scene = anim.Scene(results())
    ax = scene.ax
    pts = np.random.default_rng(1).uniform([0, 0, -0.5], [1, 1, 0], size=(20, 3))
    xs, ys, _ = proj3d.proj_transform(pts[:, 0], pts[:, 1], pts[:, 2], ax.get_proj())
    display = ax.transData.transform(np.column_stack([xs, ys]))
    uv = project(pts, scene.camera)
    assert np.allclose(uv[:, 0], display[:, 0]) and np.allclose(uv[:, 1], scene.height - display[:, 1])
    assert np.allclose(project(pts[0], scene.camera), uv[0])
    scene.close()


def test_load_computed_from_the_swing_angles_when_not_recorded(tmp_path):
    r = results(drop=[c("load_x"), c("load_y"), c("load_z")])
    scene = anim.Scene(r)
    assert scene.motion.load_source.startswith("computed from plant.x, plant.y, plant.l")
    assert np.allclose(scene.motion.load, np.column_stack(load_of(*state(r.time))), atol=1e-15)
    scene.close()
    # neither: no rope, no load, no trace; the trolley and the reference still move
    bare = results(drop=[c("load_x"), c("load_y"), c("load_z"), c("theta_x"), c("theta_y")])
    scene = anim.Scene(bare)
    assert scene.load is None and scene.rope is None and scene.trace is None and scene.ghost is not None
    scene.close()
    path = anim.animate(run_folder(tmp_path, bare), fps=10)
    frames, _ = gif_frames(path)
    assert len(frames) == 5
    rgb = np.array([int(LOAD_COLOUR[i:i + 2], 16) for i in (1, 3, 5)])
    assert not any((np.abs(f - rgb).max(axis=-1) <= 40).any() for f in frames)       # nor in the legend


# -- frames --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("fps, speed, frames", [(10, 1.0, 5), (10, 2.0, 3), (10, 0.5, 9), (25, 1.0, 11)])
def test_frame_count_is_duration_times_fps_over_speed_plus_one(tmp_path, fps, speed, frames):
    assert frame_count(0.4, fps, speed) == frames == math.floor(0.4 * fps / speed + 1e-9) + 1
    calls = []
    path = anim.animate(run_folder(tmp_path), out=tmp_path / "a.gif", fps=fps, speed=speed,
                        progress=lambda i, n: calls.append((i, n)))
    assert calls == [(i, frames) for i in range(1, frames + 1)]
    im = Image.open(path)
    assert im.n_frames == frames                          # even frames that hold the same sample
    durations = []
    for i in range(im.n_frames):
        im.seek(i)
        durations.append(im.info["duration"])
    assert sum(durations) == pytest.approx(1000 * frames / fps, abs=10)
    t = frame_times(0.0, 0.4, fps, speed)
    assert t[0] == 0.0 and t[-1] <= 0.4 + 1e-12 and np.allclose(np.diff(t), speed / fps)


def test_zone_and_clock_in_the_corner():
    scene = anim.Scene(results(), fps=10)
    scene.render(2)                                        # t = 0.2 s: sample 20, constant velocity
    assert scene.clock.get_text() == "t = 0.20 s" and scene.zone.get_text() == "constant velocity"
    scene.render(0)
    assert scene.zone.get_text() == "accelerating"
    scene.close()
    scene = anim.Scene(results(drop=[c("zone")]), fps=10)
    assert scene.zone is None
    scene.close()
    # slow motion: the clock shows enough decimals for every frame to differ
    scene = anim.Scene(results(), fps=25, speed=0.2)
    scene.render(1)
    assert scene.clock.get_text() == "t = 0.008 s"
    scene.close()


# -- partial runs ----------------------------------------------------------------------------------------
def test_a_partial_folder_is_animated_as_such(tmp_path, monkeypatch):
    titles = []

    class Recording(anim.Scene):
        def __init__(self, results, title="", **kw):
            titles.append(title)
            super().__init__(results, title=title, **kw)

    monkeypatch.setattr(anim, "Scene", Recording)
    folder = run_folder(tmp_path, name=output.PARTIAL)
    path = anim.animate(folder, fps=10)
    assert path == folder / (output.PARTIAL_FIGURE_PREFIX + anim.DEFAULT_NAME)
    assert "partial" in titles[-1] and "run" in titles[-1]
    assert Image.open(path).n_frames == 5
    # a complete run: no "partial" in the title
    anim.animate(run_folder(tmp_path, folder="done"), fps=10)
    assert "partial" not in titles[-1]


def test_foreign_fmus_are_named_in_the_title(tmp_path, monkeypatch):
    titles = []
    real = anim.Scene

    def recording(results, title="", **kw):
        titles.append(title)
        return real(results, title=title, **kw)

    monkeypatch.setattr(anim, "Scene", recording)
    folder = run_folder(tmp_path)
    (folder / output.METRICS).write_text(json.dumps({"components": {
        "planner": "/x/fmus/CranePlanner.fmu", "controller": "/x/fmus/CraneController.fmu", "plant": "/y/Linear.fmu"}}))
    anim.animate(folder, fps=10)
    assert titles[-1] == "(run)\nFMUs: plant = Linear.fmu"
    # what ran, from the caller, and the results it has
    anim.animate(folder, fps=10, fmus={"controller": "x/Ctl.fmu"}, title="(t)", results=results())
    assert titles[-1] == "(t)\nFMUs: controller = Ctl.fmu"
    anim.animate(folder, fps=10, fmus={})
    assert titles[-1] == "(run)"


# -- refusals --------------------------------------------------------------------------------------------
def test_refusals(tmp_path, monkeypatch):
    folder = run_folder(tmp_path)
    monkeypatch.setattr(anim.shutil, "which", lambda name: None)
    with pytest.raises(ConfigError, match="needs ffmpeg on PATH"):
        anim.animate(folder, out=tmp_path / "a.mp4")
    for bad in (dict(out=tmp_path / "a.avi"), dict(speed=0), dict(speed=float("nan")), dict(speed=-1),
                dict(fps=0), dict(fps=60), dict(fps="fast"), dict(out=tmp_path / "no" / "a.gif")):
        with pytest.raises(ConfigError):
            anim.animate(folder, **bad)
    with pytest.raises(ConfigError, match="holds no results.csv or results.partial.csv"):
        anim.animate(tmp_path / "empty")
    nowhere = run_folder(tmp_path, results(drop=[c("x"), c("x_meas")]), folder="nox")
    with pytest.raises(ConfigError, match=r"plant\.x or plant\.x_meas"):
        anim.animate(nowhere)
    assert sorted(p.name for p in tmp_path.rglob("*") if p.suffix in (".gif", ".mp4", ".tmp")) == []


def test_an_interrupted_render_leaves_no_file(tmp_path):
    folder = run_folder(tmp_path)

    def stop(i, n):
        if i == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        anim.animate(folder, fps=10, progress=stop)
    assert sorted(p.name for p in folder.iterdir()) == [output.RESULTS]


@pytest.mark.skipif(anim.shutil.which("ffmpeg") is None, reason="ffmpeg is not on PATH")
def test_mp4_with_ffmpeg(tmp_path):
    path = anim.animate(run_folder(tmp_path), out=tmp_path / "a.mp4", fps=10)
    assert path.stat().st_size > 0 and path.read_bytes()[4:8] == b"ftyp"
