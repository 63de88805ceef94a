"""The paper's two-row chromosome and the tables its operators read.

A chromosome is one object in pymoo's object-dtype ``X`` (one column), as in pymoo's
variable-length examples: the cell row and the level row of SPEC §2, plus the Hajela-Lin weight
used only in the weighted-sum mode.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit

from flyover.instances.model import MOVES, Instance
from flyover.solvers.paths import FlightPath


@dataclass(eq=False)
class Chromosome:
    """Cells and levels (0-based int arrays, never modified after creation) and a weight in [0, 1]."""

    cells: np.ndarray
    levels: np.ndarray
    weight: float = 0.5
    objectives: np.ndarray | None = field(default=None, repr=False)  # (length, energy, risk) once evaluated
    _key: bytes | None = field(default=None, repr=False)

    @property
    def path(self) -> FlightPath:
        return FlightPath(self.cells, self.levels)

    @property
    def key(self) -> bytes:
        """Identity for duplicate elimination: both rows and the weight."""
        if self._key is None:
            self._key = self.cells.tobytes() + b"|" + self.levels.tobytes() + np.float64(self.weight).tobytes()
        return self._key

    def with_levels(self, levels: np.ndarray, weight: float | None = None) -> Chromosome:
        return Chromosome(self.cells, levels, self.weight if weight is None else weight)


def chromosomes(X) -> list[Chromosome]:
    """The chromosomes held in pymoo's (n, 1) object array."""
    return [x[0] if isinstance(x, np.ndarray) else x for x in X]


def as_X(items) -> np.ndarray:
    X = np.empty((len(items), 1), dtype=object)
    for i, item in enumerate(items):
        X[i, 0] = item
    return X


# -- move tables ----------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class MoveTable:
    """successors[c] = the cells one allowed move away from c (-1 where the move leaves the grid or
    enters an unused column), and the per-cell level bounds the level rules need."""

    instance: Instance
    successors: np.ndarray  # (cells, 5) int64
    successor_lists: tuple  # successors without the -1s, as Python lists (fast in the walk)
    low: np.ndarray  # (cells,) obstacle level
    high: np.ndarray  # (cells,) ceiling
    marks: np.ndarray  # (cells,) bool scratch for the crossover's repeated-cell check, kept all False

    @classmethod
    def build(cls, instance: Instance) -> MoveTable:
        rows, cols = instance.shape
        row, col = instance.row_col(np.arange(instance.n_cells))
        succ = np.full((instance.n_cells, len(MOVES)), -1, dtype=np.int64)
        for m, (d_row, d_col) in enumerate(MOVES):
            r, c = row + d_row, col + d_col * instance.east
            inside = (r >= 0) & (r < rows) & (c >= 0) & (c < cols)
            nxt = np.where(inside, instance.cell(r, c), 0)
            ok = inside & ~instance.unused[nxt] & ~instance.unused
            succ[ok, m] = nxt[ok]
        lists = tuple([int(v) for v in s if v >= 0] for s in succ)
        return cls(
            instance,
            succ,
            lists,
            instance.obstacle.astype(np.int64),
            instance.ceiling.astype(np.int64),
            np.zeros(instance.n_cells, dtype=bool),
        )


# -- the level rule (SPEC §6) ---------------------------------------------------------------

OBSTACLE, KEEP, UNIFORM = 0, 1, 2


def draw_levels(
    table: MoveTable, cells: np.ndarray, levels: np.ndarray, genes: np.ndarray, rng: np.random.Generator
) -> np.ndarray:
    """New level row where each gene in ``genes`` (increasing positions >= 1) is redrawn by one of
    the three equally likely rules: (a) the entered cell's obstacle level, (b) the previous level,
    kept if the cell allows it, else the nearest allowed level, (c) uniform in [obstacle, ceiling].
    Rule (b) reads the previous gene after it has been redrawn, so genes are processed in order."""
    out = levels.copy()
    if len(genes) == 0:
        return out
    rule = rng.integers(0, 3, len(genes))
    draws = rng.random(len(genes))
    _apply_levels(out, np.asarray(genes, dtype=np.int64), cells, table.low, table.high, rule, draws)
    return out


@njit(cache=True)
def _apply_levels(out, genes, cells, low, high, rule, draws):
    """The three rules on ``out`` in gene order: (a) lo, (b) the previous level clipped to
    [lo, hi], (c) lo + floor(draw (hi - lo + 1)) (the draws are made for every gene, used by (c))."""
    for i in range(len(genes)):
        t = genes[i]
        lo, hi = low[cells[t]], high[cells[t]]
        if rule[i] == OBSTACLE:
            out[t] = lo
        elif rule[i] == KEEP:
            out[t] = min(max(out[t - 1], lo), hi)
        else:
            out[t] = lo + np.int64(np.floor(draws[i] * (hi - lo + 1)))
