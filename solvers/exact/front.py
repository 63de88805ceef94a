"""Solutions and fronts: the objects the exact solvers return and the front JSON file."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypedDict

import numpy as np

from flyover.core.errors import InputError
from flyover.instances.model import Instance
from flyover.solvers.objectives import OBJECTIVES
from flyover.solvers.paths import FlightPath, path_from_json

# Paths whose objective values agree to this relative tolerance are the same point: sums of the
# same step costs in another order differ in the last bits (see docs/exact.md).
FRONT_RTOL = 1e-9


@dataclass(frozen=True, eq=False)
class Solution:
    path: FlightPath
    objectives: np.ndarray  # (3,) length, energy, risk from the evaluator


class FrontJSON(TypedDict, total=False):
    """A front file's content (:meth:`Front.to_json`; an EMO run's file adds its own fields)."""

    instance: str
    objectives: list[str]
    exact: bool
    method: str
    seconds: float | None
    eps: float
    note: str
    stats: dict[str, Any]
    lower_bound_set: list[list[float]]
    solutions: list[dict[str, Any]]  # a path's fields (paths.FlightPath.to_json) and its objectives


@dataclass(eq=False)
class Front:
    instance_name: str
    objectives: tuple[str, ...]
    exact: bool
    method: str
    seconds: float
    solutions: list[Solution]
    note: str = ""
    stats: dict = field(default_factory=dict)
    eps: float | None = None  # a (1 + eps)-approximate front: every Pareto-optimal point is
    #                           (1 + eps)-dominated by one of its points
    lower: np.ndarray | None = None  # (n, 3) (length, energy, risk): every Pareto-optimal point is
    #                                 no less than one row (the apex search's lower-bound set)

    def points(self, objs=None) -> np.ndarray:
        columns = [OBJECTIVES.index(o) for o in (objs or self.objectives)]
        if not self.solutions:
            return np.zeros((0, len(columns)))
        return np.array([s.objectives for s in self.solutions])[:, columns]

    def to_json(self, instance: Instance) -> FrontJSON:
        out: FrontJSON = {
            "instance": self.instance_name,
            "objectives": list(self.objectives),
            "exact": bool(self.exact),
            "method": self.method,
            "seconds": float(self.seconds),
        }
        if self.eps is not None:
            out["eps"] = float(self.eps)
        if self.note:
            out["note"] = self.note
        if self.stats:
            out["stats"] = self.stats
        if self.lower is not None:
            out["lower_bound_set"] = np.asarray(self.lower, dtype=float).tolist()
        out["solutions"] = [
            dict(s.path.to_json(instance), **{name: float(v) for name, v in zip(OBJECTIVES, s.objectives)})
            for s in self.solutions
        ]
        return out

    @classmethod
    def from_json(cls, obj, instance: Instance) -> Front:
        if not isinstance(obj, dict) or not isinstance(obj.get("solutions"), list):
            raise InputError('a front must be an object with a "solutions" list')
        solutions = []
        for i, item in enumerate(obj["solutions"]):
            path, problems = path_from_json(item, instance, f"solution {i}")
            if path is None:
                raise InputError(f"solution {i}: {problems[0]}")
            try:
                values = np.array([float(item[name]) for name in OBJECTIVES])
            except (KeyError, TypeError, ValueError):
                raise InputError(f"solution {i}: needs numeric length, energy and risk") from None
            solutions.append(Solution(path, values))
        objectives = tuple(obj.get("objectives", OBJECTIVES))
        return cls(
            instance_name=str(obj.get("instance", instance.name)),
            objectives=objectives,
            exact=bool(obj.get("exact", False)),
            method=str(obj.get("method", "")),
            seconds=float(obj.get("seconds") or 0.0),
            solutions=solutions,
            note=str(obj.get("note", "")),
            stats=dict(obj.get("stats", {})),
            eps=None if obj.get("eps") is None else float(obj["eps"]),
            lower=_lower_rows(obj.get("lower_bound_set")),
        )


# -- reading a front file ---------------------------------------------------------------------

# Methods whose files are never a complete front, whatever their "exact" field says.
INCOMPLETE_METHODS = ("supported", "milp", "approx")


@dataclass(frozen=True, eq=False)
class FrontFile:
    """What every reader of a front file needs: its instance, whether it is the exact
    (length, energy, risk) front, and the (n, 3) objective vectors of its solutions."""

    instance: str
    objectives: tuple[str, ...]
    exact: bool
    method: str
    points: np.ndarray
    eps: float | None = None  # set for a (1 + eps)-approximate front (then exact is false)
    lower: np.ndarray | None = None  # the lower-bound set, if the file has one (Front.lower)


def read_front(file, instance_name: str | None = None) -> FrontFile:
    """The front file ``file`` (written by ``Front.to_json`` or by a solver run). ``exact`` is
    true only for a file that says so, of all three objectives, from a method that can be
    complete; ``instance_name``, when given, must be the file's instance."""
    try:
        obj = json.loads(Path(file).read_text())
    except FileNotFoundError:
        raise InputError("no such file", str(file)) from None
    except (OSError, ValueError) as error:
        raise InputError(f"not a JSON file ({error})", str(file)) from None
    except RecursionError:
        raise InputError("not a JSON file (nested too deeply)", str(file)) from None
    if not isinstance(obj, dict) or not isinstance(obj.get("solutions"), list):
        raise InputError('not a front file (an object with a "solutions" list)', str(file))
    name = obj.get("instance")
    if not isinstance(name, str):
        raise InputError('a front file needs the name of its "instance"', str(file))
    if instance_name is not None and name != instance_name:
        raise InputError(f"is the front of {name!r}, not of {instance_name!r}", str(file))
    objectives = obj.get("objectives", list(OBJECTIVES))
    if not isinstance(objectives, list) or not objectives or not set(map(str, objectives)) <= set(OBJECTIVES):
        raise InputError(f'"objectives" must be a list from {", ".join(OBJECTIVES)}, got {objectives!r}', str(file))
    try:
        points = np.array([[float(s[o]) for o in OBJECTIVES] for s in obj["solutions"]], dtype=float)
    except (KeyError, TypeError, ValueError):
        raise InputError("every solution needs numeric length, energy and risk", str(file)) from None
    if not np.all(np.isfinite(points)):
        i, j = np.argwhere(~np.isfinite(points))[0]
        raise InputError(f"solution {i} has {OBJECTIVES[j]} {points[i, j]}: objective values must be finite", str(file))
    method = str(obj.get("method", ""))
    exact = obj.get("exact") is True and sorted(objectives) == sorted(OBJECTIVES) and method not in INCOMPLETE_METHODS
    eps = obj.get("eps")
    if eps is not None and (
        isinstance(eps, bool) or not isinstance(eps, (int, float)) or not eps > 0 or not np.isfinite(eps)
    ):
        raise InputError(f'"eps" must be a positive number, got {eps!r}', str(file))
    try:
        lower = _lower_rows(obj.get("lower_bound_set"))
    except (TypeError, ValueError):
        raise InputError('"lower_bound_set" must be a list of [length, energy, risk] rows', str(file)) from None
    return FrontFile(
        name,
        tuple(map(str, objectives)),
        exact,
        method,
        points.reshape(-1, len(OBJECTIVES)),
        None if eps is None or exact else float(eps),
        lower,
    )


def _lower_rows(rows) -> np.ndarray | None:
    """A file's ``lower_bound_set`` as (n, 3) floats (inf allowed: an objective not searched)."""
    if rows is None:
        return None
    lower = np.array(rows, dtype=float).reshape(-1, len(OBJECTIVES))
    if np.any(np.isnan(lower)):
        raise ValueError("nan in lower_bound_set")
    return lower


# -- non-dominated filtering with a tolerance --------------------------------------------------


def nondominated_tolerant(F: np.ndarray, rtol: float = FRONT_RTOL) -> np.ndarray:
    """Indices of the points to keep, in lexicographic order: a point is dropped when another is
    no worse than it (up to ``rtol`` relative) everywhere and better by more than that somewhere,
    or when an earlier point equals it up to ``rtol`` (one representative per tie)."""
    F = np.asarray(F, dtype=np.float64)
    if len(F) == 0:
        return np.zeros(0, dtype=np.int64)
    order = np.lexsort(F.T[::-1])
    F = F[order]
    slack = rtol * np.maximum(np.abs(F), 1e-300)
    keep = np.ones(len(F), dtype=bool)
    for i in range(len(F)):
        no_worse = np.all(F <= F[i] + slack[i], axis=1)
        better = np.any(F < F[i] - slack[i], axis=1)
        equal = no_worse & ~better
        equal[i:] = False  # only earlier equal points remove this one
        no_worse[i] = False
        if np.any(no_worse & better) or np.any(equal):
            keep[i] = False
    return order[keep]


def sort_and_filter(solutions: list[Solution], objectives: tuple[str, ...], rtol: float = FRONT_RTOL) -> list[Solution]:
    if not solutions:
        return []
    columns = [OBJECTIVES.index(o) for o in objectives]
    F = np.array([s.objectives for s in solutions])[:, columns]
    return [solutions[i] for i in nondominated_tolerant(F, rtol)]


def with_points(front: Front, other: Front) -> Front:
    """``front`` with the solutions of ``other`` (feasible paths of the same instance, e.g. the
    supported points) added and the union filtered: what a (1 + eps)-approximate front guarantees
    still holds (points were only added), and its HV, the lower end of the HV sandwich, can only
    grow. An exact front is returned as it is (nothing can add to it)."""
    if front.exact or not other.solutions:
        return front
    solutions = sort_and_filter(front.solutions + other.solutions, front.objectives)
    added = sum(1 for s in solutions if any(s is o for o in other.solutions))
    note = f"{front.note}; with {added} points of a {other.method} front added" if added else front.note
    stats = dict(front.stats, added_points=added, added_from=other.method)
    return Front(
        front.instance_name,
        front.objectives,
        False,
        front.method,
        front.seconds,
        solutions,
        note,
        stats,
        eps=front.eps,
        lower=front.lower,
    )
