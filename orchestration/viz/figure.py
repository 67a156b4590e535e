"""The matplotlib set-up every figure of the project shares, and how a figure becomes a PNG file.

The figures are drawn without a display, on matplotlib's Agg canvas (the backend is chosen
here, once, for every module that draws); :func:`stage_png` writes one into the staged file of
its target (:mod:`orchestration.store.files`), to be committed with the other outputs of a run.
"""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import matplotlib
import matplotlib.pyplot as pyplot
from matplotlib.figure import Figure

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
    same figure gives the same bytes whatever the installed matplotlib).
    """
    tmp = staged_path(path)
    # zlib's fastest level: a sixth of the drawing time at the default level, for files 15 % larger
    fig.savefig(tmp, dpi=DPI, format="png", metadata=metadata, pil_kwargs={"compress_level": PNG_COMPRESSION})
    pyplot.close(fig)
    return tmp
