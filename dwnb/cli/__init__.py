"""The `dwnb` command line. Each subcommand lives in its own module with a
`register(subparsers)` function; `main` turns known errors into one line on
stderr and exit status 2, never a traceback."""
from __future__ import annotations

import argparse
import sys

from dwnb.cli import (animate_cmd, body_cmd, cache_cmd, dataset_cmd, drape_cmd, eval_cmd, index_cmd, mesh_cmd,
                      pattern_cmd, pose_cmd, render_cmd, run_cmd, segmenter_cmd, train_cmd)

# Modules that add subcommands, in the order `dwnb --help` lists them.
SUBCOMMANDS = [run_cmd, pattern_cmd, mesh_cmd, render_cmd, body_cmd, pose_cmd, drape_cmd, animate_cmd, dataset_cmd,
               train_cmd, segmenter_cmd, eval_cmd, index_cmd, cache_cmd]


class UsageError(Exception):
    """A problem with the user's input that the CLI reports in one line (exit 2)."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="dwnb", description="Sewing patterns and draped garments from one photo, offline."
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for module in SUBCOMMANDS:
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print("dwnb: interrupted", file=sys.stderr)
        return 130
    except (UsageError, ValueError, OSError, RuntimeError) as exc:
        # PatternError is a ValueError; C++ errors arrive as ValueError/RuntimeError.
        print(f"dwnb {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
