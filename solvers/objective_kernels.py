"""SPEC §3's step costs in numba, one step at a time: the kernels behind
:meth:`flyover.solvers.objectives.Objectives.step_costs` and ``evaluate_flat`` (a module of their
own so that importing the objectives' names loads no compiler)."""

from __future__ import annotations

import numpy as np
from numba import njit


def int64(values) -> np.ndarray:
    return np.ascontiguousarray(values, dtype=np.int64)


@njit(cache=True, inline="always")
def _step(rows, cell_sq, speed, mg, altitude, power, table, c_from, c_to, k_from, k_to, out, i):
    """Row i of ``out``: (length, energy, risk) of the step, in the operations' order of SPEC §3
    (eqs. 24-26): length sqrt(d^2 + climb^2), energy P(rho bar) length / v + m g max(climb, 0),
    risk the range maximum over the levels passed, from the sparse table (exact: a maximum)."""
    d_row = c_to % rows - c_from % rows
    d_col = c_to // rows - c_from // rows
    horizontal_sq = cell_sq * (d_row * d_row + d_col * d_col)
    climb = altitude[k_to] - altitude[k_from]
    length = np.sqrt(horizontal_sq + climb * climb)
    out[i, 0] = length
    out[i, 1] = power[k_from, k_to] * length / speed + mg * max(climb, 0.0)
    lo, hi = min(k_from, k_to), max(k_from, k_to)
    span, j = hi - lo + 1, 0
    while (2 << j) <= span:  # j = floor(log2(span))
        j += 1
    a, b = table[j, c_from, lo], table[j, c_from, hi - (1 << j) + 1]
    out[i, 2] = a if a >= b or a != a else b  # np.maximum's result, NaN included


@njit(cache=True)
def climb_table(cell_sq, speed, mg, altitude, power):
    """(3, levels, levels, 2): the length and energy :func:`_step` gives a step whose horizontal
    extent squared is h cells (1 straight, 2 diagonal) between two levels, the same operations in
    the same order, so a graph build can look its edges up instead of costing each one."""
    n = len(altitude)
    out = np.zeros((3, n, n, 2))
    for h in range(1, 3):
        horizontal_sq = cell_sq * h
        for k_from in range(n):
            for k_to in range(n):
                climb = altitude[k_to] - altitude[k_from]
                length = np.sqrt(horizontal_sq + climb * climb)
                out[h, k_from, k_to, 0] = length
                out[h, k_from, k_to, 1] = power[k_from, k_to] * length / speed + mg * max(climb, 0.0)
    return out


@njit(cache=True, inline="always")
def risk_row(risk, c, k_from, lo, hi, out):
    """out[k] for k in [lo, hi] = the risk :func:`_step` gives a step leaving cell c at level
    k_from and arriving at level k: the running maximum of risk[c] outward from k_from (exact, so
    equal to the sparse table's two-entry maximum; NaN kept as np.maximum keeps it)."""
    best = risk[c, k_from]
    if lo <= k_from <= hi:
        out[k_from] = best
    for k in range(k_from + 1, hi + 1):
        value = risk[c, k]
        best = best if best >= value or best != best else value
        if k >= lo:
            out[k] = best
    best = risk[c, k_from]
    for k in range(k_from - 1, lo - 1, -1):
        value = risk[c, k]
        best = best if best >= value or best != best else value
        if k <= hi:
            out[k] = best


@njit(cache=True)
def step_kernel(rows, cell_sq, speed, mg, altitude, power, table, c_from, c_to, k_from, k_to, out):
    for i in range(len(c_from)):
        _step(rows, cell_sq, speed, mg, altitude, power, table, c_from[i], c_to[i], k_from[i], k_to[i], out, i)


@njit(cache=True)
def paths_kernel(rows, cell_sq, speed, mg, altitude, power, table, cells, levels, offsets, out):
    """out[p] = the sum of path p's step costs, added in order from 0 (as np.bincount did)."""
    step = np.empty((1, 3))
    for p in range(len(offsets) - 1):
        s0 = s1 = s2 = 0.0
        for t in range(offsets[p], offsets[p + 1] - 1):
            _step(
                rows,
                cell_sq,
                speed,
                mg,
                altitude,
                power,
                table,
                cells[t],
                cells[t + 1],
                levels[t],
                levels[t + 1],
                step,
                0,
            )
            s0 += step[0, 0]
            s1 += step[0, 1]
            s2 += step[0, 2]
        out[p, 0], out[p, 1], out[p, 2] = s0, s1, s2
