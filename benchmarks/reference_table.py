"""The reference table of a study whose reference stage is done, before any run exists.

    cd STUDY_FOLDER && python BENCHMARKS/reference_table.py

Reads the folder's ``data/instances/index.json`` and ``data/reference/index.json`` (e.g. after
``dvc repro reference``) and prints the report's reference table: per instance the kind of front
(exact, (1+eps)-approximate, supported), its method, eps, the bound rho on the true HV % (the
report's, :func:`flyover.pipeline.study.reference_bound`), points and seconds; then the seconds
of the stage and of each kind.
"""

from __future__ import annotations

from types import SimpleNamespace

from flyover.pipeline.records import InstanceIndex, ReferenceIndex
from flyover.pipeline.study import reference_bound
from flyover.reports.readme import reference_table
from flyover.solvers.exact.front import read_front


def main() -> None:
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
