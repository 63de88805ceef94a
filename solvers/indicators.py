"""SPEC §7's rulers: the exact box, hypervolume and IGD+ (computed by moocore, not here).

Normalisation: f~_i = (Z_i - z*_i) / (z^nad_i - z*_i) with z* the ideal (exact single-objective
optima) and z^nad the exact front's nadir when a front is known, else the payoff-table nadir.
Reference point 1.1 in every normalised coordinate; points that do not dominate it add nothing.
"""

from __future__ import annotations

from dataclasses import dataclass

import moocore
import numpy as np

REFERENCE_POINT = 1.1


def as_points(F, d: int) -> np.ndarray:
    """F as an (n, d) float array of objective vectors; an empty input gives shape (0, d).
    Any other shape is a ValueError: a (3, 2) array must not be read as two 3-D points."""
    points = np.asarray(F, dtype=float)
    if points.size == 0 and (points.ndim == 1 or (points.ndim == 2 and len(points) == 0)):
        return points.reshape(0, d)
    if points.ndim != 2 or points.shape[1] != d:
        raise ValueError(f"expected objective vectors of shape (n, {d}), got shape {points.shape}")
    return points


def _columns(F) -> int:
    """The column count of a 2-D array (0 otherwise, which :func:`as_points` then refuses unless empty)."""
    shape = np.shape(F)
    return shape[1] if len(shape) == 2 else 0


@dataclass(frozen=True, eq=False)
class Box:
    """Ideal and nadir of (length, energy, risk); a zero range normalises by 1 (no scaling)."""

    ideal: np.ndarray
    nadir: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "ideal", np.asarray(self.ideal, dtype=float))
        object.__setattr__(self, "nadir", np.asarray(self.nadir, dtype=float))

    @property
    def scale(self) -> np.ndarray:
        span = self.nadir - self.ideal
        return np.where(span > 0, span, 1.0)

    def normalise(self, F) -> np.ndarray:
        F = as_points(F, len(self.ideal))
        return (F - self.ideal) / self.scale

    def to_json(self) -> dict:
        return {"ideal": self.ideal.tolist(), "nadir": self.nadir.tolist()}


def reference_points(front) -> np.ndarray:
    points = front.points(("length", "energy", "risk")) if hasattr(front, "points") else front
    try:
        points = as_points(points, 3)
    except ValueError:
        raise ValueError(f"a reference front needs (length, energy, risk) rows, got shape {np.shape(points)}") from None
    if len(points) == 0:
        raise ValueError("a reference front needs at least one (length, energy, risk) row")
    return points


def payoff_box(instance) -> Box:
    """The ideal and payoff-table nadir of ``instance`` (``solvers.exact.dijkstra.reference_box``:
    seconds to minutes on a large grid, so a caller that knows it passes it on)."""
    from flyover.solvers.exact.dijkstra import reference_box

    return Box(*reference_box(instance))


def box_for(instance, reference_front=None, *, payoff: Box | None = None) -> Box:
    """The exact box: ideal from the exact single-objective optima, nadir from the front if given
    (a Front or an (n, 3) array of objective vectors), else the payoff-table nadir. ``payoff`` is
    the instance's :func:`payoff_box` when already known (computed here otherwise)."""
    payoff = payoff_box(instance) if payoff is None else payoff
    if reference_front is None:
        return payoff
    return Box(payoff.ideal, reference_points(reference_front).max(axis=0))


# -- indicators (normalised space) ----------------------------------------------------------


def hypervolume_normalised(Fn) -> float:
    Fn = as_points(Fn, _columns(Fn))
    if len(Fn) == 0:
        return 0.0
    return float(moocore.hypervolume(Fn, ref=np.full(Fn.shape[1], REFERENCE_POINT)))


def igd_plus_normalised(Fn, reference_Fn) -> float:
    reference_Fn = as_points(reference_Fn, _columns(reference_Fn))
    Fn = as_points(Fn, reference_Fn.shape[1])
    if len(Fn) == 0:
        return float("inf")
    return float(moocore.igd_plus(Fn, reference_Fn))


def hypervolume(F, box: Box) -> float:
    """HV of objective vectors F (n, 3) in the box's normalised space, reference point 1.1."""
    return hypervolume_normalised(box.normalise(F))


def igd_plus(F, reference_F, box: Box) -> float:
    """IGD+ of F to the reference set, both normalised by the box (inf for an empty F)."""
    return igd_plus_normalised(box.normalise(F), box.normalise(reference_F))


def weighted_sum(Fn, weights) -> np.ndarray:
    """(w len~ + (1 - w) energy~, risk~) from normalised (length, energy, risk) rows, ``weights`` one
    number or one per row: the one formula of the weighted mode and of the paper's 2-D space."""
    Fn = as_points(Fn, 3)
    return np.column_stack([weights * Fn[:, 0] + (1.0 - weights) * Fn[:, 1], Fn[:, 2]])


def combined_space(Fn) -> np.ndarray:
    """The paper's two-objective space from normalised (length, energy, risk):
    (0.5 len~ + 0.5 energy~, risk~)."""
    return weighted_sum(Fn, 0.5)


def nondominated(F) -> np.ndarray:
    """Mask of the non-dominated rows (minimisation); of equal rows only the first is kept."""
    F = as_points(F, _columns(F))
    if len(F) == 0:
        return np.zeros(0, dtype=bool)
    return moocore.is_nondominated(F, keep_weakly=False)


# -- an upper bound on the true front's HV -------------------------------------------------------


def hypervolume_upper_bound(weighted_optima, box: Box) -> float:
    """An upper bound on the HV of the true Pareto front (same normalised space and reference point
    as :func:`hypervolume`), from weighted-sum optima: rows ``[w_length, w_energy, w_risk, c]`` with
    w >= 0 in objective units and c <= min over all feasible paths f of w.f (as
    ``solvers.exact.supported.supported_front`` records them).

    Why a bound: a point x the front dominates has some Pareto-optimal p <= x, so w.x >= w.p >= c;
    and p >= the ideal, so x >= 0 in normalised units. With y = (x - ideal) / scale the half-space
    reads (w * scale).y >= c - w.ideal. The dominated region up to the reference point therefore
    lies in the convex polytope U = {y in [0, 1.1]^d : (w * scale).y >= c - w.ideal for every row},
    and HV(true front) <= vol(U). An empty or flat U gives 0.0."""
    rows = np.asarray(weighted_optima, dtype=float).reshape(-1, len(box.ideal) + 1)
    weights, c = rows[:, :-1], rows[:, -1]
    # scipy's form: A y + b <= 0 for each row [A, b]
    cuts = np.column_stack([-weights * box.scale, c - weights @ box.ideal])
    norms = np.linalg.norm(cuts[:, :-1], axis=1)
    if np.any((norms == 0) & (cuts[:, -1] > 0)):  # 0 >= c > 0: nothing is feasible
        return 0.0
    cuts = cuts[norms > 0] / norms[norms > 0, None]  # unit normals: the same scale for every cut
    halfspaces = np.vstack([cuts, _cube_faces(len(box.ideal))])
    centre = _chebyshev_centre(halfspaces)
    if centre is None:
        return 0.0
    from scipy.spatial import ConvexHull, HalfspaceIntersection

    vertices = HalfspaceIntersection(halfspaces, centre).intersections
    return float(ConvexHull(vertices).volume)


def _cube_faces(d: int) -> np.ndarray:
    """0 <= y_k <= 1.1 as rows [A, b] of A y + b <= 0."""
    eye = np.eye(d)
    return np.vstack([np.column_stack([-eye, np.zeros(d)]), np.column_stack([eye, np.full(d, -REFERENCE_POINT)])])


def _chebyshev_centre(halfspaces: np.ndarray, min_radius: float = 1e-9) -> np.ndarray | None:
    """The centre of the largest ball inside {y : A y + b <= 0}, rows of A of unit length (a point
    well inside, which the half-space intersection needs), or None where that ball's radius is
    below min_radius (empty or flat: no volume worth computing)."""
    from scipy.optimize import linprog

    A, b = halfspaces[:, :-1], halfspaces[:, -1]
    d = A.shape[1]
    objective = np.zeros(d + 1)
    objective[-1] = -1.0  # maximise the radius
    result = linprog(
        objective,
        A_ub=np.hstack([A, np.ones((len(A), 1))]),
        b_ub=-b,
        bounds=[(None, None)] * d + [(0, None)],
        method="highs",
    )
    if result.status != 0 or result.x[-1] < min_radius:
        return None
    return result.x[:-1]
