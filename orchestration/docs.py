"""Generated documentation: tables written from the code that is their single source of truth.

``python -m orchestration.docs`` rewrites every generated block of the repository's Markdown
files in place; ``python -m orchestration.docs --check`` exits 1 if one is out of date (a test
runs the same check).  A block sits between ``<!-- generated: NAME -->`` and
``<!-- end: NAME -->``.
"""
from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path
from typing import Callable

from cranefmi import contract

ROOT = Path(__file__).resolve().parent.parent


def contract_table() -> str:
    """The contract as a Markdown table: one row per signal of :mod:`cranefmi.contract`."""
    lines = ["| signal | unit | type | producer | consumers | required |",
             "|---|---|---|---|---|---|"]
    for s in contract.SIGNALS:
        consumers = ", ".join(s.consumers) if s.consumers else "(recorded)"
        required = f"required ({', '.join(s.required_by)})" if s.required else "optional"
        lines.append(f"| `{s.name}` | {s.unit or '-'} | {s.type} | {s.producer} | {consumers} | {required} |")
    return "\n".join(lines)


#: generated block name -> (file relative to the checkout, generator)
BLOCKS: dict[str, tuple[str, Callable[[], str]]] = {
    "contract": ("README.md", contract_table),
}


def _pattern(name: str) -> re.Pattern:
    return re.compile(rf"(<!-- generated: {name} -->\n)(.*?)(<!-- end: {name} -->)", re.S)


def render(text: str, name: str, content: str) -> str:
    """``text`` with the block ``name`` replaced by ``content`` (ValueError if it has no such block)."""
    pattern = _pattern(name)
    if not pattern.search(text):
        raise ValueError(f"no generated block {name!r}")
    return pattern.sub(lambda m: m.group(1) + content.rstrip("\n") + "\n" + m.group(3), text)


def stale(root: Path = ROOT) -> list[str]:
    """Names of the generated blocks whose text differs from what the code generates now."""
    out = []
    for name, (file, make) in BLOCKS.items():
        text = (root / file).read_text()
        if render(text, name, make()) != text:
            out.append(f"{file}: {name}")
    return out


def write(root: Path = ROOT) -> list[str]:
    """Rewrite every generated block; returns the files changed."""
    changed = []
    for name, (file, make) in BLOCKS.items():
        path = root / file
        text = path.read_text()
        new = render(text, name, make())
        if new != text:
            path.write_text(new)
            changed.append(file)
    return changed


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m orchestration.docs", description=__doc__.splitlines()[0])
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
