"""Single-source shortest paths (Dijkstra) and the optimal-edge test, in numba, over the CSR
arrays of the augmented state graph.

Written by hand rather than calling scipy.sparse.csgraph because scipy needs one weight per
augmented edge as a csr matrix for every weight vector (a gather and a validation copy of
76 M floats on a 250x250 grid, several seconds each), while these kernels read the plain-edge
costs through the edge index. The sums are the same as scipy's: dist[v] = min over u of
dist[u] + w(u, v), added in path order.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from flyover.solvers.exact.heap import pop_top, pop_top2, push_or_lower, push_or_lower2

SETTLED = -2  # pos[] mark of a node whose distance is final


@njit(cache=True, nogil=True)
def dijkstra(indptr, target, edge, cost, sources):
    """Least cost from any source to every node; arc e costs cost[edge[e]]. Returns (dist,
    pred) with pred[v] the node before v on a least-cost path (-1 at sources and unreached)."""
    n = len(indptr) - 1
    dist = np.full(n, np.inf)
    pred = np.full(n, -1, dtype=np.int64)
    keys = dist.reshape((n, 1))  # the heap's keys: a view of dist
    pos = np.full(n, -1, dtype=np.int64)  # -1 not seen, SETTLED, else heap position
    heap = np.zeros(n, dtype=np.int64)
    size = 0
    for s in sources:
        if pos[s] == -1:
            dist[s] = 0.0
            size = push_or_lower(heap, pos, keys, s, size)
    while size > 0:
        u = heap[0]
        size = pop_top(heap, pos, keys, size)
        pos[u] = SETTLED
        du = dist[u]
        for e in range(indptr[u], indptr[u + 1]):
            v = target[e]
            if pos[v] == SETTLED:
                continue
            dv = du + cost[edge[e]]
            if dv < dist[v]:
                dist[v] = dv
                pred[v] = u
                size = push_or_lower(heap, pos, keys, v, size)
    return dist, pred


@njit(cache=True, nogil=True)
def lex_dijkstra(indptr, target, edge, cost, sources):
    """Lexicographic least cost (cost[:, 0], then cost[:, 1]) from any source to every node.
    Returns (dist (n, 2), pred). The first column equals :func:`dijkstra`'s on cost[:, 0]: both
    take each node's least first-column sum over its settled predecessors, ties aside."""
    n = len(indptr) - 1
    dist = np.full((n, 2), np.inf)
    pred = np.full(n, -1, dtype=np.int64)
    pos = np.full(n, -1, dtype=np.int64)
    heap = np.zeros(n, dtype=np.int64)
    hkeys = np.zeros((n, 2))  # the heap's keys in heap order (heap.push_or_lower2)
    size = 0
    for s in sources:
        if pos[s] == -1:
            dist[s, 0], dist[s, 1] = 0.0, 0.0
            size = push_or_lower2(heap, pos, hkeys, s, 0.0, 0.0, size)
    while size > 0:
        u = heap[0]
        size = pop_top2(heap, pos, hkeys, size)
        pos[u] = SETTLED
        d0, d1 = dist[u, 0], dist[u, 1]
        for e in range(indptr[u], indptr[u + 1]):
            v = target[e]
            if pos[v] == SETTLED:
                continue
            k = edge[e]
            a, b = d0 + cost[k, 0], d1 + cost[k, 1]
            if a < dist[v, 0] or (a == dist[v, 0] and b < dist[v, 1]):
                dist[v, 0], dist[v, 1] = a, b
                pred[v] = u
                size = push_or_lower2(heap, pos, hkeys, v, a, b, size)
    return dist, pred


@njit(cache=True)
def tight_edges(indptr, target, edge, cost, dist_from, dist_to, bound, node_bound):
    """(source node, arc) of every arc with dist_from[u] + cost + dist_to[v] <= bound. Only
    nodes with dist_from[u] + dist_to[u] <= node_bound are scanned (node_bound >= bound plus
    rounding slack: an arc's end costs at least dist_to[u] from u)."""
    count = 0
    out_node = np.zeros(1024, dtype=np.int64)
    out_arc = np.zeros(1024, dtype=np.int64)
    for u in range(len(indptr) - 1):
        if not dist_from[u] + dist_to[u] <= node_bound:
            continue
        for e in range(indptr[u], indptr[u + 1]):
            if dist_from[u] + cost[edge[e]] + dist_to[target[e]] <= bound:
                if count == len(out_node):
                    out_node = np.concatenate((out_node, np.zeros(count, dtype=np.int64)))
                    out_arc = np.concatenate((out_arc, np.zeros(count, dtype=np.int64)))
                out_node[count] = u
                out_arc[count] = e
                count += 1
    return out_node[:count], out_arc[:count]


@njit(cache=True, nogil=True)
def reverse_csr(indptr, target, edge):
    """The transposed graph by a counting sort on the targets (stable: arcs into a node keep the
    order of their sources). Returns (indptr, source, edge) of the reversed arcs."""
    n = len(indptr) - 1
    rev_indptr = np.zeros(n + 1, dtype=np.int64)
    for e in range(len(target)):
        rev_indptr[target[e] + 1] += 1
    for i in range(n):
        rev_indptr[i + 1] += rev_indptr[i]
    fill = rev_indptr[:-1].copy()
    source = np.empty(len(target), dtype=np.int32)
    rev_edge = np.empty(len(target), dtype=edge.dtype)
    for u in range(n):
        for e in range(indptr[u], indptr[u + 1]):
            v = target[e]
            source[fill[v]] = u
            rev_edge[fill[v]] = edge[e]
            fill[v] += 1
    return rev_indptr, source, rev_edge
