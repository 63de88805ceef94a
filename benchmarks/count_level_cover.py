"""How many of an exact tri-objective search's expanded labels the cover across levels could have
saved: after a finished NAMOA*dr search without it (every offset inf), each closed label's cost is rebuilt
along its parents, and a label counts as covered at depth d when a label expanded before it at
its cell d levels up or down (heading the same or 0) is no worse after graph.level_offsets.
Cumulative over d = 1..depth.

    python benchmarks/count_level_cover.py [--instance TestCase2_1] [--depth 8]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from numba import njit

from flyover.instances import dataset
from flyover.solvers.exact import pareto
from flyover.solvers.exact.dijkstra import search_for
from flyover.solvers.exact.graph import level_offsets


@njit(cache=True)
def label_costs(lnode, lparent, aug_indptr, aug_target, aug_edge, costs):
    g = np.zeros((len(lnode), 3))
    for label in range(1, len(lnode)):
        parent = lparent[label]
        for e in range(aug_indptr[lnode[parent]], aug_indptr[lnode[parent] + 1]):
            if aug_target[e] == lnode[label]:
                g[label] = g[parent] + costs[aug_edge[e]]
                break
    return g


@njit(cache=True)
def mark_covered(order, first, lnode, g, offsets, d, covered):
    """covered[l] |= a label expanded before l, d levels up (offsets[:, 0]) or down (offsets[:, 1])
    in its cell, heading the same or 0, covers it."""
    for label in range(len(lnode)):
        state, heading = lnode[label] // 3, lnode[label] % 3
        for j in range(offsets.shape[1]):
            if offsets[state, j, 0] == np.inf:
                continue
            other = state + (d if j == 0 else -d)
            for h in (heading, 0):
                node = 3 * other + h
                for k in range(first[node], first[node + 1]):
                    q = order[k]
                    if q >= label:  # (labels of a node in the order they were expanded)
                        break
                    if np.all(g[q] + offsets[state, j] <= g[label]):
                        covered[label] = True


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--instance", default="TestCase2_1")
    parser.add_argument("--depth", type=int, default=8)
    args = parser.parse_args(argv)
    search = search_for(dataset.rebuild(args.instance))
    graph = search.graph
    heuristics = np.ascontiguousarray(search.heuristics([0, 1, 2]))
    pareto.level_offsets = lambda indptr, state_cell, costs: np.full((len(indptr) - 1, 2, 3), np.inf)
    state, _ = pareto.label_search(search, [0, 1, 2], heuristics, time.perf_counter())
    n = state.n_closed
    lnode, lparent = state.lnode[:n].astype(np.int64), state.lparent[:n].astype(np.int64)
    g = label_costs(lnode, lparent, graph.aug_indptr, graph.aug_target, graph.aug_edge, graph.costs)
    order = np.argsort(lnode, kind="stable")
    first = np.searchsorted(lnode[order], np.arange(graph.n_nodes + 1))
    offsets = level_offsets(graph.indptr, graph.state_cell, graph.costs, args.depth)
    covered = np.zeros(n, dtype=np.bool_)
    for d in range(1, args.depth + 1):
        mark_covered(order, first, lnode, g, np.ascontiguousarray(offsets[:, 2 * (d - 1) : 2 * d]), d, covered)
        print(f"{args.instance}: expanded {n}, covered within {d} level(s): {covered.mean():.1%}", flush=True)


if __name__ == "__main__":
    main()
