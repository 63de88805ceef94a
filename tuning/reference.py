"""Reference fronts for IGD+: the exact front where one is known, else the union of every front seen
on that instance, kept up to date on disk.

The union is one JSON file per instance (``{"instance", "points": [[length, energy, risk], ...]}``,
non-dominated, sorted) in a folder shared by all workers; updates hold an exclusive ``fcntl`` lock
so that parallel target runs (Dask workers are separate processes) never lose each other's points.
"""

from __future__ import annotations

import fcntl
import json
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from flyover.io import write_json
from instances.errors import InputError
from solvers.objectives import OBJECTIVES


# ---- exact fronts -------------------------------------------------------------------------------

def read_front_points(path) -> tuple[str, bool, np.ndarray]:
    """(instance name, exact flag, (n,3) objective vectors) of a front file of the exact solvers."""
    try:
        front = json.loads(Path(path).read_text())
        points = np.array([[s[name] for name in OBJECTIVES] for s in front["solutions"]], dtype=float)
        exact = bool(front.get("exact", False)) and tuple(front.get("objectives", ())) == OBJECTIVES
        return str(front["instance"]), exact, points.reshape(-1, 3)
    except (OSError, ValueError, KeyError, TypeError) as error:
        raise InputError(f"not a front file: {error}", where=str(path)) from None


# ---- the union of seen fronts -------------------------------------------------------------------

def nondominated_points(F: np.ndarray) -> np.ndarray:
    """The distinct non-dominated rows of F (minimisation), sorted lexicographically."""
    from solvers.indicators import nondominated

    F = np.unique(np.asarray(F, dtype=float).reshape(-1, 3), axis=0)
    return F[nondominated(F)] if len(F) else F


class SeenFronts:
    """The on-disk union of all fronts seen per instance."""

    def __init__(self, folder):
        self.folder = Path(folder)

    def path(self, name: str) -> Path:
        return self.folder / f"{name}.json"

    def points(self, name: str) -> np.ndarray:
        path = self.path(name)
        if not path.exists():
            return np.empty((0, 3))
        return np.array(json.loads(path.read_text())["points"], dtype=float).reshape(-1, 3)

    def merge(self, name: str, F: np.ndarray) -> np.ndarray:
        """Add F to the union of ``name`` and return the updated union."""
        with self._locked(name):
            union = nondominated_points(np.vstack([self.points(name), np.asarray(F, float).reshape(-1, 3)]))
            write_json(self.path(name), {"instance": name, "points": union.tolist()}, indent=None)
        return union

    @contextmanager
    def _locked(self, name: str):
        self.folder.mkdir(parents=True, exist_ok=True)
        with open(self.folder / f".{name}.lock", "w") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            try:
                yield
            finally:
                fcntl.flock(lock, fcntl.LOCK_UN)


# ---- a head start for the union -----------------------------------------------------------------

def supported_points(instance, partitions: int = 6) -> np.ndarray:
    """Exact Pareto-optimal points to start a seen-front union from: the lexicographic
    single-objective optima and the weighted-sum optima for the strictly positive weights of a
    simplex lattice (a zero weight could return a dominated tie; each point is one Dijkstra on
    the state graph). Without them the first run on an instance would be its own
    reference (IGD+ = 0), favouring whichever configuration SMAC3 happens to try first."""
    from solvers.exact.dijkstra import optimum, single_objective_optima

    points = [s.objectives for s in single_objective_optima(instance)]
    for i in range(1, partitions):
        for j in range(1, partitions - i):
            weights = (i / partitions, j / partitions, (partitions - i - j) / partitions)
            points.append(optimum(instance, weights).objectives)
    return np.array(points, dtype=float)
