"""Extracting untrusted archives (FMUs, SSPs) without writing outside the target folder."""
from __future__ import annotations

import stat
import tempfile
import zipfile
from pathlib import Path, PurePosixPath
from typing import Optional

from orchestration.cosim.errors import ConfigError


def check_member(name: str, archive: Path) -> PurePosixPath:
    """The member's relative path, or ConfigError if it is absolute or climbs out with '..'."""
    path = PurePosixPath(name.replace("\\", "/"))
    if path.is_absolute() or (path.parts and ":" in path.parts[0]) or ".." in path.parts:
        raise ConfigError(f"{Path(archive).name}: refusing archive entry {name!r} (absolute path or '..')")
    return path


def safe_extract(archive: str | Path, target: Optional[str | Path] = None, prefix: str = "crane_") -> Path:
    """Extract ``archive`` into ``target`` (a new temporary folder by default) and return it.

    Entries with an absolute path, a drive letter, a '..' component or a symbolic-link mode
    are refused before anything is written.
    """
    archive = Path(archive)
    try:
        zf = zipfile.ZipFile(archive)
    except (zipfile.BadZipFile, OSError) as err:
        raise ConfigError(f"{archive.name} is not a readable zip archive ({err})") from None
    with zf:
        members = zf.infolist()
        for info in members:
            check_member(info.filename, archive)
            if stat.S_ISLNK(info.external_attr >> 16):
                raise ConfigError(f"{archive.name}: refusing symbolic link {info.filename!r}")
        out = Path(target) if target is not None else Path(tempfile.mkdtemp(prefix=prefix))
        out.mkdir(parents=True, exist_ok=True)
        root = out.resolve()
        for info in members:
            dest = (root / info.filename).resolve()
            if root != dest and root not in dest.parents:
                raise ConfigError(f"{archive.name}: refusing archive entry {info.filename!r} (outside target)")
            zf.extract(info, root)
    return out
