"""Shared fixtures: the public test cases (read from ../shared, never copied) and tiny instances."""

from __future__ import annotations

import json
import signal
from pathlib import Path

import numpy as np
import pytest

from flyover.instances import Instance, load
from flyover.instances.constants import DEFAULT, air_density_ratio
from flyover.instances.model import unused_columns

SHARED = Path(__file__).resolve().parents[1].parent / "shared"
PUBLIC = SHARED / "instances" / "public"
VECTORS = SHARED / "vectors"
DATA = Path(__file__).resolve().parent / "data"  # small files written by the project's own code
PUBLIC_NAMES = [f"TestCase{t}_{v}" for t in (1, 2) for v in (1, 2, 3)]

# A suite started in the background of a non-interactive shell (`cmd &`) inherits SIGINT ignored,
# and so would every process the tests start: the tests that press Ctrl-C on a study, a tuning or a
# command need it as a terminal leaves it, so the suite takes Python's own handler back (its
# children then start with the default action).
if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


def public_file(name: str) -> Path:
    path = PUBLIC / f"{name}.mat"
    if not path.exists():
        pytest.skip(f"public test case {path} is not available")
    return path


def vectors(name: str) -> dict:
    path = VECTORS / f"{name}.json"
    if not path.exists():
        pytest.skip(f"reference vectors {path} are not available")
    return json.loads(path.read_text())


def tiny_instance(seed: int, rows: int = 4, cols: int = 4, levels: int = 4, obstacle_share: float = 0.4) -> Instance:
    """A small random instance for brute-force checks: start in the first column, goal in the last."""
    rng = np.random.default_rng(seed)
    n = rows * cols
    while True:
        obstacle = np.where(rng.random(n) < obstacle_share, rng.integers(1, levels, n), 0)
        ceiling = np.maximum(obstacle, rng.integers(0, levels, n))
        start = (int(rng.integers(rows)), 0)
        goal = (int(rng.integers(rows)), cols - 1)
        try:
            return Instance(
                name=f"tiny{seed}",
                shape=(rows, cols),
                obstacle=obstacle,
                ceiling=ceiling,
                risk=rng.random((n, levels)),
                rho=air_density_ratio(DEFAULT.altitudes(levels)),
                start=start,
                goal=goal,
                start_level=0,
                unused=unused_columns((rows, cols), start, goal),
            )
        except Exception:  # unreachable goal: draw again
            seed += 1000
            rng = np.random.default_rng(seed)


@pytest.fixture(scope="session")
def t1():
    return load(public_file("TestCase1_1"))
