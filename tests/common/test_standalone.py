"""The repository stands alone: no file of it cites notes or folders outside the checkout.

The physics is explained in the repository itself (``docs/``, the docstrings), citing the
paper's equation numbers; a file that points at working notes kept beside the checkout (a
numbered note such as ``NN-plant.md``, or a ``shared`` folder) would point at nothing for
anyone who clones it.
"""
import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

#: a numbered note file (``0N-<topic>.md``, N from 1 to 5), not preceded by a letter or digit;
#: and any path through a folder named ``shared`` (neither is written out in this file, which
#: is a file of the repository too)
FORBIDDEN = (
    re.compile(rb"(?<![0-9A-Za-z])0[1-5]-[a-z][a-z-]*\.md"),
    re.compile(rb"(?<![0-9A-Za-z_-])shared" + rb"/"),
)

#: folders that are never part of the repository (where git cannot list the files)
_NOT_OURS = {".git", ".venv", "__pycache__", ".pytest_cache", "build", "fmus", "results", "out"}


def repository_files() -> list[Path]:
    """The files git tracks, plus new ones it would track (not ignored), relative to ROOT.

    Without git (an unpacked archive) every file outside the build and environment folders.
    """
    try:
        listed = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                                cwd=ROOT, capture_output=True, check=True, timeout=60).stdout
    except (OSError, subprocess.SubprocessError):
        return [p.relative_to(ROOT) for p in ROOT.rglob("*")
                if p.is_file() and not _NOT_OURS.intersection(p.relative_to(ROOT).parts)
                and not any(part.endswith(".egg-info") for part in p.parts)]
    return [Path(name) for name in listed.decode().split("\0") if name and (ROOT / name).is_file()]


def citations(data: bytes) -> list[str]:
    """Every forbidden citation in ``data``."""
    return [m.group().decode(errors="replace") for pattern in FORBIDDEN for m in pattern.finditer(data)]


def test_no_file_cites_notes_outside_the_repository():
    files = repository_files()
    assert any(f.as_posix() == "README.md" for f in files) and len(files) > 50
    found = {f.as_posix(): hits for f in files if (hits := citations((ROOT / f).read_bytes()))}
    assert found == {}, "cite the paper's equation numbers and docs/ instead"


def test_the_patterns_find_what_they_must_and_nothing_else():
    topics = ("plant", "controller", "planner", "cosimulation", "toolchain-notes")
    notes = [f"0{i}-{topic}.md" for i, topic in enumerate(topics, 1)]
    for name in notes:
        assert citations(f"see ``{name}``".encode()) == [name]
        assert citations(f"(../spec/{name})".encode()) == [name]
    shared = "shared" + "/"
    for path in ("../" + shared, "/work/" + shared + "spec", shared + "reference/paper.txt"):
        assert citations(path.encode()) != [], path
    for fine in ("a shared libpython", "docs/plant.md", "2019-01-05", "tests/golden/fast-III.json",
                 "unshared/", "not_shared/"):
        assert citations(fine.encode()) == [], fine
