"""The reference table of a study whose reference stage is done, before any run exists.

    cd STUDY_FOLDER && python BENCHMARKS/reference_table.py

Reads the folder's ``data/instances/index.json`` and ``data/reference/index.json`` (e.g. after
``dvc repro reference``) and prints the report's reference table: per instance the kind of front
(exact, (1+eps)-approximate, supported), its method, eps, the bound rho on the true HV % (the
report's, :func:`flyover.pipeline.study.reference_bound`), points and seconds; then the seconds
of the stage and of each kind.

    cd STUDY_FOLDER && python BENCHMARKS/reference_table.py --cache

The same for the instances the stage has finished so far (``data/cache/reference/``, e.g. while
it runs or after it was stopped): one line each with the labels popped and rho.
"""

from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path
from types import SimpleNamespace

from flyover.pipeline import layout
from flyover.pipeline.records import InstanceIndex, ReferenceEntry, ReferenceIndex
from flyover.pipeline.study import reference_bound
from flyover.reports.readme import reference_table
from flyover.solvers.exact.front import read_front


def finished_so_far() -> None:
    for path in sorted(Path(layout.REFERENCE_CACHE).glob("*.json")):
        cached = json.loads(path.read_text())
        with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as front_file:
            json.dump(cached["front"], front_file)
        entry = ReferenceEntry.from_json({**cached["entry"], "file": front_file.name}, path)
        bound = reference_bound(entry, read_front(front_file.name).points)
        Path(front_file.name).unlink()
        popped = cached["front"].get("stats", {}).get("labels_popped")
        print(
            f"{path.name.split('-')[0]}: {entry.method}, eps {entry.eps}, {entry.points} points, "
            f"{entry.seconds:.0f} s, {popped} labels popped, rho {'-' if bound is None else f'{bound[1]:.4f}'}"
        )


def main() -> None:
    if "--cache" in sys.argv[1:]:
        finished_so_far()
        return
    instances = InstanceIndex.read().studied
    index = ReferenceIndex.read()
    reference = {i.name: index[i.name] for i in instances}
    bounds = {}
    for name, entry in reference.items():
        bound = reference_bound(entry, read_front(entry.file, name).points)
        if bound is not None:
            bounds[name] = bound
    print("\n".join(reference_table(SimpleNamespace(instances=instances, reference=reference), bounds)))
    by_kind: dict = {}
    for entry in reference.values():
        kind = "exact" if entry.exact else f"eps {entry.eps:g}" if entry.eps else "supported"
        by_kind.setdefault(kind, []).append(entry.seconds)
    print(
        f"\nstage: {index.seconds:.0f} s; "
        + "; ".join(f"{k}: {len(v)} fronts, {sum(v):.0f} s" for k, v in by_kind.items())
    )


if __name__ == "__main__":
    main()
