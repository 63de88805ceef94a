"""The ``flyover`` command: one sub-command per capability, each registered by its package."""

from __future__ import annotations

import argparse
import importlib
import sys

from flyover.guarded import guarded_run
from flyover.io import check_output

DESCRIPTION = ("Multi-objective UAV path planning: test cases, exact and evolutionary solvers, tuning "
               "and the study's reports, one sub-command each.")

# Modules that add sub-commands; each has ``register(subparsers)``.
COMMAND_MODULES = (
    "flyover.instances.cli",
    "flyover.solvers.cli",
    "flyover.solvers.exact.cli",
    "flyover.solvers.emo.cli",
    "flyover.tuning.cli",
    "flyover.pipeline.cli",
    "flyover.demo",
)


class Parser(argparse.ArgumentParser):
    """argparse with a one-line error (usage stays available through --help)."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(prog="flyover", description=DESCRIPTION)
    parser.add_argument("--version", action="version", version=f"flyover {_version()}")
    subparsers = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as error:
            if error.name and name.startswith(error.name):
                continue  # that capability is not installed in this tree
            raise
        module.register(subparsers)
    return parser


def _version() -> str:
    from flyover import __version__

    return __version__


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)

    def work():
        if getattr(args, "out", None) is not None:  # refuse an unwritable output before any work
            check_output(args.out)
        return args.run(args)

    return guarded_run(f"flyover {args.command}", work)


if __name__ == "__main__":
    sys.exit(main())
