"""The three objectives of SPEC §3 and the feasibility rules of SPEC §2.

This is the only place where the objective formulas live: the batch evaluator, the state graph's
edge costs and every solver go through :meth:`Objectives.step_costs`.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from flyover.instances.constants import DEFAULT, Constants
from flyover.instances.model import MOVES, Instance
from flyover.instances.paths import FlightPath, flatten

OBJECTIVES = ("length", "energy", "risk")


class Objectives:
    """Step costs and whole-path objectives of one instance under one set of constants."""

    def __init__(self, instance: Instance, constants: Constants = DEFAULT):
        self.instance, self.constants = instance, constants
        self.altitude = constants.altitudes(instance.n_levels)
        rho = instance.rho
        # hover power at the mean density of every pair of levels (SPEC §3, rho bar)
        self.power = constants.hover_power((rho[:, None] + rho[None, :]) / 2.0)

    # -- risk: range maximum over levels, by a sparse table per cell -------------------------

    @cached_property
    def _risk_table(self) -> np.ndarray:
        """table[j, c, k] = max risk[c, k : k + 2**j] (clipped at the top level)."""
        risk = self.instance.risk
        levels = risk.shape[1]
        depth = max(1, int(np.floor(np.log2(levels))) + 1)
        table = np.empty((depth,) + risk.shape)
        table[0] = risk
        for j in range(1, depth):
            half = 1 << (j - 1)
            table[j] = table[j - 1]
            np.maximum(table[j - 1][:, :-half], table[j - 1][:, half:], out=table[j][:, :-half])
        return table

    def risk_span(self, cells, k_from, k_to) -> np.ndarray:
        """max risk[cell, phi] for phi between the two levels, both included (eq. 26)."""
        table = self._risk_table
        lo, hi = np.minimum(k_from, k_to), np.maximum(k_from, k_to)
        j = np.floor(np.log2(hi - lo + 1)).astype(np.int64)
        flat = table.reshape(-1)
        n_cells, levels = table.shape[1], table.shape[2]
        base = (j * n_cells + cells) * levels
        return np.maximum(flat[base + lo], flat[base + hi - (1 << j) + 1])

    # -- step costs and path objectives -----------------------------------------------------

    def step_costs(self, c_from, c_to, k_from, k_to) -> np.ndarray:
        """(steps, 3) array of (length, energy, risk) for steps (c_from, k_from) -> (c_to, k_to)."""
        from flyover.solvers.objective_kernels import int64, step_kernel

        out = np.empty((len(c_from), 3))
        step_kernel(*self._kernel_tables, *map(int64, (c_from, c_to, k_from, k_to)), out)
        return out

    @cached_property
    def _kernel_tables(self) -> tuple:
        """What the numba kernels (:mod:`flyover.solvers.objective_kernels`) read: grid rows, the
        constants, altitudes, powers, risk table."""
        const = self.constants
        return (
            int(self.instance.shape[0]),
            float(const.cell_m**2),
            float(const.speed_mps),
            float(const.mass_kg * const.g),
            np.ascontiguousarray(self.altitude, dtype=np.float64),
            np.ascontiguousarray(self.power, dtype=np.float64),
            np.ascontiguousarray(self._risk_table, dtype=np.float64),
        )

    def evaluate_flat(self, cells, levels, offsets) -> np.ndarray:
        """Objectives of paths stored flat (see :func:`flyover.instances.paths.flatten`): (paths, 3).
        Each path's steps are costed and summed in order, in one pass (no per-step temporaries)."""
        from flyover.solvers.objective_kernels import int64, paths_kernel

        offsets = int64(offsets)
        out = np.zeros((max(len(offsets) - 1, 0), 3))
        paths_kernel(*self._kernel_tables, int64(cells), int64(levels), offsets, out)
        return out

    def evaluate(self, paths) -> np.ndarray:
        """Objectives (length, energy, risk) of each path: (paths, 3)."""
        if isinstance(paths, FlightPath):
            return self.evaluate([paths])[0]
        return self.evaluate_flat(*flatten(paths))


# -- feasibility ----------------------------------------------------------------------------


def violations(instance: Instance, path: FlightPath) -> list[str]:
    """Every way the path breaks SPEC §2, as readable sentences with 1-based numbers."""
    out: list[str] = []
    cells, levels = path.cells, path.levels
    rc = lambda c: "({}, {})".format(*(int(v) + 1 for v in instance.row_col(c)))  # noqa: E731
    if len(cells) != len(levels):
        return [f"{len(cells)} cells but {len(levels)} levels"]
    if len(cells) < 2:
        return [f"a path needs at least two cells, got {len(cells)}"]
    if np.any((cells < 0) | (cells >= instance.n_cells)):
        return ["a cell index lies outside the grid"]
    if cells[0] != instance.start_cell:
        out.append(f"starts at {rc(cells[0])}, not at Start {rc(instance.start_cell)}")
    if cells[-1] != instance.goal_cell:
        out.append(f"ends at {rc(cells[-1])}, not at Goal {rc(instance.goal_cell)}")
    if levels[0] != instance.start_level:
        out.append(f"starts at level {levels[0] + 1}, not at StartAltitude {instance.start_level + 1}")
    out += _move_violations(instance, cells, rc)
    seen: dict[int, int] = {}
    for t, c in enumerate(cells.tolist()):
        if c in seen:
            out.append(f"cell {t} {rc(c)} repeats cell {seen[c]}")
        seen.setdefault(c, t)
    for t in np.flatnonzero(instance.unused[cells]).tolist():
        out.append(f"cell {t} {rc(cells[t])} is in an unused column")
    top = instance.n_levels
    for t in range(1, len(cells)):
        c, k = cells[t], levels[t]
        if not 0 <= k < top:
            out.append(f"cell {t} {rc(c)}: level {k + 1} is outside 1..{top}")
        elif k < instance.obstacle[c]:
            out.append(f"cell {t} {rc(c)}: level {k + 1} is below the obstacle level {instance.obstacle[c] + 1}")
        elif k > instance.ceiling[c]:
            out.append(f"cell {t} {rc(c)}: level {k + 1} is above the ceiling {instance.ceiling[c] + 1}")
    return out


def _move_violations(instance: Instance, cells: np.ndarray, rc) -> list[str]:
    rows_, cols_ = instance.row_col(cells)
    d_row, d_col = np.diff(rows_), np.diff(cols_) * instance.east
    allowed = np.zeros(len(d_row), dtype=bool)
    for move in MOVES:
        allowed |= (d_row == move[0]) & (d_col == move[1])
    return [
        f"step {t}: {rc(cells[t])} -> {rc(cells[t + 1])} is not one of the 5 moves" for t in np.flatnonzero(~allowed)
    ]
