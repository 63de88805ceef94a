"""The state graph of SPEC §4, built with numpy (no loop per edge).

Plain states are the (cell, level) pairs a path may occupy: the start cell at the start level
only, every other used cell at each level between its obstacle level and its ceiling. Plain edges
are the 5 moves to every allowed arrival level; their (length, energy, risk) costs are
:meth:`solvers.objectives.Objectives.step_costs`'s, bit for bit (its kernel's tables).

Label setting on the plain graph would find walks, and a walk may enter a cell twice (a detour
north and back can avoid a high-risk band in the departing cell), which SPEC §2 forbids. The
search graph therefore augments each plain state with a heading: 0 (just entered the column, or
at the start), 1 (moving north in the column), 2 (moving south). From heading 0 every move is
allowed; from 1 all but south; from 2 all but north; north leads to heading 1, south to 2, the
three eastward moves to 0. Columns only advance towards the goal and rows within a column are
monotone, so every path of the augmented graph is elementary, and every elementary path is a
path of it: label setting on it is exact for SPEC §2's paths. Augmented node = 3 * state + heading.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from flyover.core.errors import InputError
from flyover.instances.model import MOVES, Instance
from flyover.solvers.objective_kernels import climb_table, risk_row
from flyover.solvers.objectives import Objectives

NORTH, SOUTH = 0, 1  # move numbers in instances.model.MOVES
HEADINGS = 3


@dataclass(frozen=True, eq=False)
class PlainStates:
    """The plain states and the heading-augmented nodes (3 x state + heading) over them: what this
    module's :class:`StateGraph` and the flyover operators' graph (solvers.emo.search_graph) share,
    built by :func:`states_and_moves`."""

    instance: Instance
    state_cell: np.ndarray  # (states,) int32
    state_level: np.ndarray  # (states,) int16
    cell_offset: np.ndarray  # (cells + 1,) first state of each cell (unused cells have none)
    start_state: int
    goal_states: np.ndarray  # states of the goal cell

    @property
    def n_states(self) -> int:
        return len(self.state_cell)

    @property
    def n_nodes(self) -> int:
        return HEADINGS * self.n_states

    @property
    def start_node(self) -> int:
        return HEADINGS * self.start_state

    @property
    def goal_nodes(self) -> np.ndarray:
        return (HEADINGS * self.goal_states[:, None] + np.arange(HEADINGS)).ravel()

    def node_cells_levels(self, nodes) -> tuple[np.ndarray, np.ndarray]:
        states = np.asarray(nodes, dtype=np.int64) // HEADINGS
        return self.state_cell[states].astype(np.int64), self.state_level[states].astype(np.int64)


@dataclass(frozen=True, eq=False)
class StateGraph(PlainStates):
    """Plain states and edges (with costs) and the heading-augmented search graph."""

    # plain graph, CSR by source state
    indptr: np.ndarray  # (states + 1,) int64
    target: np.ndarray  # (edges,) int32
    move: np.ndarray  # (edges,) int8
    costs: np.ndarray  # (edges + 1, 3) float64; the last row is zero (unused sentinel)
    # augmented graph, CSR by augmented node
    aug_indptr: np.ndarray  # (3 * states + 1,) int64
    aug_target: np.ndarray  # (aug edges,) int32
    aug_edge: np.ndarray  # (aug edges,) int32: the plain edge each augmented edge copies

    @property
    def n_edges(self) -> int:
        return len(self.target)

    @property
    def n_aug_edges(self) -> int:
        return len(self.aug_target)

    def aug_costs(self, weights=None) -> np.ndarray:
        """Costs of the augmented edges: (aug edges, 3), or (aug edges,) for a weight vector."""
        if weights is None:
            return self.costs[self.aug_edge]
        return (self.costs @ np.asarray(weights, dtype=np.float64))[self.aug_edge]

    @classmethod
    def build(cls, instance: Instance, objectives: Objectives | None = None) -> StateGraph:
        return build(instance, objectives or Objectives(instance))


# -- build ------------------------------------------------------------------------------------


def plain_states(instance: Instance):
    """Levels per cell (0 for unused cells; the start cell holds only the start level)."""
    low = instance.obstacle.astype(np.int64)
    count = instance.ceiling.astype(np.int64) - low + 1
    count[instance.unused] = 0
    low[instance.start_cell] = instance.start_level
    count[instance.start_cell] = 1
    offset = np.zeros(instance.n_cells + 1, dtype=np.int64)
    np.cumsum(count, out=offset[1:])
    cell_of_state = np.repeat(np.arange(instance.n_cells, dtype=np.int32), count)
    level = (np.arange(offset[-1]) - offset[cell_of_state] + low[cell_of_state]).astype(np.int16)
    return low, count, offset, cell_of_state, level


def cell_moves(instance: Instance, count: np.ndarray):
    """(source cell, move, target cell) for every allowed move between cells, sorted by source."""
    rows, cols = instance.shape
    cells = np.arange(instance.n_cells)
    row, col = cells % rows, cells // rows
    out = []
    for move, (d_row, d_col) in enumerate(MOVES):
        r, c = row + d_row, col + d_col * instance.east
        ok = (r >= 0) & (r < rows) & (c >= 0) & (c < cols)
        src, dst = cells[ok], (r + rows * c)[ok]
        keep = (count[src] > 0) & (count[dst] > 0) & (dst != instance.start_cell) & (src != instance.goal_cell)
        out.append(np.stack([src[keep], np.full(keep.sum(), move), dst[keep]], axis=1))
    pairs = np.concatenate(out)
    return pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]


def states_and_moves(instance: Instance) -> tuple[dict, np.ndarray, np.ndarray]:
    """The fields of :class:`PlainStates` for ``instance``, the number of states of each cell and
    the moves between cells (:func:`cell_moves`): where both state graphs start."""
    _, count, offset, state_cell, state_level = plain_states(instance)
    states = dict(
        instance=instance,
        state_cell=state_cell,
        state_level=state_level,
        cell_offset=offset,
        start_state=int(offset[instance.start_cell]),
        goal_states=np.arange(offset[instance.goal_cell], offset[instance.goal_cell + 1]),
    )
    return states, count, cell_moves(instance, count)


def _segments(lengths: np.ndarray):
    """For segments of the given lengths laid end to end: (segment of each item, rank in it)."""
    owner = np.repeat(np.arange(len(lengths)), lengths)
    starts = np.zeros(len(lengths), dtype=np.int64)
    np.cumsum(lengths[:-1], out=starts[1:])
    return owner, np.arange(owner.size, dtype=np.int64) - starts[owner]


# Bytes per plain edge of the built graph: its target, move and three costs, and the heading-
# augmented CSR's up to three entries of (target, edge) each.
BYTES_PER_EDGE = 90


def check_memory(instance: Instance, count: np.ndarray, pairs: np.ndarray) -> None:
    """Refuse, before any of it is allocated, a state graph that the memory available cannot hold
    (a 1000x1000 grid took 6 GB within seconds before failing)."""
    edges = int(np.sum(count[pairs[:, 0]] * count[pairs[:, 2]]))
    needed, available = edges * BYTES_PER_EDGE, available_memory()
    if available is not None and needed > available:
        raise InputError(
            f"{instance.name}: its state graph needs about {needed / 2**30:.1f} GB ({edges:,} edges), "
            f"more than the {available / 2**30:.1f} GB of memory available"
        )


def available_memory() -> int | None:
    """Bytes of memory available to a new allocation (Linux's MemAvailable), None where unknown."""
    try:
        with open("/proc/meminfo") as info:
            for line in info:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        return None
    return None


def build(instance: Instance, objectives: Objectives) -> StateGraph:
    states, count, pairs = states_and_moves(instance)
    check_memory(instance, count, pairs)
    offset, state_cell, state_level = states["cell_offset"], states["state_cell"], states["state_level"]
    n_cells = instance.n_cells
    # per source cell, the list of (target state, move) over its moves: every state of the cell
    # shares it; edges of state (c, a) are that list, so the plain CSR is ordered (c, a, list).
    entry_pair, entry_rank = _segments(count[pairs[:, 2]])
    entry_state = offset[pairs[entry_pair, 2]] + entry_rank
    entry_move = pairs[entry_pair, 1]
    entry_cell = pairs[entry_pair, 0]
    list_len = np.bincount(entry_cell, minlength=n_cells).astype(np.int64)
    list_start = np.zeros(n_cells + 1, dtype=np.int64)
    np.cumsum(list_len, out=list_start[1:])

    # the cells' lists, as both kernels take them
    lists = (count, offset, list_len, list_start, entry_state.astype(np.int64), entry_move.astype(np.int64))

    # plain edges: cell c contributes count[c] * list_len[c] edges, ordered (c, a, list entry)
    indptr, target, move, costs = _plain_kernel(*lists, state_cell, state_level, *objectives._kernel_tables)
    block = count * list_len
    plain_block_start = np.zeros(n_cells, dtype=np.int64)
    np.cumsum(block[:-1], out=plain_block_start[1:])

    # heading-augmented CSR: node (s, h) has the entries of its cell's list allowed from h
    aug_indptr, aug_target, aug_edge = _augment_kernel(*lists, plain_block_start, len(state_cell))
    return StateGraph(
        **states,
        indptr=indptr,
        target=target,
        move=move,
        costs=costs,
        aug_indptr=aug_indptr,
        aug_target=aug_target,
        aug_edge=aug_edge,
    )


@njit(cache=True, nogil=True)
def _plain_kernel(
    count,
    offset,
    list_len,
    list_start,
    entry_state,
    entry_move,
    state_cell,
    state_level,
    rows,
    cell_sq,
    speed,
    mg,
    altitude,
    power,
    table,
):
    """The plain CSR in one pass: state a of cell c has the entries of c's list, in order
    (target state, move), each costed into row e of ``costs`` (edges + 1 rows, the last zero) by
    the evaluator's step function's own tables (objective_kernels: length and energy by the move's
    kind and the two levels, risk by the source cell and the two levels)."""
    n_states = len(state_cell)
    indptr = np.zeros(n_states + 1, dtype=np.int64)
    for c in range(len(count)):
        for a in range(count[c]):
            indptr[offset[c] + a + 1] = list_len[c]
    for i in range(n_states):
        indptr[i + 1] += indptr[i]
    n_edges = indptr[-1]
    target = np.empty(n_edges, dtype=np.int32)
    move = np.empty(n_edges, dtype=np.int8)
    costs = np.zeros((n_edges + 1, 3))
    climb = climb_table(cell_sq, speed, mg, altitude, power)
    risk = table[0]
    row = np.empty(len(altitude))
    e = 0
    for c in range(len(count)):
        for a in range(count[c]):
            s = offset[c] + a
            k_from = np.int64(state_level[s])
            risk_row(risk, c, k_from, 0, len(row) - 1, row)
            for r in range(list_start[c], list_start[c] + list_len[c]):
                t = entry_state[r]
                target[e] = t
                move[e] = entry_move[r]
                d = np.int64(state_cell[t])
                d_row, d_col = d % rows - c % rows, d // rows - c // rows
                k_to = np.int64(state_level[t])
                costs[e, 0] = climb[d_row * d_row + d_col * d_col, k_from, k_to, 0]
                costs[e, 1] = climb[d_row * d_row + d_col * d_col, k_from, k_to, 1]
                costs[e, 2] = row[k_to]
                e += 1
    return indptr, target, move, costs


@njit(cache=True)
def _augment_kernel(count, offset, list_len, list_start, entry_state, entry_move, plain_block_start, n_states):
    """Edges of node (s, h), s the a-th state of cell c: the entries of c's list in order, less
    south from h = 1 and north from h = 2; entry r is plain edge block(c) + a * len(c) + r."""
    n_cells = len(count)
    aug_indptr = np.zeros(HEADINGS * n_states + 1, dtype=np.int64)
    for c in range(n_cells):
        north = south = 0
        for r in range(list_start[c], list_start[c] + list_len[c]):
            north += entry_move[r] == NORTH
            south += entry_move[r] == SOUTH
        for a in range(count[c]):
            node = HEADINGS * (offset[c] + a)
            aug_indptr[node + 1] = list_len[c]
            aug_indptr[node + 2] = list_len[c] - south
            aug_indptr[node + 3] = list_len[c] - north
    for i in range(len(aug_indptr) - 1):
        aug_indptr[i + 1] += aug_indptr[i]
    aug_target = np.empty(aug_indptr[-1], dtype=np.int32)
    aug_edge = np.empty(aug_indptr[-1], dtype=np.int32)
    pos = 0
    for c in range(n_cells):
        for a in range(count[c]):
            for h in range(HEADINGS):
                for r in range(list_len[c]):
                    move = entry_move[list_start[c] + r]
                    if (h == 1 and move == SOUTH) or (h == 2 and move == NORTH):
                        continue
                    heading_to = 1 if move == NORTH else (2 if move == SOUTH else 0)
                    aug_target[pos] = HEADINGS * entry_state[list_start[c] + r] + heading_to
                    aug_edge[pos] = plain_block_start[c] + a * list_len[c] + r
                    pos += 1
    return aug_indptr, aug_target, aug_edge


@njit(cache=True, nogil=True)
def reversed_headings(indptr, target, move):
    """The heading-augmented graph of the reversed moves (BOBA*'s backward search): node
    3 * state + heading, heading 0 (just entered the column going west, or at a goal state),
    1 (moving north in the reversed path: the forward move was south) or 2 (moving south: it was
    north). Plain edge e = (u -> v, move m) becomes the edge (v, h) -> (u, h') for h = 0, for
    h = 1 unless m is north, for h = 2 unless m is south, with h' = 1 after a south move, 2 after
    a north move, 0 after an eastward one. As for the forward graph, rows within a column are
    monotone and columns never return, so the paths from a goal state to the start are exactly
    the reversed elementary paths; heading 0 allows every move the other headings allow.
    Returns (indptr, target, plain edge) as int64, int32, int32 arrays."""
    n_states = len(indptr) - 1
    out = np.zeros(HEADINGS * n_states + 1, dtype=np.int64)
    for u in range(n_states):
        for e in range(indptr[u], indptr[u + 1]):
            node = HEADINGS * target[e]
            out[node + 1] += 1
            if move[e] != NORTH:
                out[node + 2] += 1
            if move[e] != SOUTH:
                out[node + 3] += 1
    for i in range(len(out) - 1):
        out[i + 1] += out[i]
    fill = out[:-1].copy()
    r_target = np.empty(out[-1], dtype=np.int32)
    r_edge = np.empty(out[-1], dtype=np.int32)
    for u in range(n_states):
        for e in range(indptr[u], indptr[u + 1]):
            m = move[e]
            to = HEADINGS * u + (1 if m == SOUTH else (2 if m == NORTH else 0))
            node = HEADINGS * target[e]
            for h in range(HEADINGS):
                if (h == 1 and m == NORTH) or (h == 2 and m == SOUTH):
                    continue
                r_target[fill[node + h]] = to
                r_edge[fill[node + h]] = e
                fill[node + h] += 1
    return out, r_target, r_edge


# how far apart the states of a cell may be for a label at one to cover a label at the other
# (namoa.covered_elsewhere); the test runs at every pop, two nodes per offset
LEVEL_OFFSET_DEPTH = 3


@njit(cache=True)
def level_offsets(indptr, state_cell, costs, depth=LEVEL_OFFSET_DEPTH):
    """For each plain state s and d = 1..depth, the most a step from the state d levels up
    (row 2(d - 1)) or down (row 2(d - 1) + 1) in the same cell costs more than the same step from
    s, per cost column (inf where there is no such state). Every state of a cell has the cell's
    list of (target state, move) in the same order (:func:`build`), so step i of one state and
    step i of another lead to the same state. Then a label with cost g at the other state covers
    one with cost g' >= g + offset at s: each path continuing the latter, continued the same way
    from the former, costs no more. The offsets are raised by 1e-9 (plus 1e-12 of themselves) so
    that rounding in g' - offset never drops a label the exact comparison would keep."""
    n = len(indptr) - 1
    offsets = np.full((n, 2 * depth, costs.shape[1]), np.inf)
    for s in range(n):
        steps = indptr[s + 1] - indptr[s]
        if steps == 0:  # (the goal's states: nothing continues them)
            continue
        for d in range(1, depth + 1):
            for side in range(2):
                r = s + d if side == 0 else s - d
                if r < 0 or r >= n or state_cell[r] != state_cell[s]:
                    continue
                for x in range(costs.shape[1]):
                    most = -np.inf
                    for i in range(steps):
                        most = max(most, costs[indptr[r] + i, x] - costs[indptr[s] + i, x])
                    offsets[s, 2 * (d - 1) + side, x] = most + 1e-9 + 1e-12 * abs(most)
    return offsets
