"""Staged writes: a file appears under its name only when it is whole.

Every output is written under a temporary name beside its target (``.<name>.tmp``, so the
rename stays on one file system and a folder's clean-up finds it by :data:`TEMPORARY_GLOB`),
flushed to the disk (``fsync``) and renamed over the target with :func:`os.replace`, which is
atomic: a reader sees the earlier file or the new one, never a part of it, and a crash leaves
at most a temporary file.

* :func:`staged_path` names the temporary file of a target, for writers that open it
  themselves (matplotlib's ``savefig``, a zip archive, a movie writer);
* :func:`stage_text`, :func:`stage_bytes` and :func:`staged_file` write it and return (or
  yield) it, for outputs committed together later;
* :func:`commit` (one file) and :func:`commit_all` (a ``{final: temporary}`` mapping) make the
  staged files final; :func:`write_text` and :func:`write_bytes` stage and commit at once;
* :func:`discard` and :func:`remove_temporaries` remove what was staged and not committed.
"""
from __future__ import annotations

import os
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

__all__ = ["TEMPORARY_GLOB", "staged_path", "stage_text", "stage_bytes", "staged_file", "commit", "commit_all",
           "write_text", "write_bytes", "discard", "remove_temporaries"]

#: the names of staged files in a folder
TEMPORARY_GLOB = ".*.tmp"


def staged_path(path: str | Path) -> Path:
    """The temporary file beside ``path`` that stands for it until it is committed."""
    path = Path(path)
    return path.with_name(f".{path.name}.tmp")


def _sync(path: Path) -> None:
    """Flush the file's data to the disk, so that the rename never exposes a file still in the cache."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def commit(staged: str | Path, final: str | Path) -> Path:
    """Sync ``staged`` and rename it to ``final`` (atomically); returns ``final``."""
    staged, final = Path(staged), Path(final)
    _sync(staged)
    os.replace(staged, final)
    return final


def commit_all(staged: Mapping[Path, Path]) -> list[Path]:
    """:func:`commit` every ``{final: temporary}`` in order; returns the final paths."""
    return [commit(tmp, final) for final, tmp in staged.items()]


def stage_text(path: str | Path, text: str) -> Path:
    """``text`` written to the staged file of ``path``; returns the staged file."""
    tmp = staged_path(path)
    tmp.write_text(text)
    return tmp


def stage_bytes(path: str | Path, data: bytes) -> Path:
    """``data`` written to the staged file of ``path``; returns the staged file."""
    tmp = staged_path(path)
    tmp.write_bytes(data)
    return tmp


@contextmanager
def staged_file(path: str | Path, mode: str = "w", **open_args: Any) -> Iterator[IO[Any]]:
    """The staged file of ``path``, open for writing; removed again if the block raises."""
    tmp = staged_path(path)
    try:
        with open(tmp, mode, **open_args) as f:
            yield f
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` whole or not at all; returns ``path``."""
    return commit(stage_text(path, text), path)


def write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` whole or not at all; returns ``path``."""
    return commit(stage_bytes(path, data), path)


def discard(staged: Mapping[Path, Path]) -> None:
    """Remove the temporary files of ``{final: temporary}`` (those that exist)."""
    for tmp in staged.values():
        Path(tmp).unlink(missing_ok=True)


def remove_temporaries(folder: str | Path) -> None:
    """Remove every staged file left in ``folder`` (by a run that failed or was killed)."""
    for tmp in Path(folder).glob(TEMPORARY_GLOB):
        tmp.unlink(missing_ok=True)
