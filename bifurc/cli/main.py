"""``bifurc`` command line: one module per subcommand, registered here.

Each subcommand module defines ``register(subparsers)`` that adds its parser
and sets ``func`` (taking the parsed namespace, returning an exit code).
"""
from __future__ import annotations

import argparse
import importlib
import sys

from ..errors import BifurcError

#: Subcommand modules, in help order. Each must define register(subparsers).
SUBCOMMANDS = ["models", "integrate", "continue_", "cycle", "return_map"]
SUBCOMMANDS.append("rotation")
SUBCOMMANDS.append("staircase")
SUBCOMMANDS.append("tongues")
SUBCOMMANDS.append("phase_diagram")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="bifurc", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for name in SUBCOMMANDS:
        try:
            mod = importlib.import_module(f".{name}", __package__)
        except ModuleNotFoundError as exc:
            if exc.name == f"{__package__}.{name}":
                continue  # subcommand not built yet
            raise
        mod.register(sub)
    return parser


def _join_negative_ranges(argv):
    """``--range -0.6:0.6`` -> ``--range=-0.6:0.6``: argparse would read a value starting with '-' as an
    option ("expected one argument")."""
    out, i = [], 0
    while i < len(argv):
        a = argv[i]
        if a == "--range" and i + 1 < len(argv) and argv[i + 1].startswith("-") and ":" in argv[i + 1]:
            out.append(f"--range={argv[i + 1]}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


def main(argv=None) -> int:
    parser = build_parser()
    argv = _join_negative_ranges(list(sys.argv[1:] if argv is None else argv))
    try:
        args = parser.parse_args(argv)
        return int(args.func(args) or 0)
    except (BifurcError, ValueError, argparse.ArgumentTypeError) as exc:
        print(f"bifurc: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("bifurc: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
