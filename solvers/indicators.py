"""SPEC §7's rulers: the exact box, hypervolume and IGD+ (computed by moocore, not here).

Normalisation: f~_i = (Z_i - z*_i) / (z^nad_i - z*_i) with z* the ideal (exact single-objective
optima) and z^nad the exact front's nadir when a front is known, else the payoff-table nadir.
Reference point 1.1 in every normalised coordinate; points that do not dominate it add nothing.

A :class:`Box` is any ideal and nadir; the project names each by what it is: ``exact_box`` (this
one, :func:`box_for`: ideal to the exact front's nadir, else to the payoff nadir; the runs' and
Table II's), ``payoff`` (ideal to the payoff nadir, :func:`payoff_box`: the operators' box),
``study_box`` (Table I's, ``reports.scoring``) and ``tuning_box`` (the tuning HV's, ``tuning.box``).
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


def combined_hv(F, box: Box) -> float:
    """HV of (n, 3) objective vectors in ``box``'s two-objective space (:func:`combined_space` of
    the normalised points): Table I's measure, in the study box and in a tuning box alike."""
    F = as_points(F, 3)
    return hypervolume_normalised(combined_space(box.normalise(F))) if len(F) else 0.0


def nondominated(F) -> np.ndarray:
    """Mask of the non-dominated rows (minimisation); of equal rows only the first is kept."""
    F = as_points(F, _columns(F))
    if len(F) == 0:
        return np.zeros(0, dtype=bool)
    return moocore.is_nondominated(F, keep_weakly=False)


# -- an upper bound on the true front's HV -------------------------------------------------------


def hypervolume_upper_bound(weighted_optima, exact_box: Box) -> float:
    """An upper bound on the HV of the true Pareto front (same normalised space and reference point
    as :func:`hypervolume`), from weighted-sum optima: rows ``[w_length, w_energy, w_risk, c]`` with
    w >= 0 in objective units and c <= min over all feasible paths f of w.f (as
    ``solvers.exact.supported.supported_front`` records them).

    Why a bound: a point x the front dominates has some Pareto-optimal p <= x, so w.x >= w.p >= c;
    and p >= the ideal, so x >= 0 in normalised units. With y = (x - ideal) / scale the half-space
    reads (w * scale).y >= c - w.ideal. The dominated region up to the reference point therefore
    lies in the convex polytope U = {y in [0, 1.1]^d : (w * scale).y >= c - w.ideal for every row},
    and HV(true front) <= vol(U). An empty or flat U gives 0.0."""
    rows = np.asarray(weighted_optima, dtype=float).reshape(-1, len(exact_box.ideal) + 1)
    weights, c = rows[:, :-1], rows[:, -1]
    # scipy's form: A y + b <= 0 for each row [A, b]
    cuts = np.column_stack([-weights * exact_box.scale, c - weights @ exact_box.ideal])
    norms = np.linalg.norm(cuts[:, :-1], axis=1)
    if np.any((norms == 0) & (cuts[:, -1] > 0)):  # 0 >= c > 0: nothing is feasible
        return 0.0
    cuts = cuts[norms > 0] / norms[norms > 0, None]  # unit normals: the same scale for every cut
    halfspaces = np.vstack([cuts, _cube_faces(len(exact_box.ideal))])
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


# -- the HV sandwich of a non-exact reference front ------------------------------------------------

# Lower-bound rows are search sums; the evaluator's sums of the same steps may differ in the last
# bits, so the rows are lowered by this much of themselves before any volume is taken.
LOWER_SLACK = 1e-9


def hypervolume_grid_bound(lower_set, weighted_optima, exact_box: Box, cells: int = 1024) -> float:
    """An upper bound on the HV of the true front (normalised space, reference point 1.1) from a
    lower-bound set L (every Pareto-optimal point is no less than a row of L) **and** weighted-sum
    optima (rows ``[w, c]`` as in :func:`hypervolume_upper_bound`) at once: the volume of
    D(L) ∩ U, where D(L) is the region the rows of L dominate and U the weighted-sum polytope.

    Both bounds hold for the region the front dominates, so it lies in their intersection. The
    intersection is measured over a grid of ``cells`` x ``cells`` columns in the first two
    normalised coordinates: over a column the region is {y3 >= max(zL, zU)} with zL the least y3
    of the rows of L below the column's far corner and zU the least y3 the half-spaces allow
    there; both are no greater at the far corner than anywhere in the column (they fall with y1
    and y2), so the column's height taken there is no less than anywhere in it, and the sum is an
    upper bound (the grid's excess is about the region's surface over ``cells``)."""
    d = len(exact_box.ideal)
    if d != 3:
        raise ValueError("the grid bound is three-objective")
    step = REFERENCE_POINT / cells
    far = step * np.arange(1, cells + 1)  # each column's far corner, per axis
    zl = np.full((cells, cells), np.inf)
    if lower_set is not None:
        L = exact_box.normalise(np.asarray(lower_set, dtype=float) * (1 - LOWER_SLACK))
        L = L[np.all(L < REFERENCE_POINT, axis=1)]
        if len(L):
            i = np.clip(np.ceil(L[:, 0] / step).astype(np.int64) - 1, 0, cells - 1)
            j = np.clip(np.ceil(L[:, 1] / step).astype(np.int64) - 1, 0, cells - 1)
            np.minimum.at(zl, (i, j), np.maximum(L[:, 2], 0.0))
            zl = np.minimum.accumulate(np.minimum.accumulate(zl, axis=0), axis=1)
    else:
        zl[:] = 0.0
    zu = np.zeros((cells, cells))
    empty = np.zeros((cells, cells), dtype=bool)
    if weighted_optima is not None and len(weighted_optima):
        rows = np.asarray(weighted_optima, dtype=float).reshape(-1, d + 1)
        a = rows[:, :-1] * exact_box.scale  # (w * scale).y >= c - w.ideal
        b = rows[:, -1] - rows[:, :-1] @ exact_box.ideal
        for (a1, a2, a3), bk in zip(a, b):
            rest = bk - a1 * far[:, None] - a2 * far[None, :]  # what y3 must make up at the far corner
            if a3 > 0:
                np.maximum(zu, rest / a3, out=zu)
            else:
                empty |= rest > 0
    z = np.maximum(np.maximum(zl, zu), 0.0)
    height = np.where(empty, 0.0, np.clip(REFERENCE_POINT - z, 0.0, None))
    return float(height.sum() * step * step)


def hypervolume_bounds(
    reference_F,
    exact_box: Box,
    eps: float | None = None,
    lower_set=None,
    weighted_optima=None,
    feasible=(),
    cells: int = 1024,
) -> tuple[float, float]:
    """(lower, upper) with lower <= HV(true front) <= upper in ``exact_box``, for a front A of
    feasible points (``reference_F``) that is not known to be exact:

    - lower: HV(A ∪ every set in ``feasible``) — every point is a feasible path's, so the true
      front dominates all of it;
    - upper: the least of the bounds given — HV(A / (1 + eps)) when A is (1 + eps)-approximate;
      HV(L) for a lower-bound set L (``lower_set``, rows no greater than some... every
      Pareto-optimal point is no less than one of its rows: the apex search's); vol(U) for
      weighted-sum optima (:func:`hypervolume_upper_bound`); and, with L or eps and optima both
      given, the volume of their intersection (:func:`hypervolume_grid_bound`).

    upper is inf when nothing bounds the front."""
    A = as_points(reference_F, 3)
    lower = hypervolume(np.vstack([A] + [as_points(F, 3) for F in feasible]), exact_box)
    uppers = []
    L = None
    if lower_set is not None and len(lower_set):
        L = as_points(lower_set, 3) * (1 - LOWER_SLACK)
        uppers.append(hypervolume(L, exact_box))
    if eps is not None:
        shrunk = A / (1.0 + eps)
        uppers.append(hypervolume(shrunk, exact_box))
        if L is None:
            L = shrunk
    has_optima = weighted_optima is not None and len(weighted_optima)
    if has_optima:
        uppers.append(hypervolume_upper_bound(weighted_optima, exact_box))
        if L is not None:
            uppers.append(hypervolume_grid_bound(L, weighted_optima, exact_box, cells))
    return lower, min(uppers, default=float("inf"))
