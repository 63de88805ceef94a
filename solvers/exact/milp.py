"""The paper's mixed-integer model (eqs. 3-26, linearised, with SPEC §3's corrections) in HiGHS.

For tiny instances only: it shows that the model and the state graph agree (a weighted-sum or
ε-constraint optimum equals the graph's), and documents how fast the model grows.

Variables, as in the paper: X[a, k] (arc a = (i, j) entered at level k), U[g,i,j][k', k] =
X[(g,i), k'] · X[(i,j), k] (eqs. 12-13), Δ, Δ+, Δ-, ℘+, ℘- per arc, and the binaries y, y'
(eqs. 14-23, with eq. 23 read ℘- <= M y'). Constraints: eqs. 3-9, 11-13, 15-23. The objectives
are eqs. 24-26 with the step costs of :meth:`Objectives.step_costs` as coefficients of X (first
step, from the start level h^A: SPEC's fix of eq. 25) and of U (every later step). Eq. 25's
climbing term W·g·Δ+ is part of that step cost: eqs. 14-23 force Δ+ = max(Δ, 0) on every arc,
so the two are equal on every feasible point, and the objective stays one formula.

Elementarity (SPEC §2) needs more than eq. 5's flow balance: every cell is entered at most once
(the start never). Then the used arcs form the start-goal path plus possibly disjoint cycles. No
move takes the column away from the goal's column, so a cycle stays inside one column and uses only
north and south moves; in a column (a chain of cells) entering each cell at most once leaves
only 2-cycles i -> j -> i, which one row per vertical pair forbids (X_ij + X_ji <= 1). So no
subtour elimination beyond that is needed: the move set makes longer subtours impossible.
"""

from __future__ import annotations

import ctypes
import os
import sys
import time
from contextlib import contextmanager
from dataclasses import dataclass

import highspy
import numpy as np
import scipy.sparse as sp

from flyover.core.errors import InputError
from flyover.instances.model import Instance
from flyover.solvers.exact.front import Solution
from flyover.solvers.objectives import OBJECTIVES, Objectives, violations
from flyover.solvers.paths import FlightPath

MAX_VARIABLES = 50_000  # the MILP is a cross-check for tiny instances (5x5 cells, 4 levels: ~6,500)


@dataclass(frozen=True)
class MilpSize:
    arcs: int
    pairs: int  # consecutive arc pairs (g, i, j) with i != start
    variables: int
    binaries: int
    constraints: int


@dataclass(frozen=True)
class MilpResult:
    solution: Solution | None
    status: str
    value: float  # the optimised weighted sum
    size: MilpSize
    seconds: float


# -- the arcs and their pairs --------------------------------------------------------------------


def _arcs(instance: Instance):
    src, dst = [], []
    for i in np.flatnonzero(~instance.unused).tolist():
        for _, j in instance.neighbours(int(i)):
            src.append(int(i))
            dst.append(j)
    src, dst = np.array(src, dtype=np.int64), np.array(dst, dtype=np.int64)  # type: ignore[assignment]
    # consecutive pairs: arc a1 = (g, i) followed by a2 = (i, j), i != start
    out_of: dict = {}
    for a, i in enumerate(src):
        out_of.setdefault(int(i), []).append(a)
    first, second = [], []
    for a1, i in enumerate(dst):
        if i == instance.start_cell:
            continue
        for a2 in out_of.get(int(i), []):
            first.append(a1)
            second.append(a2)
    return src, dst, np.array(first, dtype=np.int64), np.array(second, dtype=np.int64)


def model_size(instance: Instance) -> MilpSize:
    src, dst, first, _ = _arcs(instance)
    levels = instance.n_levels
    n_arc, n_pair = len(src), len(first)
    binaries = n_arc * levels + n_pair * levels * levels + 2 * n_arc
    variables = binaries + 5 * n_arc
    cells = int((~instance.unused).sum())
    vertical = (
        int(
            np.sum(
                np.abs(instance.row_col(dst)[0] - instance.row_col(src)[0])
                == 1 & (instance.row_col(dst)[1] == instance.row_col(src)[1])
            )
        )
        // 2
    )
    from_start = int(np.sum(src == instance.start_cell))
    constraints = (
        3
        + (cells - 2)
        + cells
        + vertical
        + 2 * int(np.sum(dst != instance.start_cell))
        + from_start
        + (n_arc - from_start)
        + 2 * n_pair * levels * levels
        + 9 * n_arc
    )
    return MilpSize(n_arc, n_pair, variables, binaries, constraints)


# -- building ------------------------------------------------------------------------------------


class _Rows:
    """Sparse constraint rows collected as COO triplets."""

    def __init__(self):
        self.r, self.c, self.v, self.lo, self.hi = [], [], [], [], []
        self.n = 0

    def add(self, rows, cols, vals, lo, hi, count):
        self.r.append(np.asarray(rows, dtype=np.int64) + self.n)
        self.c.append(np.asarray(cols, dtype=np.int64))
        self.v.append(np.asarray(vals, dtype=np.float64))
        self.lo.append(np.broadcast_to(np.asarray(lo, dtype=np.float64), (count,)))
        self.hi.append(np.broadcast_to(np.asarray(hi, dtype=np.float64), (count,)))
        self.n += count


def _build(instance: Instance, objectives: Objectives, weights, epsilon, tighten=True):
    src, dst, first, second = _arcs(instance)
    L = instance.n_levels
    n_arc, n_pair = len(src), len(first)
    alt = objectives.altitude
    M = float(alt[-1])
    A, N = instance.start_cell, instance.goal_cell
    # column blocks
    x0 = 0
    u0 = x0 + n_arc * L
    d0 = u0 + n_pair * L * L  # Δ, Δ+, Δ-, ℘+, ℘-, y, y' (n_arc each)
    n_col = d0 + 7 * n_arc
    X = lambda a, k: x0 + a * L + k  # noqa: E731
    Ucol = lambda p, kp, k: u0 + (p * L + kp) * L + k  # noqa: E731
    blk = lambda b, a: d0 + b * n_arc + a  # noqa: E731
    DELTA, DPLUS, DMINUS, PPLUS, PMINUS, Y, YP = range(7)
    arc_ids, lv = np.arange(n_arc), np.arange(L)
    rows = _Rows()

    def arc_sum(mask, row_of_arc, coef_of_level, count, lo, hi):
        a = np.flatnonzero(mask)
        aa, kk = np.repeat(a, L), np.tile(lv, len(a))
        rows.add(row_of_arc[aa], X(aa, kk), np.broadcast_to(coef_of_level, (len(a), L)).ravel(), lo, hi, count)

    ones = np.ones(L)
    zero_rows = np.zeros(n_arc, dtype=np.int64)
    arc_sum(src == A, zero_rows, ones, 1, 1, 1)  # eq. 3
    arc_sum(dst == N, zero_rows, ones, 1, 1, 1)  # eq. 4
    arc_sum(src == N, zero_rows, ones, 1, 0, 0)  # eq. 6
    # eq. 5: flow balance at every used cell but A and N
    cells = np.flatnonzero(~instance.unused)
    middle = cells[(cells != A) & (cells != N)]
    row_of_cell = np.full(instance.n_cells, -1)
    row_of_cell[middle] = np.arange(len(middle))
    out_mask, in_mask = row_of_cell[src] >= 0, row_of_cell[dst] >= 0
    a_out, a_in = np.flatnonzero(out_mask), np.flatnonzero(in_mask)
    r5 = np.concatenate([np.repeat(row_of_cell[src[a_out]], L), np.repeat(row_of_cell[dst[a_in]], L)])
    c5 = np.concatenate(
        [X(np.repeat(a_out, L), np.tile(lv, len(a_out))), X(np.repeat(a_in, L), np.tile(lv, len(a_in)))]
    )
    v5 = np.concatenate([np.ones(len(a_out) * L), -np.ones(len(a_in) * L)])
    rows.add(r5, c5, v5, 0, 0, len(middle))
    # each cell entered at most once, the start never
    row_of_cell[cells] = np.arange(len(cells))
    hi = np.ones(len(cells))
    hi[row_of_cell[A]] = 0
    arc_sum(np.ones(n_arc, bool), row_of_cell[dst], ones, len(cells), 0, hi)
    # no 2-cycles in a column
    key = {(int(i), int(j)): a for a, (i, j) in enumerate(zip(src, dst))}
    pairs = [(a, key[(int(j), int(i))]) for a, (i, j) in enumerate(zip(src, dst)) if (int(j), int(i)) in key and i < j]
    if pairs:
        pa = np.array(pairs)
        rr = np.repeat(np.arange(len(pa)), 2 * L)
        cc = np.concatenate([np.concatenate([X(p0, lv), X(p1, lv)]) for p0, p1 in pa])
        rows.add(rr, cc, np.ones(len(cc)), 0, 1, len(pa))
    # eqs. 7-8: the arrival level respects the obstacle and the ceiling
    enter = np.flatnonzero(dst != A)
    aa, kk = np.repeat(enter, L), np.tile(lv, len(enter))
    rr = np.repeat(np.arange(len(enter)), L)
    obstacle_alt = alt[instance.obstacle[dst[enter]]]
    rows.add(rr, X(aa, kk), alt[kk] - M, obstacle_alt - M, np.inf, len(enter))
    rows.add(rr, X(aa, kk), alt[kk], -np.inf, alt[instance.ceiling[dst[enter]]], len(enter))
    # eq. 9: Δ of the arcs out of A
    out_a = np.flatnonzero(src == A)
    rr = np.arange(len(out_a))
    rows.add(
        np.concatenate([rr, np.repeat(rr, L)]),
        np.concatenate([blk(DELTA, out_a), X(np.repeat(out_a, L), np.tile(lv, len(out_a)))]),
        np.concatenate([np.ones(len(out_a)), -np.tile(alt - alt[instance.start_level], len(out_a))]),
        0,
        0,
        len(out_a),
    )
    # eq. 11: Δ of the other arcs from U
    other = np.flatnonzero(src != A)
    row_of_arc = np.full(n_arc, -1)
    row_of_arc[other] = np.arange(len(other))
    pp, kp, k = np.repeat(np.arange(n_pair), L * L), np.tile(np.repeat(lv, L), n_pair), np.tile(lv, n_pair * L)
    rows.add(
        np.concatenate([row_of_arc[other], row_of_arc[second[pp]]]),
        np.concatenate([blk(DELTA, other), Ucol(pp, kp, k)]),
        np.concatenate([np.ones(len(other)), -(alt[k] - alt[kp])]),
        0,
        0,
        len(other),
    )
    # eqs. 12-13: U = X * X
    n_u = n_pair * L * L
    ru = np.arange(n_u)
    cu = np.concatenate([Ucol(pp, kp, k), X(second[pp], k), X(first[pp], kp)])
    rows.add(np.tile(ru, 3), cu, np.concatenate([np.ones(n_u), -np.ones(2 * n_u)]), -1, np.inf, n_u)
    rows.add(np.tile(ru, 3), cu, np.concatenate([2 * np.ones(n_u), -np.ones(2 * n_u)]), -np.inf, 0, n_u)
    # valid equality (not in the paper; it makes the LP relaxation far tighter): the product
    # variables of a used arc (i, j) at level k sum to X[(i,j), k], as i is entered exactly once
    if tighten:
        pair_row = np.full(n_arc, -1)
        pair_row[other] = np.arange(len(other))
        ra2 = pair_row[second[pp]] * L + k
        rr = np.concatenate([ra2, np.repeat(pair_row[other], L) * L + np.tile(lv, len(other))])
        rows.add(
            rr,
            np.concatenate([Ucol(pp, kp, k), X(np.repeat(other, L), np.tile(lv, len(other)))]),
            np.concatenate([np.ones(n_u), -np.ones(len(other) * L)]),
            0,
            0,
            len(other) * L,
        )
    # eqs. 15-23 per arc
    ra = np.arange(n_arc)

    def per_arc(terms, lo, hi):
        rows.add(
            np.tile(ra, len(terms)),
            np.concatenate([blk(b, arc_ids) for b, _ in terms]),
            np.concatenate([np.full(n_arc, float(c)) for _, c in terms]),
            lo,
            hi,
            n_arc,
        )

    per_arc([(DPLUS, 1), (DMINUS, -1), (DELTA, -1)], 0, 0)  # eq. 15
    per_arc([(Y, 1), (YP, 1)], 1, 1)  # eq. 16
    per_arc([(PPLUS, 1), (PMINUS, -1), (DELTA, -1)], 0, 0)  # eq. 17
    per_arc([(PPLUS, 1), (DPLUS, -1), (Y, -M)], -M, np.inf)  # eq. 18
    per_arc([(PPLUS, 1), (DPLUS, -1), (Y, M)], -np.inf, M)  # eq. 19
    per_arc([(PPLUS, 1), (Y, -M)], -np.inf, 0)  # eq. 20
    per_arc([(PMINUS, 1), (DMINUS, -1), (YP, -M)], -M, np.inf)  # eq. 21
    per_arc([(PMINUS, 1), (DMINUS, -1), (YP, M)], -np.inf, M)  # eq. 22
    per_arc([(PMINUS, 1), (YP, -M)], -np.inf, 0)  # eq. 23, corrected: ℘- <= M y'

    # objective coefficients (eqs. 24-26): step costs of X from A and of U
    step = np.zeros((n_col, 3))
    xa, xk = np.repeat(out_a, L), np.tile(lv, len(out_a))
    step[X(xa, xk)] = objectives.step_costs(src[xa], dst[xa], np.full(len(xa), instance.start_level), xk)
    i_cells, j_cells = src[second[pp]], dst[second[pp]]
    step[Ucol(pp, kp, k)] = objectives.step_costs(i_cells, j_cells, kp, k)
    for name, bound in (epsilon or {}).items():
        col = step[:, OBJECTIVES.index(name)]
        nz = np.flatnonzero(col)
        rows.add(np.zeros(len(nz)), nz, col[nz], -np.inf, float(bound), 1)

    lower, upper = np.zeros(n_col), np.ones(n_col)
    upper[d0 : d0 + 5 * n_arc] = M
    lower[blk(DELTA, arc_ids)] = -M
    # levels that eqs. 7-8 forbid are fixed to 0 in the bounds too (implied, but presolve and
    # the LP relaxation of the big-M rows are much better for it), and so are their U products
    allowed = (lv[None, :] >= instance.obstacle[dst][:, None]) & (lv[None, :] <= instance.ceiling[dst][:, None])
    upper[x0:u0] = allowed.ravel()
    upper[u0:d0] = (allowed[first][:, :, None] & allowed[second][:, None, :]).ravel()
    upper[X(out_a[:, None], lv[None, :]).ravel()] = allowed[out_a].ravel()
    integer = np.ones(n_col, dtype=bool)
    integer[d0 : d0 + 5 * n_arc] = False
    matrix = sp.csc_matrix(
        (np.concatenate(rows.v), (np.concatenate(rows.r), np.concatenate(rows.c))), shape=(rows.n, n_col)
    )
    cost = step @ np.asarray(weights, dtype=np.float64)
    decode = (src, dst, x0, L, n_arc)
    return matrix, cost, lower, upper, np.concatenate(rows.lo), np.concatenate(rows.hi), integer, step, decode


# -- solving -------------------------------------------------------------------------------------


@contextmanager
def _c_stdout_silenced():
    """Send what C code writes on file descriptor 1 to the null device for the block."""
    try:
        sys.stdout.flush()
        _flush_c_stdio()
        saved = os.dup(1)
    except (OSError, ValueError):  # no usable descriptor 1: nothing to silence
        yield
        return
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
        yield
    finally:
        _flush_c_stdio()
        os.dup2(saved, 1)
        os.close(saved)
        os.close(null)


def _flush_c_stdio() -> None:
    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):
        pass


def solve_milp(
    instance: Instance,
    weights=None,
    epsilon: dict | None = None,
    time_limit: float = 60.0,
    objectives: Objectives | None = None,
    tighten: bool = True,
) -> MilpResult:
    """Minimise sum_i weights_i Z_i (default: all 1) subject to Z_name <= epsilon[name].
    ``tighten`` adds one valid equality per (arc, level) (see _build); the optimum is the same."""
    began = time.perf_counter()
    size = model_size(instance)
    if size.variables > MAX_VARIABLES:
        raise InputError(
            f"the MILP would have {size.variables} variables (limit {MAX_VARIABLES}): "
            f"it is for tiny instances only, use --method front or supported"
        )
    weights = np.ones(3) if weights is None else np.asarray(weights, dtype=np.float64)
    for name in epsilon or {}:
        if name not in OBJECTIVES:
            raise InputError(f"unknown objective {name!r} in epsilon")
    objectives = objectives or Objectives(instance)
    matrix, cost, lower, upper, row_lo, row_hi, integer, step, decode = _build(
        instance, objectives, weights, epsilon, tighten
    )
    with _c_stdout_silenced():  # HiGHS prints its banner on creation, before any option applies
        highs = highspy.Highs()
    highs.setOptionValue("output_flag", False)
    highs.setOptionValue("time_limit", float(time_limit))
    highs.setOptionValue("mip_rel_gap", 0.0)
    highs.setOptionValue("random_seed", 0)
    lp = highspy.HighsLp()
    lp.num_col_, lp.num_row_ = matrix.shape[1], matrix.shape[0]
    lp.col_cost_, lp.col_lower_, lp.col_upper_ = cost, lower, upper
    lp.row_lower_, lp.row_upper_ = row_lo, row_hi
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_, lp.a_matrix_.index_, lp.a_matrix_.value_ = matrix.indptr, matrix.indices, matrix.data
    lp.integrality_ = [highspy.HighsVarType.kInteger if b else highspy.HighsVarType.kContinuous for b in integer]
    highs.passModel(lp)
    highs.run()
    status = highs.modelStatusToString(highs.getModelStatus())
    solution = None
    value = np.nan
    if highs.getModelStatus() == highspy.HighsModelStatus.kOptimal:
        x = np.asarray(highs.getSolution().col_value)
        value = float(cost @ x)
        path = _decode(instance, x, decode)
        problems = violations(instance, path)
        if problems:
            raise RuntimeError(f"the MILP optimum is not a feasible path: {problems[0]}")
        solution = Solution(path, objectives.evaluate(path))
    return MilpResult(solution, status, value, size, time.perf_counter() - began)


def _decode(instance: Instance, x: np.ndarray, decode) -> FlightPath:
    src, dst, x0, L, n_arc = decode
    used = x[x0 : x0 + n_arc * L].reshape(n_arc, L) > 0.5
    arc_used = np.flatnonzero(used.any(axis=1))
    nxt = {int(src[a]): (int(dst[a]), int(np.argmax(used[a]))) for a in arc_used}
    cells, levels = [instance.start_cell], [instance.start_level]
    while cells[-1] != instance.goal_cell and len(cells) <= instance.n_cells:
        cell, level = nxt[cells[-1]]
        cells.append(cell)
        levels.append(level)
    return FlightPath(np.array(cells), np.array(levels))
