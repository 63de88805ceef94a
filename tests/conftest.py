"""Shared fixtures: the public test cases (read from ../shared, never copied) and tiny instances.

Where ``../shared`` is absent (a fresh clone on a user's machine), the tests that need a public
file read the dataset rebuilt by ``flyover.instances.dataset`` (what ``flyover instances dataset``
writes), built once per test run into a temporary folder, and the tests that compare against the
independent reference vectors compare against the same numbers recomputed here (objective values
by a scalar re-derivation of SPEC §3, ideal, payoff nadir and fronts by the exact solvers). Set
``FLYOVER_SHARED`` to another folder (``FLYOVER_SHARED=/nowhere``) to run the suite as a fresh
machine would.
"""

from __future__ import annotations

import fcntl
import json
import math
import os
import shutil
import signal
import tempfile
from functools import cache
from pathlib import Path

import numpy as np
import pytest

from flyover.instances import Instance, load
from flyover.instances.constants import DEFAULT, air_density_ratio
from flyover.instances.model import unused_columns

SHARED = Path(os.environ.get("FLYOVER_SHARED") or Path(__file__).resolve().parents[1].parent / "shared")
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


REBUILT_ENV = "FLYOVER_TEST_REBUILT"  # the run's folder of rebuilt files, shared by the xdist workers


def pytest_configure(config):
    if not hasattr(config, "workerinput") and not os.environ.get(REBUILT_ENV):
        folder = tempfile.mkdtemp(prefix="flyover-rebuilt-")
        os.environ[REBUILT_ENV] = folder  # inherited by the workers xdist starts after this hook
        config._flyover_rebuilt = folder


def pytest_unconfigure(config):
    folder = getattr(config, "_flyover_rebuilt", None)
    if folder:
        shutil.rmtree(folder, ignore_errors=True)
        os.environ.pop(REBUILT_ENV, None)


def rebuilt_file(name: str) -> Path:
    """The published file ``name`` as ``flyover instances dataset`` writes it, built once per run."""
    from flyover.instances import dataset

    folder = Path(os.environ.get(REBUILT_ENV) or tempfile.gettempdir())
    path = folder / f"{name}.mat"
    with open(folder / ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # one worker builds, the others wait and read
        if not path.exists():
            dataset.write(folder, [name])
    return path


def public_file(name: str) -> Path:
    """The public test case: ../shared's copy, or the rebuilt one (the same model) without it."""
    path = PUBLIC / f"{name}.mat"
    return path if path.exists() else rebuilt_file(name)


def public_files(test_case: int) -> list[Path]:
    """Every public file of test case ``test_case`` (T1: TestCase1_1..TestCase1_4)."""
    from flyover.instances.published import PUBLISHED

    files = sorted(PUBLIC.glob(f"TestCase{test_case}_*.mat"))
    return files or [public_file(n) for n in PUBLISHED if n.startswith(f"TestCase{test_case}_")]


def vectors(name: str) -> dict:
    """The independent reference vectors, or (without ../shared) the same fields recomputed."""
    path = VECTORS / f"{name}.json"
    if path.exists():
        return json.loads(path.read_text())
    return _Recomputed(name, _recompute)


def step_objectives(instance: Instance, cell_from, k_from, cell_to, k_to) -> np.ndarray:
    """SPEC §3 for one step with scalars only (0-based cells and levels): length, energy, risk."""
    c = DEFAULT
    (r0, c0), (r1, c1) = instance.row_col(cell_from), instance.row_col(cell_to)
    d = c.cell_m * math.hypot(int(r1) - int(r0), int(c1) - int(c0))
    climb = c.level_m * (k_to - k_from)
    dist = math.sqrt(d * d + climb * climb)
    rho_bar = c.rho0 * (float(instance.rho[k_from]) + float(instance.rho[k_to])) / 2
    hover = (c.mass_kg * c.g) ** 1.5 / math.sqrt(2 * rho_bar * c.disc_area_m2 * c.rotors)
    energy = hover * dist / c.speed_mps + c.mass_kg * c.g * max(climb, 0.0)
    lo, hi = sorted((k_from, k_to))
    risk = max(float(instance.risk[cell_from, phi]) for phi in range(lo, hi + 1))
    return np.array([dist, energy, risk])


class _Recomputed(dict):
    """The fields of a vectors file (or its fronts), each computed by ``compute(name, key)`` when
    first read (once per process)."""

    def __init__(self, name: str, compute):
        super().__init__()
        self.name = name
        self.compute = compute

    def __missing__(self, key):
        return self.compute(self.name, key)


@cache
def _instance(name: str) -> Instance:
    return load(public_file(name))


@cache
def _front(name: str, key: str) -> list:
    from flyover.solvers.exact.pareto import pareto_front

    return pareto_front(_instance(name), tuple(key.split("_"))).points().tolist()


def _recompute(name: str, key: str):
    from flyover.solvers.exact.dijkstra import reference_box
    from flyover.solvers.exact.supported import supported_front

    instance = _instance(name)
    if key == "fronts":
        return _Recomputed(name, _front)
    if key in ("ideal", "payoff_nadir"):
        return reference_box(instance)[key == "payoff_nadir"].tolist()
    if key == "paths":  # feasible paths of the weighted-sum optima, valued step by step
        paths = []
        for s in supported_front(instance, ("length", "energy", "risk"), n_weights=30).solutions:
            cells, levels = [int(x) for x in s.path.cells], [int(k) for k in s.path.levels]
            steps = zip(cells, levels, cells[1:], levels[1:])
            value = sum(step_objectives(instance, *step) for step in steps)
            paths.append({**s.path.to_json(instance), "length": value[0], "energy": value[1], "risk": value[2]})
        return paths
    raise KeyError(key)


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
