"""The first command after an install against the later ones: numba's compiled kernels.

    python benchmarks/bench_cold_start.py [--instance FILE] [--no-warmup] [--clone]

Default: an empty numba cache (a fresh ``NUMBA_CACHE_DIR``, as after a fresh clone), then the
warm-up ``make setup`` runs (``python -m flyover.warmup``, timed; skipped with ``--no-warmup``:
the cold start as it was before), then each command twice in fresh processes, timed:
``flyover exact --objectives length,risk`` and ``flyover solve --operators flyover`` on
TestCase1_4. The aim: the first call within 2x the second. ``--clone``: the real thing instead —
a clone of this repository's HEAD in a temporary folder, ``make setup`` there (its own
environment and numba's cache in its own ``__pycache__``), then the same commands with that
environment. Prints the machine's load with the times.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_INSTANCE = ROOT.parent / "shared" / "instances" / "public" / "TestCase1_4.mat"


def timed(argv, env, cwd=None) -> float:
    start = time.perf_counter()
    subprocess.run(argv, check=True, env=env, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - start


def load() -> str:
    return " ".join(f"{v:.2f}" for v in os.getloadavg())


def commands(flyover: str, instance: str, folder: Path) -> dict:
    out = str(folder / "out.json")
    return {
        "exact length,risk": [flyover, "exact", "--instance", instance, "--objectives", "length,risk"]
        + ["--quiet", "--out", out],
        "solve --operators flyover": [flyover, "solve", "--instance", instance, "--algorithm", "nsga2"]
        + ["--evaluations", "2000", "--seed", "1", "--operators", "flyover", "--quiet", "--out", out],
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--instance", default=str(DEFAULT_INSTANCE))
    parser.add_argument("--no-warmup", action="store_true", help="skip the warm-up (the cold start without it)")
    parser.add_argument("--clone", action="store_true", help="a fresh clone and `make setup` instead")
    args = parser.parse_args()
    env = dict(os.environ, OMP_NUM_THREADS=os.environ.get("OMP_NUM_THREADS", "1"))
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        print(f"load average {load()} at the start, {os.cpu_count()} cores")
        if args.clone:
            repo = folder / "clone"
            subprocess.run(["git", "clone", "-q", str(ROOT), str(repo)], check=True)
            setup = timed(["make", "setup", f"PYTHON={sys.executable}"], env, cwd=repo)
            print(f"make setup (install and warm-up) in the clone: {setup:.1f} s")
            flyover = str(repo / ".venv" / "bin" / "flyover")
        else:
            env["NUMBA_CACHE_DIR"] = str(folder / "numba-cache")
            flyover = str(Path(sys.executable).with_name("flyover"))
            if not args.no_warmup:
                warm = timed([sys.executable, "-m", "flyover.warmup", "--quiet"], env)
                print(f"warm-up (python -m flyover.warmup) into an empty numba cache: {warm:.1f} s")
            else:
                print("no warm-up: an empty numba cache")
        for name, argv in commands(flyover, args.instance, folder).items():
            first = timed(argv, env)
            second = timed(argv, env)
            print(f"flyover {name:<28} first {first:6.2f} s   second {second:6.2f} s   ratio {first / second:5.2f}")
        print(f"load average {load()} at the end")
    return 0


if __name__ == "__main__":
    sys.exit(main())
