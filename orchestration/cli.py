"""The ``crane`` command line."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path


def _cmd_build(args) -> int:
    from .build import FMU_DIR, build_all

    for path in build_all(Path(args.out) if args.out else FMU_DIR):
        print(path)
    return 0


def make_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="crane", description="3D overhead crane co-simulation")
    sub = parser.add_subparsers(dest="command", required=True)
    b = sub.add_parser("build", help="build the FMUs into fmus/")
    b.add_argument("--out", help="output folder (default: fmus/ of the checkout)")
    b.set_defaults(func=_cmd_build)
    return parser


def main(argv=None) -> int:
    parser = make_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except KeyboardInterrupt:
        print("crane: interrupted", file=sys.stderr)
        return 130
    except Exception as err:  # one readable line, not a trace
        print(f"crane: error: {err}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
