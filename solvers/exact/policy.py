"""Which front stands in as an instance's reference: the best the budget allows.

The exact tri-objective front (length, energy, risk) where it is affordable: instances of at
most ``exact_max_cells`` cells, within ``time_limit`` seconds. Elsewhere, or when the budget runs
out, a (1 + ``eps``)-approximate front (every Pareto-optimal point (1 + eps)-dominated by one of
its points) within ``time_limit`` too, unless the instance has more than ``approx_max_cells``
cells (when set); when that does not finish either, a coarser (1 + ``coarse_eps``)-approximate
one (when set), and then the supported points (a sweep of ``supported_weights`` weighted sums).
The front says which (``exact``, ``method``, ``eps``); the note says why.
"""

from __future__ import annotations

from flyover.solvers.objectives import OBJECTIVES


def reference_front(
    instance,
    *,
    exact_max_cells: int,
    time_limit: float,
    eps: float,
    supported_weights: int,
    approx_max_cells: int | None = None,
    coarse_eps: float | None = None,
):
    """(front, note): the exact front where it is affordable, else a (1 + eps)-approximate one,
    else a (1 + coarse_eps)-approximate one, else (none finished within the time limit) the
    supported points."""
    from flyover.solvers.exact.pareto import pareto_front

    if instance.n_cells <= exact_max_cells:
        front = pareto_front(instance, OBJECTIVES, time_limit=time_limit)
        if front.exact:
            return front, "exact tri-objective front"
        why = f"exact front not finished within {time_limit:g} s"
    else:
        why = f"{instance.n_cells} cells > exact_max_cells = {exact_max_cells}"
    if approx_max_cells is not None and instance.n_cells > approx_max_cells:
        why = f"{why} and > approx_max_cells = {approx_max_cells}"
    else:
        front = pareto_front(instance, OBJECTIVES, time_limit=time_limit, eps=eps)
        if front.eps is not None:
            return front, f"{why}: (1+{eps:g})-approximate front instead"
        why = f"{why}, nor the (1+{eps:g})-approximate one"
    if coarse_eps is not None:
        front = pareto_front(instance, OBJECTIVES, time_limit=time_limit, eps=coarse_eps)
        if front.eps is not None:
            return front, f"{why}: (1+{coarse_eps:g})-approximate front instead"
        why = f"{why}, nor the (1+{coarse_eps:g})-approximate one"
    from flyover.solvers.exact.supported import supported_front

    return supported_front(instance, OBJECTIVES, supported_weights), f"{why}: supported points instead"
