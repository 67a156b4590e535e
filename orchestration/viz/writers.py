"""The animation's writers: frames from the scene's canvas into a GIF or an MP4.

Both follow matplotlib's movie-writer protocol (``setup`` / ``grab_frame`` / ``finish``, and
``abandon`` to stop without a file) and take the frame from the canvas that was just drawn.
GIF (:class:`GifWriter`): Pillow (matplotlib's own dependency) encodes each frame as it comes,
as the part that changed, on one palette fitted to a few frames of the run (:func:`palette_of`),
so memory stays constant and the file small.  MP4 (:class:`Mp4Writer`): matplotlib's
``FFMpegWriter`` with the canvas's RGBA pixels piped to ffmpeg.
"""
from __future__ import annotations

import subprocess
from typing import Any, BinaryIO, Optional, cast

import numpy as np
from matplotlib.animation import AbstractMovieWriter, FFMpegWriter
from matplotlib.backends.backend_agg import FigureCanvasAgg
from PIL import GifImagePlugin, Image

__all__ = ["palette_of", "lookup_table", "GifWriter", "Mp4Writer"]


def palette_of(samples: list[np.ndarray]) -> np.ndarray:
    """At most 255 colours (uint8 (n, 3)) fitted to some frames; index 255 stays free (transparency)."""
    strip = np.concatenate([f[..., :3] for f in samples], axis=0)
    fitted = Image.fromarray(np.ascontiguousarray(strip), "RGB").quantize(
        colors=255, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    colours = fitted.getpalette()
    assert colours is not None                      # a quantized image has a palette
    pal = np.array(colours[:3 * 255], dtype=np.uint8).reshape(-1, 3)
    used = np.unique(np.asarray(fitted))
    return pal[used]


def lookup_table(palette: np.ndarray, bits: int = 6) -> np.ndarray:
    """Nearest palette index of every colour with ``bits`` bits per channel (a flat table)."""
    levels = 1 << bits
    centre = (np.arange(levels) << (8 - bits)) + (1 << (7 - bits))
    grid = np.stack(np.meshgrid(centre, centre, centre, indexing="ij"), axis=-1).reshape(-1, 3).astype(np.float32)
    pal = palette.astype(np.float32)
    out = np.empty(len(grid), dtype=np.uint8)
    step = 16384
    pal_sq = (pal ** 2).sum(1)
    for a in range(0, len(grid), step):
        g = grid[a:a + step]
        d = pal_sq[None, :] - 2.0 * g @ pal.T           # |g - p|^2 - |g|^2
        out[a:a + step] = np.argmin(d, axis=1)
    return out


class GifWriter(AbstractMovieWriter):
    """Matplotlib's movie-writer protocol for a GIF that Pillow encodes frame by frame.

    Each frame is the canvas's RGBA, mapped to one palette (fitted to a few frames of the run)
    through a lookup table; a frame after the first holds only the rectangle that changed,
    with its unchanged pixels transparent.  Every frame is written, even one identical to the
    one before it, so the file has exactly as many frames as were grabbed.
    """

    TRANSPARENT = 255

    def __init__(self, fps: float, palette: np.ndarray):
        # matplotlib's stubs say int; the writers take any rate > 0 (12.5 frames per second)
        super().__init__(fps=fps)  # type: ignore[arg-type]
        self.palette = palette
        self.lut = lookup_table(palette)
        pal = np.zeros((256, 3), dtype=np.uint8)
        pal[:len(palette)] = palette
        # entries no frame maps to (255, the transparent index, among them): colours of their own
        for j in range(len(palette), 256):
            pal[j] = (j, 255 - j, (37 * j) % 256)
        self._pal_bytes = pal.tobytes()
        self.frames = 0
        self._file: Optional[BinaryIO] = None
        self._previous: Optional[np.ndarray] = None
        self._cs = 0                             # centiseconds written so far

    def setup(self, fig: Any, outfile: Any, dpi: Optional[float] = None) -> None:
        super().setup(fig, outfile, dpi=dpi)
        self._file = open(outfile, "wb")

    def _indices(self, rgba: np.ndarray) -> np.ndarray:
        r = rgba[..., 0].astype(np.uint32) >> 2
        g = rgba[..., 1].astype(np.uint32) >> 2
        b = rgba[..., 2].astype(np.uint32) >> 2
        return self.lut[(r << 12) | (g << 6) | b]

    def _image(self, idx: np.ndarray) -> Image.Image:
        im = Image.frombytes("P", (idx.shape[1], idx.shape[0]), np.ascontiguousarray(idx).tobytes())
        im.putpalette(self._pal_bytes)
        return im

    def grab_frame(self, **savefig_kwargs: object) -> None:
        assert self._file is not None                   # setup opened it
        idx = self._indices(np.asarray(cast("FigureCanvasAgg", self.fig.canvas).buffer_rgba()))
        self.frames += 1
        cs = int(round(self.frames * 100.0 / self.fps)) - self._cs     # rounding does not add up
        self._cs += cs
        params = {"duration": 10 * cs, "transparency": self.TRANSPARENT, "disposal": 1}
        if self._previous is None:
            im = self._image(idx)
            header, _ = GifImagePlugin.getheader(im, info={"loop": 0, "transparency": self.TRANSPARENT,
                                                           "duration": 10 * cs})
            for block in header:
                self._file.write(block)
            offset = (0, 0)
        else:
            changed = idx != self._previous
            rows, cols = np.flatnonzero(changed.any(axis=1)), np.flatnonzero(changed.any(axis=0))
            if rows.size:
                r0, r1, c0, c1 = rows[0], rows[-1] + 1, cols[0], cols[-1] + 1
                part = np.where(changed[r0:r1, c0:c1], idx[r0:r1, c0:c1], self.TRANSPARENT).astype(np.uint8)
                offset = (int(c0), int(r0))
            else:                                # nothing changed: one transparent pixel keeps the frame
                part, offset = np.full((1, 1), self.TRANSPARENT, dtype=np.uint8), (0, 0)
            im = self._image(part)
        for block in GifImagePlugin.getdata(im, offset=offset, **params):
            self._file.write(block)
        self._previous = idx

    def finish(self) -> None:
        if self._file is not None:
            self._file.write(b";")
            self._file.close()
            self._file = None

    def abandon(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None


class Mp4Writer(FFMpegWriter):
    """Matplotlib's FFMpegWriter fed with the canvas's RGBA pixels as drawn (no savefig per frame).

    The output has a temporary name, so the container format is given explicitly."""

    #: ffmpeg, started by matplotlib's MovieWriter in ``setup`` (private, so not in its stubs)
    _proc: subprocess.Popen[bytes]

    def __init__(self, fps: float):
        # matplotlib's stubs say int; ffmpeg takes any rate > 0 (12.5 frames per second)
        super().__init__(fps=fps, codec="h264",  # type: ignore[arg-type]
                         extra_args=["-pix_fmt", "yuv420p", "-f", "mp4"])

    def grab_frame(self, **savefig_kwargs: object) -> None:
        stdin = self._proc.stdin
        assert stdin is not None                        # MovieWriter opens a pipe
        stdin.write(cast("FigureCanvasAgg", self.fig.canvas).buffer_rgba())

    def abandon(self) -> None:
        proc = getattr(self, "_proc", None)
        if proc is not None and proc.poll() is None:
            proc.kill()
            proc.communicate()
