"""Bidirectional bi-objective search (BOBA*, after Ahmadi, Tack, Harabor, Kilby 2021): a forward
BOA* from the start in lexicographic order (f1, f2) and a backward BOA* from the goal nodes over
the reversed graph in order (f2, f1), each bounding the other, run in rounds on two threads.

Why the bound is exact. The backward search pops goal labels (its goal is the start node) in
lexicographic order of (f2, f1), so when it has found the solution s, every Pareto-optimal point
z with z2 < s2 has been found by it (or is equal to one found). A forward label with f1 >= s1
can only lead to points z with z1 >= s1: those with z2 >= s2 are dominated by (or equal to) s,
those with z2 < s2 are found by the backward search. So the forward search drops labels with
f1 >= s1 of the backward search's last solution (its least f1) and stops when its least open
f1 reaches it; the backward search does the same with f2 and the forward search's last
solution. The union of both searches' solutions is the front; each half is the BOA* front below
the other's bound, found in the same order as a one-directional search would. Once either
search ends (its least open f1 at the bound, or nothing open), the front is complete: the
forward search has found every point with z1 below the backward search's last s1, and every
point with z1 >= s1 not dominated by s has z2 < s2 and was found by the backward search. Sums of the same
steps in the two directions may differ in the last bits; such a point lies within the front
tolerance (front.FRONT_RTOL) of the solution that bounded it and is filtered like any tie.

The backward search runs over the heading graph of the reversed moves (graph.reversed_headings),
where heading 0 again allows every move of the other headings, so BOA*'s heading-0 twin test
holds in both directions (over the transposed forward graph it would not: there a heading says
how a state was entered). Heuristics and early solutions: four lexicographic Dijkstras give every
node, per direction, the least cost to that direction's goal in each objective and the other
cost of the lexicographically least path; a label that survives its pop is a solution at once
through its node's (1, 2)-least path, and one whose (2, 1)-least path is least in both is not
expanded (boa.py).

Rounds: both searches run ``round_pops`` labels per round with the other's bound as it stood at
the start of the round (so the result does not depend on which thread runs faster); the numba
kernel releases the GIL, so the two directions use two cores. Between rounds the caller grows
arrays, checks the budget and exchanges the bounds.
"""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from flyover.solvers.exact import search_state as L
from flyover.solvers.exact.boa import boa_star

ROUND = 1 << 14  # labels per direction and round between bound exchanges


class Direction:
    """One direction's graph arrays, heuristics, completion paths and resumable search state.

    ``lex_a``, ``lex_b``: the (dist (n, 2), pred) of the lexicographic least paths towards this
    direction's goal in the orders (a, b) and (b, a) of its objectives; pred[v] is the next node
    on that path. The heuristics are their first columns."""

    def __init__(self, indptr, target, edge, costs, lex_a, lex_b, sources, goal, twins, early=True):
        self.indptr, self.target, self.edge = indptr, target, edge
        self.costs = costs  # (plain edges, 2): this direction's (first, second) objective
        self.h = np.ascontiguousarray(np.column_stack([lex_a[0][:, 0], lex_b[0][:, 0]]))
        self.ub = np.ascontiguousarray(np.column_stack([lex_b[0][:, 1], lex_a[0][:, 1]]))
        self.next = (lex_a[1], lex_b[1])  # completion of a solution of kind 1, of kind 2
        n = len(indptr) - 1
        self.is_goal = np.zeros(n, dtype=bool)
        self.is_goal[goal] = True
        self.max_degree = int(np.diff(indptr).max())
        self.twins, self.early = twins, early
        self.done = False
        self.name = "the search"  # what an error names (the instance)
        self.cpu = 0.0  # CPU seconds of this direction's kernel calls (the thread's)
        reachable = [int(s) for s in sources if np.all(np.isfinite(self.h[s]))]
        reachable.sort(key=lambda s: (self.h[s, 0], self.h[s, 1]))  # a sorted array is a heap
        first = reachable[0] if reachable else int(sources[0])
        s = L.SearchState(n, 2, first, self.h[first], max_degree=self.max_degree)
        need = 4 * len(reachable) + 8
        if need > len(s.opool):
            s.opool, s.opar = np.zeros((need, 2)), np.zeros(need, dtype=np.int64)
        s.npos[first] = -1
        s.osize[first], s.ocap[first] = 0, 0
        for i, node in enumerate(reachable):
            s.heap[i], s.npos[node] = node, i
            s.keys[i] = self.h[node]  # (BOA*'s heap keeps the keys in heap order)
            s.ostart[node], s.osize[node], s.ocap[node] = 4 * i, 1, 4
            s.opool[4 * i] = 0.0
            s.opar[4 * i] = -1
        s.counters[L.HEAP_SIZE] = len(reachable)
        s.counters[L.OPOOL_USED] = 4 * len(reachable)
        self.state = s
        self.sol_kind = np.zeros(len(s.sol_label), dtype=np.int64)

    @property
    def last_second(self) -> float:
        """The second coordinate of the last solution found (the other direction's bound)."""
        s = self.state
        return float(s.sol_g[s.n_solutions - 1, 1]) if s.n_solutions else np.inf

    def run(self, pops: int, bound: float) -> int:
        """Pop up to ``pops`` more labels (growing arrays as asked); returns the last status."""
        s = self.state
        limit = int(s.counters[L.POPS]) + pops
        began = time.thread_time()
        try:
            return self._run(limit, bound)
        finally:
            self.cpu += time.thread_time() - began

    def _run(self, limit, bound):
        s = self.state
        while True:
            status = boa_star(
                self.indptr,
                self.target,
                self.edge,
                self.costs,
                self.h,
                self.is_goal,
                self.max_degree,
                limit,
                *s.boa_arrays(),
                self.twins,
                bound,
                self.early,
                self.ub,
                self.sol_kind,
            )
            if status in (L.DONE, L.BUDGET):
                self.done = status == L.DONE
                return status
            if status == L.GROW_SOLUTIONS:
                self.sol_kind = np.concatenate([self.sol_kind, np.zeros_like(self.sol_kind)])
            s.grow(status, self.name)

    def paths(self) -> tuple[np.ndarray, np.ndarray]:
        """The solutions' node sequences, each from this direction's start to its goal: the
        closed label's path, then (early solutions) the completion path. Flat, with offsets."""
        s = self.state
        labels = s.sol_label[: s.n_solutions]
        nodes, offsets = L.trace(s.lnode, s.lparent, labels)
        out = []
        for i in range(len(labels)):
            part = list(nodes[offsets[i] : offsets[i + 1]])
            kind = int(self.sol_kind[i])
            if kind:
                nxt = self.next[kind - 1]
                v = nxt[part[-1]]
                while v >= 0:
                    part.append(int(v))
                    v = nxt[v]
            out.append(np.array(part, dtype=np.int64))
        lengths = np.array([len(p) for p in out], dtype=np.int64)
        flat = np.concatenate(out) if out else np.zeros(0, dtype=np.int64)
        return flat, np.concatenate([[0], np.cumsum(lengths)])


def prepare(search, columns, workers=2):
    """The four lexicographic Dijkstras (cached in ``search``): on two threads, one builds
    the transposed forward graph and runs the forward direction's two, the other the
    transposed backward graph and the backward direction's two (the kernels release the GIL)."""
    a, b = columns
    keys = [(a, b, False), (b, a, False), (b, a, True), (a, b, True)]
    if any(k not in search.lex_results for k in keys):

        def forward_part():
            search.reverse_graph  # noqa: B018 (cached)
            for k in keys[:2]:
                search.lex(*k)

        def backward_part():
            search.backward_transpose  # noqa: B018 (cached)
            for k in keys[2:]:
                search.lex(*k)

        if workers > 1:
            with ThreadPoolExecutor(max_workers=2) as pool:
                for job in [pool.submit(forward_part), pool.submit(backward_part)]:
                    job.result()
        else:
            forward_part()
            backward_part()
        search.drop_transposes()  # 2 x 8 bytes per search edge, not needed by the search
    return [search.lex(*k) for k in keys]


def make_directions(search, columns, workers=2, early=True) -> tuple[Direction, Direction]:
    """The forward and the backward search of BOBA*, not started."""
    graph = search.graph
    fa, fb, ba, bb = prepare(search, columns, workers)
    costs = np.ascontiguousarray(graph.costs[:, columns])  # the backward search reads a reversed view
    forward = Direction(
        graph.aug_indptr,
        graph.aug_target,
        graph.aug_edge,
        costs,
        fa,
        fb,
        [graph.start_node],
        graph.goal_nodes,
        True,
        early,
    )
    indptr, target, plain_edge = search.backward_graph
    goals = 3 * graph.goal_states  # the goal states with heading 0 (every move allowed)
    backward = Direction(
        indptr, target, plain_edge, costs[:, ::-1], ba, bb, goals, graph.start_node + np.arange(3), True, early
    )
    forward.name = backward.name = graph.instance.name
    return forward, backward


def run_boba(
    search, columns, began, time_limit=None, max_labels=None, workers=2, round_pops=None, bar=None, early=True
):
    """Run both directions to completion or the budget. Returns (forward, backward, complete)."""
    forward, backward = make_directions(search, columns, workers, early)
    directions = (forward, backward)
    pool = ThreadPoolExecutor(max_workers=2) if workers > 1 else None
    complete = True
    try:
        while not (forward.done or backward.done):  # either one done: the front is complete
            if time_limit is not None and time.perf_counter() - began > time_limit:
                complete = False
                break
            active = directions
            pops = round_pops or ROUND
            if max_labels is not None:
                remaining = int(max_labels) - sum(int(d.state.counters[L.POPS]) for d in directions)
                if remaining <= 0:
                    complete = False
                    break
                pops = min(pops, max(1, remaining // len(active)))
            # each direction's bound as it stands before the round (deterministic)
            bounds = {id(forward): backward.last_second, id(backward): forward.last_second}
            if pool is not None:
                jobs = [pool.submit(d.run, pops, bounds[id(d)]) for d in active]
                for job in jobs:
                    job.result()
            else:
                for d in active:
                    d.run(pops, bounds[id(d)])
            if bar is not None:
                bar.update(sum(int(d.state.counters[L.POPS]) for d in directions) - bar.n)
                bar.set_postfix(points=forward.state.n_solutions + backward.state.n_solutions, refresh=False)
    finally:
        if pool is not None:
            pool.shutdown()
    return forward, backward, complete
