"""The commands of the README and the docs pages, read as a new user reads them.

A command is a line of a fenced code block with no language (or ``sh``) that starts with one
of :data:`PROGRAMS`; its trailing ``# comment`` is dropped.  Synopses with placeholders
(``[--workers N]``, ``FILE``) are written in ``text`` blocks, which are not commands.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from tests.helpers.repo import ROOT

__all__ = ["PROGRAMS", "Command", "pages", "commands"]

#: the programs a documented command starts with
PROGRAMS = (".venv/bin/crane", ".venv/bin/python", "crane", "make", "ecos")
_FENCE = re.compile(r"^ *```(\w*)\n(.*?)^ *```", re.S | re.M)


@dataclass(frozen=True)
class Command:
    """One documented command: its page (relative to the checkout), line number and text."""

    page: str
    line: int
    text: str

    @property
    def program(self) -> str:
        return self.text.split()[0]

    def __str__(self) -> str:
        return f"{self.page}:{self.line}: {self.text}"


def pages() -> list[Path]:
    """The README and every page of the docs site."""
    return [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def _without_comment(line: str) -> str:
    # a '#' inside quotes (a --record pattern, say) is part of the command
    quote = None
    for i, ch in enumerate(line):
        if ch in "'\"":
            quote = None if quote == ch else (quote or ch)
        elif ch == "#" and quote is None and (i == 0 or line[i - 1].isspace()):
            return line[:i].rstrip()
    return line.rstrip()


def commands(page: Path) -> list[Command]:
    """Every command of ``page``, in the order written."""
    text = page.read_text()
    found = []
    for fence in _FENCE.finditer(text):
        if fence.group(1) not in ("", "sh"):
            continue
        first = text.count("\n", 0, fence.start(2)) + 1
        for offset, line in enumerate(fence.group(2).splitlines()):
            line = _without_comment(line.strip())
            if line.split(" ", 1)[0] in PROGRAMS:
                found.append(Command(str(page.relative_to(ROOT)), first + offset, line))
    return found
