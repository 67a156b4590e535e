"""The animation's scene: the rig, the trolley, the rope, the load and the load's path, frame by frame.

What a frame shows
    The gantry (four posts, two rails along x and the bridge, which travels in x with the
    trolley), the trolley at (x, y) on the bridge (z = 0), the rope down to the load, the load
    (``plant.load_x/y/z``, else computed from x, y, l and the swing angles as the plant does,
    else no rope and no load), the fading trace of the load's last :data:`TRACE_S` seconds,
    the trolley's reference (``planner.x_ref``, ``planner.y_ref``) as a hollow ghost marker, and
    in the top-left corner the clock and the planner's zone (when ``planner.zone`` is recorded).

Frames
    Frame i shows the run at t_i = t_0 + i * speed / fps, for i = 0 .. N - 1 with
    N = floor((t_end - t_0) * fps / speed) + 1 (the first frame is t_0, the last is at or just
    before t_end): :func:`frame_times`.  The plant's state at t_i is interpolated linearly
    between its rows (row k is the state at t_k); the planner's reference and zone of sample k,
    recorded in row k + 1, hold over [t_k, t_k+1) (the reference is interpolated, the zone held).

Rendering
    The camera never moves, so the static scene (axes, panes, gantry posts and rails, legend,
    title) is drawn once and copied; each frame restores that background and draws only the
    moving artists, updated in place, on the Agg canvas of the scene's own figure (no pyplot).
    :func:`project` maps points of the rig to the pixels of a frame with the scene's
    :class:`Camera`, matplotlib's own 3D projection (``Axes3D.M``) followed by the axes'
    ``transData``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, cast

import numpy as np
import numpy.typing as npt
from matplotlib.artist import Artist
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.text import Text
from mpl_toolkits.mplot3d import Axes3D, art3d
from mpl_toolkits.mplot3d.art3d import Line3D, Line3DCollection

from orchestration.cosim.errors import ConfigError
from orchestration.cosim.results import Results
from orchestration.viz.signals import column, load_position

__all__ = ["ZONE_NAMES", "TRACE_S", "FIGSIZE", "DPI", "LOAD_COLOUR", "TRACE_COLOUR", "TROLLEY_COLOUR",
           "REFERENCE_COLOUR", "FRAME_COLOUR", "Camera", "project", "frame_count", "frame_times", "Motion", "Scene"]

#: names of the planner's zones
ZONE_NAMES = {0: "rest", 1: "accelerating", 2: "constant velocity", 3: "decelerating"}
#: the load's trace covers this many seconds before the frame's time
TRACE_S = 6.0
#: frame size [inches] and resolution: 576 x 432 pixels, even for the video codecs
FIGSIZE = (6.4, 4.8)
DPI = 90

#: colours of the artists; the load's is used by nothing else (a test finds it in the frames)
LOAD_COLOUR = "#e6001a"
TRACE_COLOUR = (0.12, 0.35, 0.85)
TROLLEY_COLOUR = "#1f4e79"
REFERENCE_COLOUR = "#2ca02c"
FRAME_COLOUR = "0.35"


# -- projection --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Camera:
    """Where a point of the rig lands in a frame.

    ``proj`` is matplotlib's 4x4 projection of the 3D axes (``Axes3D.M``, i.e. ``get_proj()`` at
    the draw), ``to_display`` the 3x3 affine map of the projected coordinates to display pixels
    (the axes' ``transData``, origin at the bottom-left corner), ``width`` and ``height`` the
    frame's size in pixels.
    """

    proj: np.ndarray
    to_display: np.ndarray
    width: int
    height: int

    @classmethod
    def of(cls, ax: Axes3D) -> "Camera":
        """The camera of a drawn 3D axes."""
        fig = ax.get_figure()
        width, height = (int(round(v)) for v in fig.canvas.get_width_height(physical=True))
        return cls(np.array(ax.M, dtype=float), np.array(ax.transData.get_matrix(), dtype=float), width, height)


def project(points_xyz: npt.ArrayLike, camera: Camera) -> np.ndarray:
    """Pixel coordinates (u, v) of rig points [m] in a frame drawn with ``camera``.

    ``points_xyz`` is one point (3,) or many (N, 3).  u counts from the frame's left edge to the
    right, v from its top edge down, in pixels: the pixel of column i and row j covers
    [i, i + 1) x [j, j + 1).  Same maths as matplotlib's ``proj3d.proj_transform`` then
    ``transData``: homogeneous projection, perspective division, affine map to the display.
    """
    p = np.atleast_2d(np.asarray(points_xyz, dtype=float))
    h = np.column_stack([p, np.ones(len(p))]) @ camera.proj.T
    xy = h[:, :2] / h[:, 3:4]
    disp = np.column_stack([xy, np.ones(len(p))]) @ camera.to_display.T
    uv = np.column_stack([disp[:, 0], camera.height - disp[:, 1]])
    return uv[0] if np.ndim(points_xyz) == 1 else uv


# -- frames ------------------------------------------------------------------------------------------
def frame_count(duration: float, fps: float = 25.0, speed: float = 1.0) -> int:
    """Frames of an animation of ``duration`` simulated seconds: floor(duration * fps / speed) + 1."""
    return int(math.floor(max(duration, 0.0) * fps / speed + 1e-9)) + 1


def frame_times(t0: float, t_end: float, fps: float = 25.0, speed: float = 1.0) -> np.ndarray:
    """The simulated time of every frame: t_0 + i * speed / fps (see the module's docstring)."""
    return t0 + np.arange(frame_count(t_end - t0, fps, speed)) * (speed / fps)


def _clock_decimals(speed: float, fps: float) -> int:
    """Decimals of the clock so that consecutive frames never show the same time."""
    dt = speed / fps
    return max(2, int(math.ceil(-math.log10(dt) - 1e-9)) if dt < 1 else 2)


class Motion:
    """What the animation shows, from the recorded columns, per frame time."""

    def __init__(self, r: Results):
        self.time = np.asarray(r.time, dtype=float)
        cols = {}
        for a in "xy":
            found = next((c for c in (column(a), column(f"{a}_meas")) if r.has(c)), None)
            if found is None:
                raise ConfigError(f"the animation needs the trolley position {column(a)} or {column(a + '_meas')}; "
                                  "neither is recorded")
            cols[a] = r[found]
        self.trolley = np.column_stack([cols["x"], cols["y"], np.zeros(len(self.time))])
        self.load, self.load_source = load_position(r)
        sample_t = self.time[:-1] if len(self.time) > 1 else self.time
        self.reference = None
        if r.has(column("x_ref")) and r.has(column("y_ref")):
            ref = [r[column("x_ref")], r[column("y_ref")]]
            self.reference = (sample_t, [v[1:] if len(v) > 1 else v for v in ref])
        self.zone = None
        if r.has(column("zone")):
            z = r[column("zone")]
            self.zone = (sample_t, (z[1:] if len(z) > 1 else z).astype(int))

    def at(self, t: np.ndarray) -> dict:
        """Per frame time: trolley (n, 3), load (n, 3) or None, reference (n, 3) or None, zone (n,) or None."""
        out: dict[str, Optional[np.ndarray]] = {
            "trolley": np.column_stack([np.interp(t, self.time, self.trolley[:, i]) for i in range(3)])}
        out["load"] = (None if self.load is None else
                       np.column_stack([np.interp(t, self.time, self.load[:, i]) for i in range(3)]))
        if self.reference is not None:
            ts, (xr, yr) = self.reference
            out["reference"] = np.column_stack([np.interp(t, ts, xr), np.interp(t, ts, yr), np.zeros(len(t))])
        else:
            out["reference"] = None
        if self.zone is not None:
            ts, z = self.zone
            k = np.clip(np.searchsorted(ts, t + 1e-9 * max(1.0, abs(ts[-1])), side="right") - 1, 0, len(z) - 1)
            out["zone"] = z[k]
        else:
            out["zone"] = None
        return out

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) corners [m] of everything that moves, the reference included."""
        pts = [self.trolley]
        if self.load is not None:
            pts.append(self.load)
        if self.reference is not None:
            _, (xr, yr) = self.reference
            pts.append(np.column_stack([xr, yr, np.zeros(len(xr))]))
        allp = np.vstack(pts)
        return np.nanmin(allp, axis=0), np.nanmax(allp, axis=0)


class Scene:
    """The figure of the animation with its moving artists; ``render(i)`` draws frame i.

    Built from a run's results; ``camera`` is fixed for every frame, so :func:`project` with it
    gives where any point of the rig is drawn.
    """

    def __init__(self, results: Results, title: str = "", fps: float = 25.0, speed: float = 1.0,
                 trace_s: float = TRACE_S, dpi: int = DPI):
        self.motion = m = Motion(results)
        self.times = frame_times(float(m.time[0]), float(m.time[-1]), fps, speed)
        self.state = m.at(self.times)
        self.trace_s = trace_s
        self.decimals = _clock_decimals(speed, fps)
        # the load's path, subsampled to at most ~150 points over the trace's window
        h = float(np.median(np.diff(m.time))) if len(m.time) > 1 else 0.01
        self._stride = max(1, int(round(trace_s / h / 150)))

        self.fig = fig = Figure(figsize=FIGSIZE, dpi=dpi)
        self.canvas = FigureCanvasAgg(fig)              # fig.canvas, as the Agg canvas it is
        # matplotlib's stubs type add_axes as Axes whatever the projection; "3d" makes an Axes3D
        self.ax = ax = cast("Axes3D", fig.add_axes((0.0, 0.0, 1.0, 0.93), projection="3d"))
        ax.computed_zorder = False                      # the load is drawn above the rope and its trace
        ya, yb = self._rig()
        self._moving_artists(ya, yb)
        self._static_text(title, trace_s)

        self.moving: list[Artist] = [a for a in (self.bridge, self.ghost, self.trace, self.trolley, self.rope,
                                                 self.load, self.clock, self.zone) if a is not None]
        for a in self.moving:
            a.set_visible(False)
        fig.canvas.draw()
        self._background = self.canvas.copy_from_bbox(fig.bbox)
        self.camera = Camera.of(ax)
        for a in self.moving:
            a.set_visible(True)
        self.width, self.height = self.camera.width, self.camera.height

    def _rig(self) -> tuple[float, float]:
        """The 3D box around everything that moves, and the gantry's posts and rails in it;
        returns the y of the two rails (the bridge's ends)."""
        ax = self.ax
        lo, hi = self.motion.bounds()
        span = max(hi[0] - lo[0], hi[1] - lo[1], -lo[2], 0.1)
        pad = 0.15 * span
        x0, x1, y0, y1 = lo[0] - pad, hi[0] + pad, lo[1] - pad, hi[1] + pad
        floor = min(lo[2], 0.0) - pad
        top = 0.08 * span
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_zlim(floor, top)
        ax.set_box_aspect((x1 - x0, y1 - y0, top - floor), zoom=1.15)
        ax.view_init(elev=24, azim=-58)
        ax.set_xlabel("x [m]", fontsize=8, labelpad=-2)
        ax.set_ylabel("y [m]", fontsize=8, labelpad=-2)
        ax.set_zlabel("z [m]", fontsize=8, labelpad=-4)
        ax.tick_params(labelsize=7, pad=-1)
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            axis.set_pane_color((0.97, 0.97, 0.97, 1.0))
        # the 3D box may reach beyond the (square) 2D axes: nothing is clipped to it
        # static: posts and rails of the gantry
        xa, xb = x0 + 0.02 * span, x1 - 0.02 * span
        ya, yb = y0 + 0.02 * span, y1 - 0.02 * span
        static = {"color": FRAME_COLOUR, "zorder": 1, "clip_on": False}
        for xc in (xa, xb):
            for yc in (ya, yb):
                ax.plot([xc, xc], [yc, yc], [floor, 0.0], lw=2.0, **static)
        for yc in (ya, yb):
            ax.plot([xa, xb], [yc, yc], [0.0, 0.0], lw=2.5, **static)
        self._bridge_y = (ya, yb)
        return ya, yb

    def _moving_artists(self, ya: float, yb: float) -> None:
        """The bridge, the reference's ghost, the trolley, and the load's trace, rope and load."""
        ax = self.ax
        self.bridge, = ax.plot([0, 0], [ya, yb], [0, 0], color=TROLLEY_COLOUR, lw=3.0, zorder=2, clip_on=False)
        self.ghost: Optional[Line3D] = None
        if self.state["reference"] is not None:
            self.ghost, = ax.plot([0], [0], [0], "o", ms=11, mfc="none", mec=REFERENCE_COLOUR, mew=1.6, zorder=3,
                                  clip_on=False)
        self.trolley, = ax.plot([0], [0], [0], "s", ms=7, color=TROLLEY_COLOUR, zorder=4, clip_on=False)
        self.rope: Optional[Line3D] = None
        self.load: Optional[Line3D] = None
        self.trace: Optional[Line3DCollection] = None
        if self.state["load"] is not None:
            self.trace = art3d.Line3DCollection([np.zeros((2, 3))], lw=1.6, zorder=5, clip_on=False)
            ax.add_collection3d(self.trace)
            self.rope, = ax.plot([0, 0], [0, 0], [0, -0.1], color="k", lw=1.0, zorder=6, clip_on=False)
            self.load, = ax.plot([0], [0], [0], "o", ms=9, color=LOAD_COLOUR, mec=LOAD_COLOUR, zorder=7,
                                 clip_on=False)

    def _static_text(self, title: str, trace_s: float) -> None:
        """Title, legend and note (drawn once), the clock and the zone (updated per frame)."""
        fig, m = self.fig, self.motion
        fig.text(0.5, 0.975, f"Overhead crane {title}".strip(), ha="center", va="top", fontsize=10)
        handles = [Line2D([], [], marker="s", ls="-", lw=3.0, color=TROLLEY_COLOUR, ms=6, label="bridge, trolley")]
        if self.ghost is not None:
            handles.append(Line2D([], [], marker="o", ls="none", mfc="none", mec=REFERENCE_COLOUR, mew=1.6, ms=9,
                                  label="trolley reference"))
        if self.load is not None:
            handles += [Line2D([], [], marker="o", ls="-", color="k", lw=1.0, mfc=LOAD_COLOUR, mec=LOAD_COLOUR,
                               ms=7, label="rope, load"),
                        Line2D([], [], color=TRACE_COLOUR, lw=1.6, label=f"load path (last {trace_s:g} s)")]
        fig.legend(handles=handles, loc="upper right", fontsize=7, frameon=False, bbox_to_anchor=(0.995, 0.95))
        if self.load is None:
            fig.text(0.01, 0.01, "load not shown: no plant.load_x/y/z, nor l and the swing angles",
                     fontsize=7, ha="left", va="bottom")
        elif m.load_source != "recorded":
            fig.text(0.01, 0.01, f"load {m.load_source}", fontsize=7, ha="left", va="bottom")
        self.clock = fig.text(0.015, 0.93, "", fontsize=9, ha="left", va="top", family="monospace")
        self.zone: Optional[Text] = None
        if self.state["zone"] is not None:
            self.zone = fig.text(0.015, 0.885, "", fontsize=9, ha="left", va="top")

    def __len__(self) -> int:
        return len(self.times)

    def _trace(self, t: float, end: np.ndarray):
        """Segments (n, 2, 3) and colours (n, 4) of the load's path over (t - trace_s, t]."""
        m = self.motion
        assert m.load is not None                       # a trace is drawn with the load only
        first = int(np.searchsorted(m.time, t - self.trace_s, side="right"))
        last = int(np.searchsorted(m.time, t, side="right"))
        idx = np.arange(first, last, self._stride)
        pts = np.vstack([m.load[idx], end[None, :]]) if idx.size else np.vstack([end, end])
        ages = t - np.r_[m.time[idx], t] if idx.size else np.zeros(2)
        segs = np.stack([pts[:-1], pts[1:]], axis=1)
        alpha = np.clip(1.0 - 0.5 * (ages[:-1] + ages[1:]) / self.trace_s, 0.0, 1.0)
        colours = np.column_stack([np.tile(TRACE_COLOUR, (len(segs), 1)), alpha])
        return segs, colours

    def render(self, i: int) -> np.ndarray:
        """Draw frame ``i`` on the canvas; returns the canvas's RGBA pixels (a view, height x width x 4)."""
        s, t = self.state, float(self.times[i])
        x, y, _ = s["trolley"][i]
        canvas = self.canvas
        canvas.restore_region(self._background)
        ya, yb = self._bridge_y
        self.bridge.set_data_3d([x, x], [ya, yb], [0.0, 0.0])
        self.trolley.set_data_3d([x], [y], [0.0])
        if self.ghost is not None:
            xr, yr, _ = s["reference"][i]
            self.ghost.set_data_3d([xr], [yr], [0.0])
        if self.load is not None:
            assert self.trace is not None and self.rope is not None      # made with the load
            p = s["load"][i]
            segs, colours = self._trace(t, p)
            self.trace.set_segments(segs)
            self.trace.set_color(colours)
            self.trace.do_3d_projection()
            self.rope.set_data_3d([x, p[0]], [y, p[1]], [0.0, p[2]])
            self.load.set_data_3d([p[0]], [p[1]], [p[2]])
        self.clock.set_text(f"t = {t:.{self.decimals}f} s")
        if self.zone is not None:
            self.zone.set_text(ZONE_NAMES.get(int(s["zone"][i]), f"zone {int(s['zone'][i])}"))
        for a in self.moving:
            if a is self.clock or a is self.zone:
                self.fig.draw_artist(a)
            else:
                self.ax.draw_artist(a)
        return np.asarray(canvas.buffer_rgba())

    def close(self) -> None:
        self.fig.clear()
