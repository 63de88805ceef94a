"""The ``flyover`` command: one sub-command per capability, each registered by its package."""

from __future__ import annotations

import argparse
import importlib
import sys

from flyover.core.guarded import guarded_run, quiet_interrupts, take_interrupts_back
from flyover.core.io import check_output
from flyover.solvers.emo.table import spelled_out

DESCRIPTION = (
    "Multi-objective UAV path planning: test cases, exact and evolutionary solvers, tuning "
    "and the study's reports, one sub-command each."
)

# The sub-commands, in the order --help lists them: name -> (module with ``register(subparsers)``,
# one-line help). Only the module of the command being run is imported, so that ``flyover --help``
# starts at once; tests/flyover/test_cli_startup.py checks that each help line is the one its module registers.
COMMANDS = {
    "instances": ("flyover.instances.cli", "generate, describe and draw test cases"),
    "evaluate": ("flyover.solvers.cli", "check paths against the model and compute their objectives"),
    "exact": ("flyover.solvers.exact.cli", "exact Pareto front, supported points or a MILP optimum"),
    "solve": (
        "flyover.solvers.emo.cli",
        f"run {spelled_out()} with the paper's or flyover's operators, or chosen components",
    ),
    "tune": (
        "flyover.tuning.cli",
        "tune pop, CR, MP, mu (and flyover's operator components) with SMAC3, or at random as a baseline",
    ),
    "references": (
        "flyover.pipeline.references_cli",
        "check, export or compute the published reference fronts of the paper's 20 instances",
    ),
    "study": ("flyover.pipeline.cli", "run the whole study (dvc repro) with a profile"),
    "plan": ("flyover.pipeline.cli", "how many runs a profile makes and roughly how long"),
    "publish": ("flyover.pipeline.publish", "copy the study's up-to-date report into a folder to commit"),
    "demo": ("flyover.demo", "a first run: random feasible paths on a small instance, drawn"),
}


class Parser(argparse.ArgumentParser):
    """argparse with a one-line error (usage stays available through --help)."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


class _OnlyOne:
    """The sub-parsers action as a module's ``register`` sees it, passing on only the command wanted
    (a module may register several); the others' parsers are made and dropped."""

    def __init__(self, subparsers, wanted: str):
        self._subparsers, self._wanted = subparsers, wanted

    def add_parser(self, name, **kwargs):
        if name == self._wanted:
            return self._subparsers.add_parser(name, **kwargs)
        return Parser(prog=name, add_help=False)


def build_parser(argv=None) -> argparse.ArgumentParser:
    """The parser for ``argv``: the full parser of the command it names, a one-line entry for each
    other command (which is all ``flyover --help`` shows)."""
    parser = Parser(prog="flyover", description=DESCRIPTION)
    parser.add_argument("--version", action="version", version=f"flyover {_version()}")
    subparsers = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    wanted = command_in(sys.argv[1:] if argv is None else argv)
    for name, (module, help_line) in COMMANDS.items():
        if name == wanted:
            importlib.import_module(module).register(_OnlyOne(subparsers, name))
        else:
            subparsers.add_parser(name, help=help_line, add_help=False)
    return parser


def command_in(argv) -> str | None:
    """The sub-command argv names: its first word that is no option (the top level takes no values)."""
    for word in argv:
        if word == "--":
            continue
        if not word.startswith("-"):
            return word if word in COMMANDS else None
    return None


def _version() -> str:
    from flyover import __version__

    return __version__


def main(argv=None) -> int:
    quiet_interrupts("flyover")  # Ctrl-C while the command's modules are imported: one line too
    try:
        args = build_parser(argv).parse_args(argv)
    except BaseException:  # --help, a usage error: the process's handler as it was
        take_interrupts_back()
        raise

    def work():
        if getattr(args, "out", None) is not None:  # refuse an unwritable output before any work
            check_output(args.out)
        return args.run(args)

    return guarded_run(f"flyover {args.command}", work)


if __name__ == "__main__":
    sys.exit(main())
