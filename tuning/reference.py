"""Reference fronts for IGD+: the exact front where one is known, else a FIXED set of reference
points made before tuning starts (exact supported points plus any given fronts, ``write_points``).
IGD+ is never scored against a growing set, so a run's cost does not depend on completion order.

The union of every front seen on an instance is kept as a report (the best points found). The union
is one JSON file per instance (``{"instance", "points": [[length, energy, risk], ...]}``,
non-dominated, sorted) in a folder shared by all workers; updates hold an exclusive ``fcntl`` lock
so that parallel target runs (Dask workers are separate processes) never lose each other's points.
"""

from __future__ import annotations

import fcntl
import json
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from flyover.core.errors import InputError
from flyover.core.io import open_to_append, write_json

# ---- fixed reference points ---------------------------------------------------------------------


def write_points(path, name: str, points: np.ndarray) -> Path:
    """The distinct non-dominated ``points`` of instance ``name`` as a reference-points file."""
    return write_json(path, {"instance": name, "points": nondominated_points(points).tolist()}, indent=None)


def read_points(path) -> tuple[str, np.ndarray]:
    """(instance name, (n,3) points) of a reference-points file (or a seen-fronts union file)."""
    try:
        data = json.loads(Path(path).read_text())
        return str(data["instance"]), np.array(data["points"], dtype=float).reshape(-1, 3)
    except (OSError, ValueError, KeyError, TypeError) as error:
        raise InputError(f"not a reference-points file: {error}", where=str(path)) from None


# ---- the union of seen fronts (a report) ---------------------------------------------------------


def nondominated_points(F: np.ndarray) -> np.ndarray:
    """The distinct non-dominated rows of F (minimisation), sorted lexicographically."""
    from flyover.solvers.indicators import nondominated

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
        with open_to_append(self.folder / f".{name}.lock") as lock:  # never truncating through a link
            fcntl.flock(lock, fcntl.LOCK_EX)
            try:
                yield
            finally:
                fcntl.flock(lock, fcntl.LOCK_UN)


# ---- the fixed reference without an exact front --------------------------------------------------

SUPPORTED_WEIGHTS = 10  # weighted sums of the sweep: with the 6 lexicographic optima, 16 Dijkstra runs


def supported_sweep(instance, n_weights: int = SUPPORTED_WEIGHTS):
    """The exact solvers' supported-points sweep (:func:`flyover.solvers.exact.supported.supported_front`),
    the one generator of supported points, over the three objectives: a Front whose stats also
    hold the sweep's weighted optima."""
    from flyover.solvers.exact.supported import supported_front
    from flyover.solvers.objectives import OBJECTIVES

    return supported_front(instance, OBJECTIVES, n_weights)


def supported_points(instance, n_weights: int = SUPPORTED_WEIGHTS) -> np.ndarray:
    """Exact Pareto-optimal (length, energy, risk) points for the fixed reference: the points of
    :func:`supported_sweep`."""
    return supported_sweep(instance, n_weights).points()
