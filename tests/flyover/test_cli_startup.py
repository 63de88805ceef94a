"""The command line starts at once: its table names every command with its module's own help line,
and ``--help`` loads none of the heavy libraries (benchmarks/bench_startup.py times it)."""

import argparse
import importlib
import json
import subprocess
import sys

import pytest

from flyover.cli import COMMANDS, _OnlyOne, build_parser, command_in

HEAVY = ("pymoo", "numba", "scipy", "matplotlib", "seaborn", "pandas", "smac", "ConfigSpace", "dask", "dvc")


def registered_help(name: str) -> str:
    """The help line the command's module gives it, read from the module's own parser."""
    module, _ = COMMANDS[name]
    top = argparse.ArgumentParser()
    subparsers = top.add_subparsers()
    importlib.import_module(module).register(_OnlyOne(subparsers, name))
    [action] = [a for a in subparsers._choices_actions if a.dest == name]
    return action.help


@pytest.mark.parametrize("name", list(COMMANDS))
def test_the_table_gives_each_command_its_modules_help_line(name):
    assert COMMANDS[name][1] == registered_help(name)


def test_every_module_registers_only_commands_of_the_table():
    class Recorder:
        def __init__(self):
            self.names = []

        def add_parser(self, name, **kwargs):
            self.names.append(name)
            return argparse.ArgumentParser(prog=name)

    for module in {module for module, _ in COMMANDS.values()}:
        recorder = Recorder()
        importlib.import_module(module).register(recorder)
        seen = recorder.names
        assert seen and all(COMMANDS[name][0] == module for name in seen), (module, seen)


def test_command_in_finds_the_first_word_that_is_no_option():
    assert command_in(["--version"]) is None
    assert command_in(["solve", "--help"]) == "solve"
    assert command_in(["-h", "plan"]) == "plan"
    assert command_in(["nosuch"]) is None


def test_parser_of_a_command_is_the_full_one_and_the_others_stay_one_liners():
    args = build_parser(["solve", "--instance", "x.mat"]).parse_args(
        ["solve", "--instance", "x.mat", "--algorithm", "nsga2", "--evaluations", "10", "--seed", "1", "--out", "o"]
    )
    assert (args.command, args.algorithm, args.evaluations) == ("solve", "nsga2", 10)
    with pytest.raises(SystemExit) as stop:
        build_parser(["nosuch"]).parse_args(["nosuch"])
    assert stop.value.code == 2


def loaded_after(argv: list[str]) -> set[str]:
    code = (
        "import sys, json\nfrom flyover.cli import main\n"
        "try:\n    main(sys.argv[1:])\nexcept SystemExit:\n    pass\n"
        "sys.stderr.write(json.dumps(sorted({m.split('.')[0] for m in sys.modules})))"
    )
    done = subprocess.run([sys.executable, "-c", code, *argv], capture_output=True, text=True, check=True)
    return set(json.loads(done.stderr.strip().splitlines()[-1]))


@pytest.mark.parametrize("argv", [["--help"], *([name, "--help"] for name in COMMANDS)], ids=" ".join)
def test_help_loads_no_heavy_library(argv):
    loaded = loaded_after(argv)
    assert not loaded.intersection(HEAVY), sorted(loaded.intersection(HEAVY))
    if argv == ["--help"]:
        assert "numpy" not in loaded
