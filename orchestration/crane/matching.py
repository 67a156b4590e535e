"""Which contract signal an FMU's own variable most likely is: by name, unit and description.

An FMU with its own vocabulary (``xm`` for ``x_meas``, ``ux`` for ``u_x``) connects only once
its names are mapped.  When a run cannot connect, the refusal proposes the mapping: each
variable is scored against the contract signals of the same kind, and the variables get
distinct signals, best pairs first.  The score weighs

* the name: :class:`difflib.SequenceMatcher` against the signal's name and its initials
  (``v_x_ref`` -> ``vxr``), or the share of its words that the signal's name and description
  hold (``voltage_x``), whichever is closest;
* the description: the share of the variable's words found in the signal's (a word matches
  one that starts with it or that it starts with, ``meas``/``measured``);
* the unit: the declared one, else one written in the description (``[m/s]``); a unit that
  differs rules the signal out, and so does another type.
"""
from __future__ import annotations

import difflib
import re
from dataclasses import dataclass
from typing import Iterable, Optional, Sequence

from cranefmi.contract import Signal

__all__ = ["Candidate", "STRONG", "unit_in", "score", "assign", "fit"]

_STOP = frozenset({"the", "of", "a", "an", "as", "by", "at", "to", "in", "and", "is", "for", "k", "t", "on"})
_UNIT = re.compile(r"[\[(]\s*([A-Za-z][A-Za-z0-9/.*^]*)\s*[\])]")
#: how much name, description and unit count in the score (they add up to 1)
_WEIGHTS = (0.6, 0.3, 0.1)
#: a score from which a pairing is worth proposing unasked (``crane describe``)
STRONG = 0.5


@dataclass(frozen=True)
class Candidate:
    """An FMU's variable that might be a contract signal: its own name, description and unit."""

    name: str
    description: str = ""
    unit: Optional[str] = None
    #: its FMI type ("Real", ...): a signal of another type is ruled out
    type: str = "Real"


def unit_in(description: Optional[str]) -> Optional[str]:
    """The unit a description writes in brackets or parentheses (``"... [m/s]"`` -> ``m/s``), or None."""
    found = _UNIT.findall(description or "")
    return found[-1] if found else None


def _words(text: str) -> set[str]:
    spaced = re.sub(r"([a-z])([A-Z])", r"\1 \2", text)
    return {w for w in re.split(r"[^a-z0-9]+", spaced.lower()) if w and w not in _STOP}


def _shared(words: set[str], others: set[str]) -> int:
    def match(a: str, b: str) -> bool:
        return a == b or (min(len(a), len(b)) >= 3 and (a.startswith(b) or b.startswith(a)))

    return sum(1 for w in words if any(match(w, o) for o in others))


def _name_score(own: str, signal: Signal) -> float:
    words = _words(own)
    own = own.lower()
    initials = "".join(part[0] for part in signal.name.split("_") if part)
    return max(difflib.SequenceMatcher(None, own, signal.name.lower()).ratio(),
               difflib.SequenceMatcher(None, own.replace("_", ""), initials).ratio(),
               _shared(words, _words(signal.description) | _words(signal.name)) / max(1, len(words)))


def score(candidate: Candidate, signal: Signal) -> Optional[float]:
    """How likely ``candidate`` is ``signal``, in [0, 1]; None if its type or unit rules it out."""
    unit = candidate.unit or unit_in(candidate.description)
    if candidate.type != signal.type or (unit and signal.unit and unit != signal.unit):
        return None
    words = _words(candidate.description)
    described = _shared(words, _words(signal.description) | _words(signal.name)) / max(1, len(words))
    w_name, w_text, w_unit = _WEIGHTS
    return w_name * _name_score(candidate.name, signal) + w_text * described \
        + w_unit * (1.0 if unit and unit == signal.unit else 0.0)


def fit(candidates: Sequence[Candidate], signals: Iterable[Signal], strong: float = STRONG) -> int:
    """How many of ``candidates`` get a distinct signal of ``signals`` with a score of at least ``strong``."""
    signals = list(signals)
    chosen = assign(candidates, signals, alternatives=0)
    by_name = {s.name: s for s in signals}
    by_own = {c.name: c for c in candidates}
    return sum(1 for own, names in chosen.items() if (score(by_own[own], by_name[names[0]]) or 0.0) >= strong)


def assign(candidates: Sequence[Candidate], signals: Iterable[Signal], alternatives: int = 2
           ) -> dict[str, list[str]]:
    """``{own name: [signal, alternative, ...]}``: each candidate's signal, distinct, best pairs first.

    A candidate gets the best-scoring signal no better pair has taken, followed by up to
    ``alternatives`` runners-up; a candidate that no signal fits is left out.
    """
    signals = list(signals)
    scored = {c.name: sorted(((s, sig.name) for sig in signals if (s := score(c, sig)) is not None),
                             reverse=True) for c in candidates}
    pairs = sorted(((s, own, sig) for own, ranked in scored.items() for s, sig in ranked), reverse=True)
    chosen: dict[str, str] = {}
    for _, own, sig in pairs:
        if own not in chosen and sig not in chosen.values():
            chosen[own] = sig
    return {c.name: [chosen[c.name]] + [name for _, name in scored[c.name] if name != chosen[c.name]][:alternatives]
            for c in candidates if c.name in chosen}
