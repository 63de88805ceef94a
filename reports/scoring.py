"""Indicators of stored runs in SPEC §7's two boxes (HV and IGD+ come from solvers.indicators,
i.e. moocore).

- Study box (Table I, convergence, front figures): per instance, the ideal point and the worst value
  of each objective over every final solution of every run compared and the reference front;
  scored in the paper's two-objective space (combined length/energy, risk).
- Exact box (Table II): the ideal and the reference front's nadir when that front is exact (else
  the payoff-table nadir), in the three-objective space; HV as a percentage of the reference
  front's HV, and IGD+ to the reference front.
"""

from __future__ import annotations

import numpy as np

from flyover.solvers.indicators import (
    Box,
    as_points,
    box_for,
    combined_hv,
    combined_space,
    hypervolume,
    hypervolume_bounds,
    igd_plus,
    nondominated,
)

# ---- study box ----------------------------------------------------------------------------------


def study_box(ideal, fronts) -> Box:
    """``fronts``: every final front compared on the instance, and the reference front."""
    stacked = np.vstack([as_points(F, 3) for F in fronts] + [np.asarray(ideal, float).reshape(1, 3)])
    return Box(np.asarray(ideal, float), stacked.max(axis=0))


def study_space(F, box: Box) -> np.ndarray:
    """Points in the study box's two-objective space (combined, risk)."""
    return combined_space(box.normalise(as_points(F, 3)))


def study_hv(F, box: Box) -> float:
    """Table I's HV of F in the study box."""
    return combined_hv(F, box)


def front_2d(F, box: Box) -> np.ndarray:
    """The non-dominated part of F in the study box's two-objective space."""
    points = study_space(F, box)
    return points[nondominated(points)] if len(points) else points


def convergence(checkpoints, box: Box, grid) -> np.ndarray:
    """Study-box HV on ``grid`` (evaluations): the HV of the last checkpoint reached (0 before
    the first); ``checkpoints``: a run's :class:`~flyover.solvers.emo.checkpoint.Checkpoint` s."""
    reached = [(c.evaluations, study_hv(c.points, box)) for c in checkpoints]
    reached.sort()
    evaluations = np.array([e for e, _ in reached])
    values = np.array([h for _, h in reached])
    position = np.searchsorted(evaluations, grid, side="right") - 1
    return np.where(position >= 0, values[np.maximum(position, 0)], 0.0)


# ---- exact box ----------------------------------------------------------------------------------


def exact_box(ideal, payoff_nadir, reference_F, exact: bool) -> Box:
    """Table II's box: :func:`flyover.solvers.indicators.box_for`'s rule (the ideal; the nadir of an
    exact front, else the payoff nadir) from the values the stages stored."""
    payoff = Box(np.asarray(ideal, float), np.asarray(payoff_nadir, float))
    points = as_points(reference_F, 3)
    return box_for(None, points if exact and len(points) else None, payoff=payoff)


def hv_percent(F, reference_F, box: Box) -> float:
    """HV of F as a percentage of the reference front's HV (exact box, three objectives)."""
    reference_hv = hypervolume(as_points(reference_F, 3), box)
    F = as_points(F, 3)
    return 100.0 * (hypervolume(F, box) if len(F) else 0.0) / reference_hv if reference_hv > 0 else np.nan


def hv_true_factor(reference_F, eps: float | None, box: Box, weighted_optima=None, lower_set=None) -> float:
    """rho such that an HV % p of a non-exact reference front A has the true HV % (of the exact
    front) within [rho * p, p]: rho = HV(A) / upper, with HV(A) <= HV(exact front) <= upper (every
    point of A feasible), from :func:`flyover.solvers.indicators.hypervolume_bounds`, whose upper
    is the least of the bounds given:

    - eps: A is (1 + eps)-approximate (every Pareto-optimal point (1 + eps)-dominated by a point
      of A), so the exact front dominates no more than A / (1 + eps): HV(A / (1 + eps));
    - lower_set: the apex search's lower-bound set L (every Pareto-optimal point no less than a
      row): HV(L);
    - weighted_optima: weighted-sum optima, rows [w_length, w_energy, w_risk, c]
      (:func:`flyover.solvers.indicators.hypervolume_upper_bound`): vol(U), and with L (or
      A / (1 + eps)) the volume of the intersection of the two regions.

    (Other feasible points raise rho only as part of A: a reference that is their union with the
    front, :func:`flyover.solvers.exact.front.with_points`.) nan when nothing bounds the front."""
    lower, upper = hypervolume_bounds(reference_F, box, eps, lower_set, weighted_optima)
    return lower / upper if 0 < upper < np.inf else np.nan


def igd_plus_to(F, reference_F, box: Box) -> float:
    F = as_points(F, 3)
    return igd_plus(F, as_points(reference_F, 3), box) if len(F) else np.inf
