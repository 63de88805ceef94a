"""Pipeline stage ``reference``: one reference front per instance in ``data/reference/``.

Reads params.yaml's ``reference`` section. The exact tri-objective front (length, energy, risk) is
computed where affordable: instances of at most ``exact_max_cells`` cells, within ``time_limit``
seconds. Elsewhere, or when the budget runs out, the supported points (a sweep of
``supported_weights`` weighted sums) stand in, and the file and the index say so (``"exact":
false``). Also stores SPEC §7's ideal point and payoff-table nadir, which every box starts from.
"""

from __future__ import annotations

import json
import shutil
import sys
import time
from pathlib import Path

from flyover.io import write_json
from instances.matfile import load
from reports.params import StudyParams, run_stage
from solvers.objectives import OBJECTIVES

INSTANCES = Path("data/instances/index.json")
OUT = Path("data/reference")


def reference_front(instance, params):
    """(front, note): exact if affordable, else the supported points."""
    from solvers.exact.pareto import pareto_front

    if instance.n_cells <= params.exact_max_cells:
        front = pareto_front(instance, OBJECTIVES, time_limit=params.time_limit)
        if front.exact:
            return front, "exact tri-objective front"
        note = f"exact front not finished within {params.time_limit:g} s: supported points instead"
    else:
        note = (f"{instance.n_cells} cells > exact_max_cells = {params.exact_max_cells}: "
                "supported points instead of the exact front")
    from solvers.exact.supported import supported_front

    front = supported_front(instance, OBJECTIVES, params.supported_weights)
    # supported_front's "exact" says only that each point is Pareto-optimal; the file marks the
    # front as incomplete so that no reader takes it for the whole front.
    front.exact = False
    return front, note


def build(params: StudyParams, out: Path = OUT) -> dict:
    from solvers.exact.dijkstra import reference_box

    started = time.perf_counter()
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    index = {}
    for item in json.loads(INSTANCES.read_text())["instances"]:
        instance = load(item["file"])
        t0 = time.perf_counter()
        ideal, payoff_nadir = reference_box(instance)
        front, note = reference_front(instance, params.reference)
        file = write_json(out / f"{item['name']}.json", front.to_json(instance), indent=None)
        index[item["name"]] = {"file": str(file), "exact": bool(front.exact), "method": front.method,
                               "note": note, "points": len(front.solutions),
                               "ideal": ideal.tolist(), "payoff_nadir": payoff_nadir.tolist(),
                               "seconds": time.perf_counter() - t0}
        print(f"reference: {item['label']:>10}  {len(front.solutions):5d} points  "
              f"{time.perf_counter() - t0:6.1f} s  {note}")
    write_json(out / "index.json", {"instances": index, "seconds": time.perf_counter() - started})
    return index


def main(params: StudyParams, argv) -> None:
    build(params)


if __name__ == "__main__":
    sys.exit(run_stage("reference", main))
