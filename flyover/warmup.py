"""Compile the numba kernels once, so that the first real command is not the one that pays.

    python -m flyover.warmup [--quiet]

Every kernel is ``@njit(cache=True)``: compiled on its first call and written to numba's cache
(``__pycache__`` beside each module, or ``NUMBA_CACHE_DIR``), which later processes load. ``make
setup`` runs this module after installing, so the compilation happens there: the commands
``flyover exact`` (BOA*, BOBA*, NAMOA*dr, the apex search, supported points, the box) and
``flyover solve`` (both operator sets, all three algorithms, both modes) run here on a small
generated instance, in this process, with the argument types the commands use. Nothing is
written outside a temporary folder but the cache.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

SIZE = 16  # cells per side of the warm-up instance: every kernel runs, in well under a second each


def commands(folder: Path) -> list[list[str]]:
    """The command lines that reach every compiled kernel, on ``folder``/warm.mat."""
    from flyover.solvers.emo.components import OPERATOR_SETS
    from flyover.solvers.emo.table import ALGORITHMS, MODES

    mat = str(folder / "warm.mat")
    out = str(folder / "out.json")
    exact = ["exact", "--instance", mat, "--out", out, "--quiet"]
    runs = [
        ["instances", "generate", "--size", str(SIZE), "--out", mat],
        [*exact, "--objectives", "length,risk"],
        [*exact, "--objectives", "length,risk", "--search", "boba*"],
        [*exact, "--objectives", "length,energy,risk"],
        [*exact, "--objectives", "length,energy,risk", "--method", "approx"],
        [*exact, "--objectives", "length,risk", "--method", "approx"],
        [*exact, "--objectives", "length,energy,risk", "--method", "supported", "--n-weights", "3"],
    ]
    for operators in OPERATOR_SETS:
        for algorithm in ALGORITHMS:
            for mode in MODES:
                runs.append(
                    ["solve", "--instance", mat, "--algorithm", algorithm, "--evaluations", "40", "--pop", "20"]
                    + ["--seed", "1", "--operators", operators, "--mode", mode, "--quiet", "--out", out]
                )
    return runs


def compile_growth() -> None:
    """The search state's compaction (``search_state.compact_segments``), which a small instance
    never reaches (its pools never fill), for each layout the searches use: open labels with int64
    parents (BOA*, BOBA*) and int32 ones (NAMOA*dr, the apex search), staircases without parents."""
    import numpy as np

    from flyover.solvers.exact.search_state import NO_PARENTS, compact_segments

    for columns, parents in ((2, np.zeros(8, dtype=np.int64)), (3, np.zeros(8, dtype=np.int32)), (2, NO_PARENTS)):
        start, size, cap = np.array([0, 4]), np.array([1, 2]), np.array([4, 4])
        compact_segments(np.zeros((8, columns)), parents, start, size, cap)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quiet", action="store_true")
    args = parser.parse_args(argv)
    from flyover.cli import main as flyover

    began = time.perf_counter()
    with tempfile.TemporaryDirectory() as folder:
        for words in commands(Path(folder)):
            start = time.perf_counter()
            status = flyover(words)
            if status:
                print(f"warm-up: flyover {' '.join(words)} failed ({status})", file=sys.stderr)
                return status
            if not args.quiet:
                print(
                    f"warm-up: flyover {' '.join(words[:2])} ... {time.perf_counter() - start:.1f} s", file=sys.stderr
                )
    compile_growth()
    print(f"warm-up: numba kernels compiled and cached in {time.perf_counter() - began:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
