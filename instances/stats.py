"""Structure statistics of a test case: what the generator must reproduce (SPEC §5).

Levels in the statistics are 1-based, as in the dataset. ``scalars(stats)`` flattens them to
named numbers for tables and comparisons; the histograms are kept for distribution tests.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from flyover.instances.model import Instance

QUANTILES = (0.1, 0.25, 0.5, 0.75, 0.9)


@dataclass(frozen=True)
class Summary:
    """Mean, standard deviation and the QUANTILES of a sample (NaN when it is empty)."""

    mean: float
    std: float
    quantiles: tuple[float, ...]

    @classmethod
    def of(cls, values) -> Summary:
        values = np.asarray(values, dtype=np.float64).ravel()
        if values.size == 0:
            return cls(math.nan, math.nan, tuple(math.nan for _ in QUANTILES))
        return cls(float(values.mean()), float(values.std()), tuple(float(q) for q in np.quantile(values, QUANTILES)))


@dataclass(frozen=True)
class Placement:
    """Start and goal, 1-based, and how they sit in the grid."""

    start: tuple[int, int]
    goal: tuple[int, int]
    row_span: float  # |goal row - start row| / rows
    col_span: float  # |goal col - start col| / cols
    distance: float  # hypot(row_span, col_span): the straight-line distance relative to n
    edge_offsets: tuple[
        int, int, int, int
    ]  # start row, start col, goal row, goal col: cells to the nearest edge (1 = on it)


@dataclass(frozen=True)
class InstanceStats:
    name: str
    rows: int
    cols: int
    levels: int
    obstacle_share: float  # cells with an obstacle (level > 1)
    obstacle_level: Summary  # top levels of the obstacle cells
    obstacle_hist: tuple[int, ...]  # obstacle cells per top level 1..L
    ceiling_obstacle_hist: tuple[int, ...]  # obstacle cells per ceiling level 1..L
    ceiling_free_hist: tuple[int, ...]  # obstacle-free cells per ceiling level 1..L
    ceiling_equals_obstacle: float  # share of all cells whose ceiling is their obstacle level
    ceiling_equals_obstacle_obstacles: float  # the same among obstacle cells
    free_ground_only: float  # share of obstacle-free cells whose ceiling is level 1
    raised_ceiling: Summary  # ceilings of the cells whose ceiling is above their obstacle
    risk: Summary
    risk_level_mean_range: tuple[float, float]  # least and largest mean risk of one level
    used_column_share: float  # columns within the start-goal column range
    placement: Placement


def _hist(values, levels: int) -> tuple[int, ...]:
    return tuple(int(v) for v in np.bincount(values, minlength=levels + 1)[1 : levels + 1])


def _placement(inst: Instance) -> Placement:
    rows, cols = inst.shape
    (sr, sc), (gr, gc) = inst.start, inst.goal
    row_span, col_span = abs(gr - sr) / rows, abs(gc - sc) / cols

    def offset(value, side):
        return int(min(value, side - 1 - value)) + 1

    return Placement(
        start=(sr + 1, sc + 1),
        goal=(gr + 1, gc + 1),
        row_span=row_span,
        col_span=col_span,
        distance=math.hypot(row_span, col_span),
        edge_offsets=(offset(sr, rows), offset(sc, cols), offset(gr, rows), offset(gc, cols)),
    )


def instance_stats(inst: Instance) -> InstanceStats:
    obstacle = inst.obstacle.astype(np.int64) + 1  # 1-based levels from here on
    ceiling = inst.ceiling.astype(np.int64) + 1
    levels = inst.n_levels
    has_obstacle = obstacle > 1
    capped = ceiling == obstacle
    free = ~has_obstacle
    level_means = inst.risk.mean(axis=0)
    return InstanceStats(
        name=inst.name,
        rows=inst.shape[0],
        cols=inst.shape[1],
        levels=levels,
        obstacle_share=float(has_obstacle.mean()),
        obstacle_level=Summary.of(obstacle[has_obstacle]),
        obstacle_hist=_hist(obstacle[has_obstacle], levels),
        ceiling_obstacle_hist=_hist(ceiling[has_obstacle], levels),
        ceiling_free_hist=_hist(ceiling[free], levels),
        ceiling_equals_obstacle=float(capped.mean()),
        ceiling_equals_obstacle_obstacles=float(capped[has_obstacle].mean()) if has_obstacle.any() else math.nan,
        free_ground_only=float((ceiling[free] == 1).mean()) if free.any() else math.nan,
        raised_ceiling=Summary.of(ceiling[~capped]),
        risk=Summary.of(inst.risk),
        risk_level_mean_range=(float(level_means.min()), float(level_means.max())),
        used_column_share=float(1.0 - inst.unused.mean()),
        placement=_placement(inst),
    )


def _flatten(prefix: str, summary: Summary) -> dict[str, float]:
    out = {f"{prefix}_mean": summary.mean, f"{prefix}_std": summary.std}
    out.update({f"{prefix}_q{round(q * 100):02d}": v for q, v in zip(QUANTILES, summary.quantiles)})
    return out


def scalars(stats: InstanceStats) -> dict[str, float]:
    """The statistics as one flat mapping of names to numbers (no histograms)."""
    p = stats.placement
    out = {"obstacle_share": stats.obstacle_share}
    out.update(_flatten("obstacle_level", stats.obstacle_level))
    out.update(
        {
            "ceiling_equals_obstacle": stats.ceiling_equals_obstacle,
            "ceiling_equals_obstacle_obstacles": stats.ceiling_equals_obstacle_obstacles,
            "free_ground_only": stats.free_ground_only,
        }
    )
    out.update(_flatten("raised_ceiling", stats.raised_ceiling))
    out.update(_flatten("risk", stats.risk))
    out.update(
        {
            "risk_level_mean_min": stats.risk_level_mean_range[0],
            "risk_level_mean_max": stats.risk_level_mean_range[1],
            "used_column_share": stats.used_column_share,
            "row_span": p.row_span,
            "col_span": p.col_span,
            "distance": p.distance,
            "edge_offset_mean": float(np.mean(p.edge_offsets)),
            "edge_offset_max": float(max(p.edge_offsets)),
        }
    )
    return out


def as_dict(stats: InstanceStats) -> dict:
    """JSON-ready form: tuples become lists, NaN (an empty sample) becomes None."""
    return _json_ready(asdict(stats))


def _json_ready(value):
    if isinstance(value, dict):
        return {k: _json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_ready(v) for v in value]
    if isinstance(value, float) and math.isnan(value):
        return None
    return value
