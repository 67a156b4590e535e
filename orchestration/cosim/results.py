"""The recorded outputs of a run."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np


@dataclass
class Results:
    """Recorded outputs: ``data[:, j]`` is column ``columns[j]`` ("component.variable")."""

    time: np.ndarray
    columns: list[str]
    data: np.ndarray
    complete: bool
    wall_time: float
    steps: int
    error: Optional[str] = None
    meta: dict = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.data[:, self.columns.index(name)]

    def has(self, name: str) -> bool:
        return name in self.columns
