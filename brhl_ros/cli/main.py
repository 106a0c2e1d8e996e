"""The ``brhl`` command: experiments, plots, reports and bag tools from one entry point.

Each sub-command lives in its own module exposing ``register(subparsers)``, which adds its parser
and sets ``func(args) -> int``. A :class:`brhl_ros.errors.BrhlError` prints as one line.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from typing import Sequence

from ..errors import BrhlError

#: Modules contributing sub-commands, in the order ``brhl --help`` lists them.
COMMAND_MODULES = (
    "brhl_ros.cli.run_cmd",
    "brhl_ros.cli.results_cmd",
    "brhl_ros.cli.compare_cmd",
    "brhl_ros.cli.tune_cmd",
    "brhl_ros.cli.faults_cmd",
    "brhl_ros.cli.bag_cmd",
    "brhl_ros.cli.models_cmd",
    "brhl_ros.cli.urdf_cmd",
    "brhl_ros.cli.gait_cmd",
)


def build_parser() -> argparse.ArgumentParser:
    """Return the full argument parser with every available sub-command."""
    parser = argparse.ArgumentParser(prog="brhl", description=(__doc__ or "").partition("\n")[0])
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name != name:
                raise
            continue
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``brhl``; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except BrhlError as exc:
        print(f"brhl {args.command}: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print(f"brhl {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
