"""Close matches for names a user typed: the "did you mean" of every message about an unknown name.

A misspelt key, variable, role or strategy is refused with the name given and the names that
would have been accepted; :func:`did_you_mean` adds the closest of those, so the fix is one
look away.  The matching is :func:`difflib.get_close_matches` (case-insensitive).
"""
from __future__ import annotations

import difflib
from typing import Iterable

__all__ = ["close_matches", "did_you_mean"]


def close_matches(name: str, choices: Iterable[str], n: int = 3, cutoff: float = 0.6) -> list[str]:
    """The names of ``choices`` closest to ``name``, best first (at most ``n``; case is ignored)."""
    by_lower: dict[str, str] = {}
    for choice in choices:
        by_lower.setdefault(str(choice).lower(), str(choice))
    found = difflib.get_close_matches(str(name).lower(), list(by_lower), n=n, cutoff=cutoff)
    return [by_lower[f] for f in found]


def did_you_mean(name: str, choices: Iterable[str]) -> str:
    """``" (did you mean 'x_meas'?)"``, or ``""`` when no choice is close to ``name``."""
    found = close_matches(name, choices)
    if not found:
        return ""
    return f" (did you mean {' or '.join(repr(f) for f in found[:2])}?)"
