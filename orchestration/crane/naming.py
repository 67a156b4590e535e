"""The names of runs, which are the names of their output folders: ``fast-III``, ``fast-III-jacobi``,
``fast-III-controller-PD``, ``gust-libcosim``.

A name says what ran: the case (:func:`case_name` of a paper case, or a scenario file's or an
SSP system's own name), then every role whose FMU was swapped in, then the coupling and the
engine when they are not the defaults (:func:`run_name`), then every option that changes what
the run writes, in a short suffix (:func:`options_suffix`):
``fast-III-t3600-dt0.1-rec3f2a``.  A ``--rename`` is not in the name: it maps the names of an
FMU the name already gives, and the run folder's configuration (see
:mod:`orchestration.store.identity`) tells two mappings apart.

========================  ====================  =================================================
option                    suffix                example
========================  ====================  =================================================
``--stop-time S``         ``-t<S>``             ``-t3600``
``--output-interval S``   ``-dt<S>``            ``-dt0.1``
``--record PATTERNS``     ``-rec<hash>``        ``-rec3f2a`` (4 hex digits of the patterns' hash)
``--set ...``             ``-set<hash>``        ``-set9c01`` (of every ``--set``, in any order)
``--ssp FILE``            ``-ssp<hash>``        ``-ssp51e0`` (of the archive's bytes)
``--realtime F``          ``-rt<F>``            ``-rt1``, ``-rt0.5strict`` (``--realtime-strict``)
``--no-figures``          ``-nofig``            ``-nofig``
========================  ====================  =================================================
"""
from __future__ import annotations

import hashlib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Optional

__all__ = ["DEFAULT_COUPLING", "DEFAULT_ENGINE", "case_name", "run_name", "options_suffix", "short_hash"]

#: hex digits of the hashes in a name: enough to tell a handful of variants apart at a glance
SHORT_HASH = 4

#: the coupling and the engine a name leaves unsaid
DEFAULT_COUPLING = "gauss-seidel"
DEFAULT_ENGINE = "fmpy"


def case_name(trajectory: str, scenario: str) -> str:
    """The name of one of the paper's six cases: ``<trajectory>-<scenario>`` (``fast-III``)."""
    return f"{trajectory}-{scenario}"


def run_name(base: str, swaps: Optional[Mapping[str, str | Path]] = None, coupling: Optional[str] = None,
             engine: Optional[str] = None, explicit_coupling: bool = False) -> str:
    """The name of a run: ``base``, ``-<role>-<FMU file stem>`` for every swapped-in FMU of
    ``swaps`` ({role: path}), ``-<coupling>``, ``-<engine>``.

    The coupling is named when it is not :data:`DEFAULT_COUPLING`, or always when
    ``explicit_coupling`` says it was chosen over the base's own (a scenario file's); the engine
    when it is not :data:`DEFAULT_ENGINE`.
    """
    name = base + "".join(f"-{role}-{Path(path).stem}" for role, path in (swaps or {}).items())
    if coupling and (explicit_coupling or coupling != DEFAULT_COUPLING):
        name += f"-{coupling}"
    if engine and engine != DEFAULT_ENGINE:
        name += f"-{engine}"
    return name


def short_hash(items: Sequence[str] | bytes) -> str:
    """:data:`SHORT_HASH` hex digits of the SHA-256 of ``items`` (texts, in the order given) or bytes."""
    data = items if isinstance(items, bytes) else "\n".join(items).encode()
    return hashlib.sha256(data).hexdigest()[:SHORT_HASH]


def _number(value: float) -> str:
    """A number as a name writes it: its shortest form, no ``.0``, no ``+`` (``3600``, ``0.1``, ``1e22``)."""
    text = repr(float(value)).replace("+", "")
    return text[:-2] if text.endswith(".0") else text


def options_suffix(stop_time: Optional[float] = None, output_interval: Optional[float] = None,
                   record: Optional[Sequence[str]] = None, parameters: Optional[Sequence[str]] = None,
                   ssp: Optional[bytes] = None, realtime: Optional[float] = None, strict: bool = False,
                   figures: bool = True) -> str:
    """The part of a run's name after :func:`run_name`'s: every option given that changes what the
    run writes (see the module's table); ``""`` for none.

    ``record`` are the record patterns, ``parameters`` the ``ROLE.NAME=VALUE`` texts of ``--set``
    (their order does not count), ``ssp`` the bytes of an SSP archive, ``realtime`` the pacing's
    factor (``strict``: ``--realtime-strict``) [s, s, -, -, -, -]."""
    parts = []
    if stop_time is not None:
        parts.append(f"t{_number(stop_time)}")
    if output_interval is not None:
        parts.append(f"dt{_number(output_interval)}")
    if record:
        parts.append(f"rec{short_hash(list(record))}")
    if parameters:
        parts.append(f"set{short_hash(sorted(p.replace(' ', '') for p in parameters))}")
    if ssp is not None:
        parts.append(f"ssp{short_hash(ssp)}")
    if realtime is not None:
        parts.append(f"rt{_number(realtime)}" + ("strict" if strict else ""))
    if not figures:
        parts.append("nofig")
    return "".join(f"-{p}" for p in parts)
