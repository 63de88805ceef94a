"""The instance model: a city on a 3-D grid (SPEC §1).

Internally every index is 0-based: cell ``c = row + n_rows * col`` (column-major, as in the
dataset's ``matrix_occp``), level ``k`` in ``0..L-1`` sits at altitude ``level_m * (k + 1)``.
Conversion to the dataset's 1-based numbers happens only at the file and JSON boundaries.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from flyover.core.errors import InputError

# Moves as (d_row, d_col) with d_col in units of the direction towards the goal's column:
# north, south, east, north-east, south-east (SPEC §1).
MOVES = np.array([(-1, 0), (1, 0), (0, 1), (-1, 1), (1, 1)], dtype=np.int64)


def _frozen(array, dtype) -> np.ndarray:
    out = np.array(array, dtype=dtype, copy=True)
    out.flags.writeable = False
    return out


# Levels are stored as int16: more levels than this cannot be held (nor would fit in memory as risk).
MAX_LEVELS = np.iinfo(np.int16).max


def _levels(values, name: str, n_levels: int) -> np.ndarray:
    """0-based levels as int16, refused before the cast when a value would not survive it: a
    value read as 65537 must not become level 1."""
    values = np.asarray(values)
    whole = values.dtype.kind == "f" and np.all(np.isfinite(values)) and np.all(values == np.round(values))
    if values.dtype.kind not in "iu" and not whole:
        raise InputError(f"{name} levels must be whole numbers")
    if n_levels > MAX_LEVELS:
        raise InputError(f"{n_levels} levels: at most {MAX_LEVELS} are supported")
    outside = np.flatnonzero((values < 0) | (values >= n_levels)) if n_levels >= 1 else np.zeros(0, dtype=np.intp)
    if len(outside):
        level = int(values.flat[outside[0]]) + 1
        raise InputError(
            f"{name} level {level} is outside 1..{n_levels} (obstacle and ceiling levels must lie in 1..{n_levels})"
        )
    return _frozen(values, np.int16)


@dataclass(frozen=True, eq=False)
class Instance:
    """One test case. Arrays are read-only; build a new instance to change anything."""

    name: str
    shape: tuple[int, int]  # (rows, cols)
    obstacle: np.ndarray  # (cells,) lowest level a drone may enter the cell at
    ceiling: np.ndarray  # (cells,) highest level allowed over the cell
    risk: np.ndarray  # (cells, levels) in [0, 1]
    rho: np.ndarray  # (levels,) air density relative to sea level (eq. 2)
    start: tuple[int, int]  # (row, col)
    goal: tuple[int, int]
    start_level: int
    unused: np.ndarray  # (cells,) bool: columns outside the start-goal column range
    east: int = field(init=False)  # +1 or -1: the column step towards the goal

    def __post_init__(self):
        rows, cols = (int(v) for v in self.shape)
        object.__setattr__(self, "shape", (rows, cols))
        object.__setattr__(self, "start", tuple(int(v) for v in self.start))
        object.__setattr__(self, "goal", tuple(int(v) for v in self.goal))
        object.__setattr__(self, "start_level", int(self.start_level))
        for name, dtype in (("risk", np.float64), ("rho", np.float64), ("unused", bool)):
            object.__setattr__(self, name, _frozen(getattr(self, name), dtype))
        for name in ("obstacle", "ceiling"):  # checked on the values given, then stored small
            object.__setattr__(self, name, _levels(getattr(self, name), name, self.n_levels))
        object.__setattr__(self, "east", 1 if self.goal[1] >= self.start[1] else -1)
        self._validate()

    # -- geometry -------------------------------------------------------------------------

    @property
    def n_cells(self) -> int:
        return self.shape[0] * self.shape[1]

    @property
    def n_levels(self) -> int:
        return len(self.rho)

    def cell(self, row, col):
        """Cell index of 0-based (row, col); works on arrays."""
        return row + self.shape[0] * col

    def row_col(self, cell):
        """0-based (row, col) of a cell index; works on arrays."""
        return cell % self.shape[0], cell // self.shape[0]

    @property
    def start_cell(self) -> int:
        return self.cell(*self.start)

    @property
    def goal_cell(self) -> int:
        return self.cell(*self.goal)

    def neighbours(self, cell: int) -> list[tuple[int, int]]:
        """(move, next cell) for the allowed moves out of a cell (inside the grid, not unused)."""
        row, col = self.row_col(cell)
        out = []
        for move, (d_row, d_col) in enumerate(MOVES):
            r, c = row + d_row, col + d_col * self.east
            if 0 <= r < self.shape[0] and 0 <= c < self.shape[1]:
                nxt = self.cell(r, c)
                if not self.unused[nxt]:
                    out.append((move, int(nxt)))
        return out

    def allowed_levels(self, cell: int) -> range:
        return range(int(self.obstacle[cell]), int(self.ceiling[cell]) + 1)

    # -- validation -----------------------------------------------------------------------

    def _validate(self):
        rows, cols = self.shape
        n, levels = rows * cols, len(self.rho)
        if rows < 1 or cols < 1:
            raise InputError(f"grid size {self.shape} must be positive")
        if levels < 1:
            raise InputError("there must be at least one level")
        for name, length in (("obstacle", n), ("ceiling", n), ("unused", n)):
            if getattr(self, name).shape != (length,):
                raise InputError(f"{name} has {getattr(self, name).size} entries, expected {n} (one per cell)")
        if self.risk.shape != (n, levels):
            raise InputError(f"risk has shape {self.risk.shape}, expected ({n}, {levels})")
        if not np.all(np.isfinite(self.rho)) or np.any(self.rho <= 0):
            raise InputError("rho must be positive and finite")
        if np.any(np.isnan(self.risk)) or np.any((self.risk < 0) | (self.risk > 1)):
            raise InputError("risk must lie in [0, 1] (found NaN or a value outside)")
        if np.any((self.obstacle < 0) | (self.ceiling >= levels)):
            raise InputError(f"obstacle and ceiling levels must lie in 1..{levels}")
        above = np.flatnonzero(self.obstacle > self.ceiling)
        if above.size:
            r, c = self.row_col(above[0])
            raise InputError(
                f"cell ({r + 1}, {c + 1}): obstacle level {self.obstacle[above[0]] + 1} "
                f"is above its ceiling {self.ceiling[above[0]] + 1}"
            )
        for label, (r, c) in (("Start", self.start), ("Goal", self.goal)):
            if not (0 <= r < rows and 0 <= c < cols):
                raise InputError(f"{label} ({r + 1}, {c + 1}) is outside the {rows}x{cols} grid")
            if self.unused[self.cell(r, c)]:
                raise InputError(f"{label} ({r + 1}, {c + 1}) is in an unused column")
        if self.start == self.goal:
            raise InputError(f"Start equals Goal ({self.start[0] + 1}, {self.start[1] + 1})")
        if not 0 <= self.start_level < levels:
            raise InputError(f"StartAltitude {self.start_level + 1} is outside 1..{levels}")
        if not self.goal_reachable():
            raise InputError("no path can reach the goal from the start")

    def goal_reachable(self) -> bool:
        """Whether some path reaches the goal (levels can be chosen freely per cell, so this is
        reachability over passable cells by the 5 moves, searched column by column)."""
        rows = self.shape[0]
        passable = (self.obstacle <= self.ceiling) & ~self.unused
        passable = passable.reshape(self.shape, order="F")
        start_row, col = self.start
        goal_row, goal_col = self.goal
        reach = np.zeros(rows, dtype=bool)
        reach[start_row] = True
        while True:
            reach = _spread_in_column(reach, passable[:, col])
            if col == goal_col:
                return bool(reach[goal_row])
            nxt = col + self.east
            entered = reach.copy()
            entered[1:] |= reach[:-1]
            entered[:-1] |= reach[1:]
            reach = entered & passable[:, nxt]
            col = nxt
            if not reach.any():
                return False

    # -- comparison -----------------------------------------------------------------------

    def __eq__(self, other):
        if not isinstance(other, Instance):
            return NotImplemented
        scalars = ("name", "shape", "start", "goal", "start_level")
        arrays = ("obstacle", "ceiling", "risk", "rho", "unused")
        return all(getattr(self, a) == getattr(other, a) for a in scalars) and all(
            np.array_equal(getattr(self, a), getattr(other, a)) for a in arrays
        )

    __hash__ = None  # type: ignore[assignment]  # mutable arrays: not hashable


def _spread_in_column(reach: np.ndarray, passable: np.ndarray) -> np.ndarray:
    """Cells of one column reachable by north/south moves from the reached ones."""
    labels = np.cumsum(~passable)  # runs of passable cells share a label
    hit = np.unique(labels[reach & passable])
    return passable & np.isin(labels, hit)


def unused_columns(shape: tuple[int, int], start: tuple[int, int], goal: tuple[int, int]) -> np.ndarray:
    """The cells in columns outside the start-goal column range (0-based start and goal)."""
    rows, cols = shape
    lo, hi = sorted((start[1], goal[1]))
    col_of_cell = np.repeat(np.arange(cols), rows)
    return (col_of_cell < lo) | (col_of_cell > hi)
