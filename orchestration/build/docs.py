"""Generated documentation: tables written from the code that is their single source of truth.

``python -m orchestration.build.docs`` rewrites every generated block of the repository's Markdown
files in place; ``python -m orchestration.build.docs --check`` exits 1 if one is out of date (a test
runs the same check).  A block sits between ``<!-- generated: NAME -->`` and
``<!-- end: NAME -->``.

The blocks (:data:`BLOCKS`):

* ``contract`` in ``docs/contract.md``: the contract of :mod:`cranefmi.contract`, one row per
  signal;
* ``roles`` in ``docs/contract.md``: per role, what it must and what it may declare;
* ``<page>-variables`` in the page of each FMU (``docs/plant.md``, ``docs/controller.md``,
  ``docs/planner.md``, ``docs/shaper-planner.md``, ``docs/lqr-controller.md``): the FMU's
  variable table (``VARIABLES`` of its ``variables`` module), one row per FMI variable;
* ``results`` and ``coupling`` in ``docs/results.md``: the metrics of the paper's six cases and
  of fast III under both couplings, from the golden results of ``tests/golden`` (which ``make
  golden`` writes and ``tests/system/test_golden.py`` pins), so that no simulated number in
  the docs is typed by hand;
* ``hosts`` in ``docs/interop.md``: the other FMI hosts on the closed loop, their agreement with
  our master and their run times, from ``bench/results/hosts.json`` (which
  ``bench/bench_hosts.py`` writes).
"""
from __future__ import annotations

import argparse
import importlib
import json
import re
import sys
from pathlib import Path
from typing import Callable, Iterable, NamedTuple, Optional, Sequence

from cranefmi import contract
from orchestration.crane.naming import case_name

ROOT = Path(__file__).resolve().parents[2]
#: the golden results the results tables are generated from
GOLDEN = ROOT / "tests" / "golden"
#: what ``bench/bench_hosts.py`` measured, the hosts table is generated from
HOSTS_BENCH = ROOT / "bench" / "results" / "hosts.json"
#: the paper's six cases, in the order of ``crane compare``
PAPER_CASES = tuple(case_name(t, s) for t in ("slow", "fast") for s in ("I", "II", "III"))


def contract_table() -> str:
    """The contract as a Markdown table: one row per signal of :mod:`cranefmi.contract`."""
    lines = ["| signal | unit | type | producer | consumers | required |",
             "|---|---|---|---|---|---|"]
    for s in contract.SIGNALS:
        consumers = ", ".join(s.consumers) if s.consumers else "(recorded)"
        required = f"required ({', '.join(s.required_by)})" if s.required else "optional"
        lines.append(f"| `{s.name}` | {s.unit or '-'} | {s.type} | {s.producer} | {consumers} | {required} |")
    return "\n".join(lines)


def roles_table() -> str:
    """Per role and causality, the contract signals it must declare and those it may declare,
    with the contract's description of each (the scenario's inputs are listed with the role that
    consumes them)."""
    lines = ["| role | declares | signal | required | what it is |",
             "|---|---|---|---|---|"]
    for role in contract.ROLES:
        for causality in ("output", "input"):
            for s in contract.for_role(role):
                if s.causality_for(role) != causality:
                    continue
                required = "required" if role in s.required_by else "optional"
                lines.append(f"| {role} | {causality} | `{s.name}` | {required} | {_cell(s.description)} |")
    return "\n".join(lines)


def _cell(text: str) -> str:
    """``text`` safe inside a Markdown table cell: pipes and emphasis characters escaped."""
    return text.replace("\\", "\\\\").replace("|", "\\|").replace("*", "\\*").replace("\n", " ")


def _start(value) -> str:
    """A start value as the table shows it: ``true``/``false``, integers as they are, a Real
    short where that is exact (``0.01``, ``4096``) and in full otherwise."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    short = f"{value:g}"
    return short if float(short) == value else repr(value)


def _range(v) -> str:
    """The valid range of a variable without its unit (its own column); ``-`` for a Boolean."""
    if v.type == "Boolean":
        return "-"
    text = v.range_text()
    suffix = f" {v.unit}" if v.unit else ""
    return text[: len(text) - len(suffix)] if suffix and text.endswith(suffix) else text


def variable_table(table: Iterable) -> str:
    """A variable table (rows of :class:`cranefmi.variables.Variable`) as a Markdown table.

    One row per FMI variable, in the table's order (which is the order of the value
    references): name, causality, type, unit, start, valid range and description.  The range
    uses ``[``/``]`` for an inclusive bound (declared as min/max in the model description) and
    ``(``/``)`` for an excluded or missing one; every Real must also be finite.  The start of
    an output is the table's (a slave may declare another one, computed from its model).
    """
    lines = ["| name | causality | type | unit | start | range | description |",
             "|---|---|---|---|---|---|---|"]
    for v in table:
        lines.append(f"| `{v.name}` | {v.causality} | {v.type} | {v.unit or '-'} | {_start(v.start)} | "
                     f"{_cell(_range(v))} | {_cell(v.description)} |")
    return "\n".join(lines)


def _variables_of(package: str) -> Callable[[], str]:
    """Generator of the variable table of the FMU package ``package`` (imported when called)."""
    def make() -> str:
        return variable_table(importlib.import_module(f"{package}.variables").VARIABLES)
    make.__name__ = f"{package}_variables"
    make.__doc__ = f"The variable table of ``{package}.variables.VARIABLES``."
    return make


def _golden_metrics(case: str, golden: Path) -> dict:
    """The metrics of the golden file of ``case`` (``fast-III``, ``fast-III-jacobi``, ...)."""
    return json.loads((Path(golden) / f"{case}.json").read_text())["metrics"]


def _tracking(m: dict) -> str:
    rms = m["rms_tracking_error_moving_mm"]
    return f"{rms['x']:.2f} / {rms['y']:.2f}"


def results_table(golden: Path = GOLDEN) -> str:
    """The paper's six cases as ``crane compare`` tabulates them, from their golden metrics.

    Per case: peak swing [deg], the largest swing amplitude at the end of a constant-velocity
    zone [deg], the largest end-of-transition error [mm], the RMS tracking error while moving in
    X and Y [mm], the largest voltage of any drive [V], the swing observer's largest angle error
    against the true angle and against the encoder [deg], and the re-planned decelerating zones.
    """
    lines = ["| case | peak swing [°] | amplitude at the end of the constant zones [°] | end error [mm] | "
             "RMS tracking while moving x / y [mm] | max \\|u\\| [V] | observer error vs true / vs encoder [°] | "
             "re-planned |",
             "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for case in PAPER_CASES:
        m = _golden_metrics(case, golden)
        lines.append(f"| {case} | {m['peak_swing_deg']:.2f} | {m['max_swing_amplitude_end_constant_deg']:.2f} | "
                     f"{m['max_end_of_transition_error_mm']:.3f} | {_tracking(m)} | "
                     f"{max(m['max_abs_u_V'].values()):.1f} | {m['max_swing_observer_error_deg']:.3f} / "
                     f"{m['max_swing_observer_error_vs_encoder_deg']:.3f} | {m['replan_count']} |")
    return "\n".join(lines)


def coupling_table(golden: Path = GOLDEN) -> str:
    """Fast III under Gauss-Seidel and under Jacobi coupling, from their golden metrics."""
    lines = ["| coupling | peak swing [°] | end error [mm] | RMS tracking while moving x / y [mm] |",
             "|---|---:|---:|---:|"]
    for coupling, case in (("Gauss–Seidel", "fast-III"), ("Jacobi", "fast-III-jacobi")):
        m = _golden_metrics(case, golden)
        lines.append(f"| {coupling} | {m['peak_swing_deg']:.2f} | {m['max_end_of_transition_error_mm']:.3f} | "
                     f"{_tracking(m)} |")
    return "\n".join(lines)


_COUPLINGS = {"jacobi": "Jacobi", "gauss-seidel": "Gauss–Seidel"}


def hosts_table(measured: Path = HOSTS_BENCH) -> str:
    """The other hosts on the closed loop: version, FMI version, coupling, agreement, run time."""
    bench = json.loads(measured.read_text())
    lines = ["| host | version | FMI | coupling | agreement (max abs diff) | run time [s] |",
             "|---|---|---|---|---:|---:|"]
    for row in bench["hosts"]:
        if "reason" in row:
            lines.append(f"| {row['host']} | – | – | – | not run: {row['reason']} | – |")
            continue
        diff = "0" if row["agreement"] == 0 else f"{row['agreement']:.1e}"
        lines.append(f"| {row['host']} | {row['version']} | {row['fmi']} | {_COUPLINGS[row['coupling']]} | "
                     f"{diff} | {row['run_time_s']:.1f} |")
    ours = ", ".join(f"{wall:.1f} s ({_COUPLINGS[c]})" for c, wall in bench["ours_run_time_s"].items())
    lines += ["", f"Our master on the same loop: {ours}. Measured on {bench['machine']}."]
    return "\n".join(lines)


class Block(NamedTuple):
    """One generated block: the Markdown file (relative to the checkout), its name, its generator."""

    file: str
    name: str
    make: Callable[[], str]


#: every generated block of the repository
BLOCKS: tuple[Block, ...] = (
    Block("docs/contract.md", "contract", contract_table),
    Block("docs/contract.md", "roles", roles_table),
    Block("docs/plant.md", "plant-variables", _variables_of("crane_plant_fmu")),
    Block("docs/controller.md", "controller-variables", _variables_of("controller_fmu")),
    Block("docs/planner.md", "planner-variables", _variables_of("planner_fmu")),
    Block("docs/shaper-planner.md", "shaper-planner-variables", _variables_of("shaper_planner_fmu")),
    Block("docs/lqr-controller.md", "lqr-controller-variables", _variables_of("lqr_controller_fmu")),
    Block("docs/results.md", "results", results_table),
    Block("docs/results.md", "coupling", coupling_table),
    Block("docs/interop.md", "hosts", hosts_table),
)


def _pattern(name: str) -> re.Pattern:
    return re.compile(rf"(<!-- generated: {re.escape(name)} -->\n)(.*?)(<!-- end: {re.escape(name)} -->)", re.S)


def render(text: str, name: str, content: str) -> str:
    """``text`` with the block ``name`` replaced by ``content`` (ValueError if it has no such block)."""
    pattern = _pattern(name)
    if not pattern.search(text):
        raise ValueError(f"no generated block {name!r}")
    return pattern.sub(lambda m: m.group(1) + content.rstrip("\n") + "\n" + m.group(3), text)


def _rendered(root: Path, blocks: Iterable[Block]) -> dict[str, tuple[str, str, list[str]]]:
    """``{file: (text now, text generated, names of the blocks that differ)}``."""
    out: dict[str, tuple[str, str, list[str]]] = {}
    for block in blocks:
        if block.file not in out:
            text = (root / block.file).read_text()
            out[block.file] = (text, text, [])
        old, new, differ = out[block.file]
        updated = render(new, block.name, block.make())
        if render(old, block.name, block.make()) != old:
            differ.append(block.name)
        out[block.file] = (old, updated, differ)
    return out


def stale(root: Path = ROOT, blocks: Iterable[Block] = BLOCKS) -> list[str]:
    """``"file: name"`` of every generated block whose text differs from what the code generates now."""
    return [f"{file}: {name}" for file, (_, _, differ) in _rendered(root, blocks).items() for name in differ]


def write(root: Path = ROOT, blocks: Iterable[Block] = BLOCKS) -> list[str]:
    """Rewrite every generated block; returns the files changed."""
    changed = []
    for file, (old, new, _) in _rendered(root, blocks).items():
        if new != old:
            (root / file).write_text(new)
            changed.append(file)
    return changed


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m orchestration.build.docs", description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="exit 1 if a generated block is out of date")
    args = parser.parse_args(argv)
    if args.check:
        out = stale()
        for item in out:
            print(f"out of date: {item}", file=sys.stderr)
        return 1 if out else 0
    for file in write():
        print(f"rewrote {file}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
