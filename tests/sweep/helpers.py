"""Sweep files for the tests, naming the freshly built FMUs."""
import textwrap
from pathlib import Path

#: a short base case: fast III, one repetition (two transitions, 18 s, about 0.2 s of work);
#: its top-level keys go first in the file, its tables last
BASE_TOP = """
trajectory = "fast"
scenario = "III"
"""
BASE_TABLES = """
[parameters.planner]
repetitions = 1
"""


def write_sweep(folder: Path, fmus: dict, body: str, name: str = "sweep", top: str = BASE_TOP,
                tables: str = BASE_TABLES) -> Path:
    """Write ``<folder>/<name>.toml``: ``top``, ``body`` (top-level keys first, then tables other
    than [parameters.planner] and [fmus]), ``tables`` and an [fmus] table of ``fmus``."""
    fmu_table = "\n".join(f'{role} = "{path}"' for role, path in fmus.items())
    path = Path(folder) / f"{name}.toml"
    path.write_text(textwrap.dedent(top) + textwrap.dedent(body) + textwrap.dedent(tables)
                    + f"\n[fmus]\n{fmu_table}\n")
    return path
