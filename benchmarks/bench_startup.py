"""Start-up time of the command line: ``flyover --help`` and ``flyover <command> --help``.

Each command is run REPEATS times in a fresh interpreter (the console script of the environment
this Python belongs to); the median and the best wall-clock time are printed with the machine's
load. The aim on an idle 2-core machine: ``flyover --help`` <= 0.15 s, every ``<command> --help``
<= 0.3 s. Run: ``.venv/bin/python benchmarks/bench_startup.py [--repeats 7]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

from flyover.cli import COMMANDS

AIM_TOP, AIM_COMMAND = 0.15, 0.3


def flyover_command() -> list[str]:
    script = Path(sys.executable).with_name("flyover")
    return [str(script)] if script.exists() else [sys.executable, "-m", "flyover"]


# As a user runs it: byte-code caching on (an environment may switch it off; the first run of each
# command writes the caches, and is not counted).
ENV = {name: value for name, value in os.environ.items() if name != "PYTHONDONTWRITEBYTECODE"}


def seconds(argv: list[str], repeats: int) -> list[float]:
    times = []
    subprocess.run(argv, check=True, stdout=subprocess.DEVNULL, env=ENV)
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run(argv, check=True, stdout=subprocess.DEVNULL, env=ENV)
        times.append(time.perf_counter() - start)
    return times


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    base = flyover_command()
    print(
        f"load average {' '.join(f'{v:.2f}' for v in os.getloadavg())}, {os.cpu_count()} cores, "
        f"{args.repeats} runs each"
    )
    print(f"{'command':<24} {'median s':>9} {'best s':>8} {'aim s':>6}")
    slow = 0
    for words, aim in [([], AIM_TOP), *(([name], AIM_COMMAND) for name in COMMANDS)]:
        times = seconds([*base, *words, "--help"], args.repeats)
        median = statistics.median(times)
        slow += median > aim
        print(
            f"{' '.join(['flyover', *words, '--help']):<24} {median:9.3f} {min(times):8.3f} {aim:6.2f}"
            f"{'  (over the aim)' if median > aim else ''}"
        )
    print(f"load average {' '.join(f'{v:.2f}' for v in os.getloadavg())} at the end")
    return 1 if slow else 0


if __name__ == "__main__":
    sys.exit(main())
