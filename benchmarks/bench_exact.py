"""Benchmark of the exact solvers: graph build, Dijkstra, exact fronts (BOA*, NAMOA*dr) and
supported points on the public T1/T2 files and generated 150-250 instances.

    python benchmarks/bench_exact.py [--public TestCase1_1,TestCase2_1] [--sizes 150,200,250]
        [--fronts length_risk,energy_risk,length_energy_risk] [--time-limit 300] [--out FILE]
        [--save-fronts DIR] [--eps E] [--searches boba*,boa*] [--no-supported]

Prints one line per (instance, task) and a summary table; --out writes the rows as JSON;
--save-fronts writes each front's objective vectors (DIR/INSTANCE-TASK.json), so that two
versions of the code can be compared front for front; --eps E computes (1+E)-approximate
fronts instead of exact ones; --searches runs each exact bi-objective front with each named
search (pareto_front(method=...); default auto), so that they can be compared in one process.
Times are wall-clock on a shared machine (note the load average printed with them).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

from flyover.instances import load
from flyover.instances.generator import generate
from flyover.solvers.exact import dijkstra
from flyover.solvers.exact.front import nondominated_tolerant
from flyover.solvers.exact.graph import StateGraph
from flyover.solvers.exact.pareto import pareto_front
from flyover.solvers.exact.supported import supported_front
from flyover.solvers.objectives import Objectives

SHARED = Path(__file__).resolve().parents[1].parent / "shared"
PUBLIC = SHARED / "instances" / "public"
VECTORS = SHARED / "vectors"


def reference_check(name: str, key: str, front) -> dict:
    """Compare with the independent reference front, filtered with the same tolerance."""
    path = VECTORS / f"{name}.json"
    if not path.exists() or not (front.exact or front.eps):
        return {}
    fronts = json.loads(path.read_text())["fronts"]
    if key not in fronts:
        return {}
    reference = np.array(fronts[key])
    expected = reference[nondominated_tolerant(reference)]
    if front.eps:  # the guarantee: every reference point (1+eps)-dominated by a point found
        found, bound = front.points(), (1 + front.eps) * (1 + 1e-9)
        held = all(np.any(np.all(found <= bound * z, axis=1)) for z in expected)
        return {"reference_points": len(expected), "eps_guarantee_holds": held}
    found = front.points()
    if found.shape != expected.shape:
        return {"reference_points": len(expected), "matches_reference": False}
    diff = float(np.max(np.abs(found - expected) / np.abs(expected)))
    return {"reference_points": len(expected), "matches_reference": diff < 1e-6, "max_rel_diff": diff}


def instances(public: list[str], sizes: list[int]):
    for name in public:
        path = PUBLIC / f"{name}.mat"
        if path.exists():
            yield name, lambda path=path: load(path)
        else:
            print(f"skip {name}: {path} not found", file=sys.stderr)
    for size in sizes:
        yield f"generated_{size}", lambda size=size: generate(size, version=1, seed=0)


def bench(name, make, fronts, time_limit, n_weights, save_fronts=None, eps=0.0, searches=("auto",), supported=True):
    rows = []
    instance = make()
    began = time.perf_counter()
    graph = StateGraph.build(instance, Objectives(instance))
    build = time.perf_counter() - began
    memory = sum(
        a.nbytes
        for a in (
            graph.target,
            graph.move,
            graph.costs,
            graph.aug_target,
            graph.aug_edge,
            graph.indptr,
            graph.aug_indptr,
        )
    )
    rows.append(
        {
            "instance": name,
            "task": "build",
            "seconds": build,
            "states": graph.n_states,
            "edges": graph.n_edges,
            "search_edges": graph.n_aug_edges,
            "graph_MB": memory / 2**20,
        }
    )
    del graph
    dijkstra._CACHE.clear()
    began = time.perf_counter()
    search = dijkstra.search_for(instance)
    ideal, nadir = dijkstra.reference_box(instance)
    rows.append(
        {
            "instance": name,
            "task": "reference_box",
            "seconds": time.perf_counter() - began,
            "ideal": ideal.tolist(),
            "payoff_nadir": nadir.tolist(),
        }
    )
    del search  # (each front builds its own: keep one graph in memory at a time)
    for key, method in [(k, m) for k in fronts for m in searches]:
        objectives = tuple(key.split("_"))
        if method != "auto" and (len(objectives) != 2 or eps > 0):
            method = "auto"
        dijkstra._CACHE.clear()  # each front's seconds include the graph build and heuristics
        cpu = time.process_time()
        front = pareto_front(instance, objectives, time_limit=time_limit, progress=True, eps=eps, method=method)
        rows.append(
            {
                "instance": name,
                "task": key,
                "search": front.method,
                "seconds": front.seconds,
                "cpu_seconds": time.process_time() - cpu,
                "load": os.getloadavg()[0],
                "exact": front.exact,
                "eps": front.eps,
                "points": len(front.solutions),
                **front.stats,
                **reference_check(name, key, front),
            }
        )
        print(_line(rows[-1]), flush=True)
        if save_fronts:
            Path(save_fronts).mkdir(parents=True, exist_ok=True)
            (Path(save_fronts) / f"{name}-{key}-{front.method}.json").write_text(json.dumps(front.points().tolist()))
    if not supported:
        dijkstra._CACHE.clear()
        return rows
    supported = supported_front(instance, ("length", "risk"), n_weights)
    rows.append(
        {
            "instance": name,
            "task": "supported_length_risk",
            "seconds": supported.seconds,
            "points": len(supported.solutions),
            "weights": n_weights,
        }
    )
    dijkstra._CACHE.clear()
    return rows


def _line(row) -> str:
    keys = (
        "search",
        "seconds",
        "cpu_seconds",
        "load",
        "exact",
        "eps",
        "points",
        "matches_reference",
        "eps_guarantee_holds",
        "labels_popped",
        "labels_expanded",
        "states",
        "edges",
        "search_edges",
    )
    parts = [f"{k}={row[k]:.2f}" if isinstance(row.get(k), float) else f"{k}={row[k]}" for k in keys if k in row]
    return f"{row['instance']:>16} {row['task']:<22} " + " ".join(parts)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--public", default="TestCase1_1,TestCase2_1")
    parser.add_argument("--sizes", default="150,200,250")
    parser.add_argument("--fronts", default="length_risk,energy_risk,length_energy_risk")
    parser.add_argument("--time-limit", type=float, default=300.0)
    parser.add_argument("--n-weights", type=int, default=20)
    parser.add_argument("--out")
    parser.add_argument("--save-fronts", metavar="DIR")
    parser.add_argument("--eps", type=float, default=0.0)
    parser.add_argument("--searches", default="auto", help="comma-separated: auto, boba*, boa*")
    parser.add_argument("--no-supported", action="store_true", help="skip the supported points")
    args = parser.parse_args(argv)
    public = [s for s in args.public.split(",") if s]
    sizes = [int(s) for s in args.sizes.split(",") if s]
    fronts = [s for s in args.fronts.split(",") if s]
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores", flush=True)
    rows = []
    for name, make in instances(public, sizes):
        searches = tuple(s for s in args.searches.split(",") if s)
        for row in bench(
            name,
            make,
            fronts,
            args.time_limit,
            args.n_weights,
            args.save_fronts,
            args.eps,
            searches,
            not args.no_supported,
        ):
            rows.append(row)
            if row["task"] in ("build", "reference_box", "supported_length_risk"):
                print(_line(row), flush=True)
        if args.out:
            Path(args.out).write_text(json.dumps(rows, indent=1))
    print(f"load average {os.getloadavg()[0]:.1f}")
    return rows


if __name__ == "__main__":
    main()
