"""The matplotlib set-up every figure of the project shares, and how a figure becomes a PNG file.

The figures are drawn without a display, on matplotlib's Agg canvas (the backend is chosen
here, once, for every module that draws); :func:`stage_png` draws one and writes it with Pillow
into the staged file of its target (:mod:`orchestration.store.files`), to be committed with the other outputs of a run.
"""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import matplotlib
import matplotlib.pyplot as pyplot
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from PIL import Image
from PIL.PngImagePlugin import PngInfo

from orchestration.store.files import staged_path

__all__ = ["pyplot", "DPI", "stage_png"]

# no display: every figure is drawn into a file
matplotlib.use("Agg")

#: resolution of every PNG figure [dots per inch]
DPI = 110
#: zlib level of the PNG files (1: fastest)
PNG_COMPRESSION = 1


def stage_png(fig: Figure, path: str | Path, metadata: Optional[dict[str, Optional[str]]] = None) -> Path:
    """Write ``fig`` as a PNG to the staged file of ``path`` and close it; returns the staged file.

    ``metadata``: PNG text chunks (``{"Software": None}`` leaves matplotlib's version out, so the
    same figure gives the same bytes whatever the installed matplotlib).  An opaque figure (every
    one of the project's) is written without its alpha channel: the same pixels as matplotlib's
    own PNG, in a quarter less data to compress.
    """
    tmp = staged_path(path)
    fig.set_dpi(DPI)
    canvas = fig.canvas if isinstance(fig.canvas, FigureCanvasAgg) else FigureCanvasAgg(fig)
    canvas.draw()
    rgba = np.asarray(canvas.buffer_rgba())
    image = Image.frombuffer("RGBA", (rgba.shape[1], rgba.shape[0]), rgba, "raw", "RGBA", 0, 1)
    if rgba[..., 3].min() == 255:
        image = image.convert("RGB")
    info = PngInfo()
    for key, value in {"Software": f"Matplotlib version{matplotlib.__version__}, https://matplotlib.org/",
                       **(metadata or {})}.items():
        if value is not None:
            info.add_text(key, value)
    # zlib's fastest level: a sixth of the drawing time at the default level, for files 15 % larger
    image.save(tmp, format="png", pnginfo=info, dpi=(DPI, DPI), compress_level=PNG_COMPRESSION)
    pyplot.close(fig)
    return tmp
