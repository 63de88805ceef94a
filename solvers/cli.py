"""``flyover evaluate``: feasibility and objectives of paths read from JSON."""

from __future__ import annotations

import json


def register(subparsers):
    cmd = subparsers.add_parser(
        "evaluate",
        help="check paths against the model and compute their objectives",
        description="Print, per path, {feasible, violations, length, energy, risk} as JSON. "
        'The path file holds one path {"cells": [[row, col], ...], "levels": [...]} '
        '(1-based) or a front {"solutions": [path, ...]}.',
    )
    cmd.add_argument("--instance", required=True, help="instance .mat file")
    cmd.add_argument("--path", required=True, help="path or front JSON file")
    cmd.set_defaults(run=run_evaluate)


MAX_VIOLATIONS = 20  # listed per path; the rest counted in one more line


def summarised(problems: list[str]) -> list[str]:
    """The first ``MAX_VIOLATIONS`` problems, then how many more (a 2-million-cell path once
    printed 206 MB, one line per violation)."""
    if len(problems) <= MAX_VIOLATIONS:
        return problems
    return [*problems[:MAX_VIOLATIONS], f"... and {len(problems) - MAX_VIOLATIONS:,} more violations"]


def check_paths(instance, parsed) -> list[dict]:
    """One record per parsed path; objectives are null where a step cannot be costed."""
    import numpy as np

    from flyover.solvers.objectives import OBJECTIVES, Objectives, violations

    objectives = Objectives(instance)
    out = []
    for path, problems in parsed:
        record: dict = {"feasible": False, "violations": list(problems)}
        if path is not None:
            record["violations"] += violations(instance, path)
            record["feasible"] = not record["violations"]
        record["violations"] = summarised(record["violations"])
        costable = (
            path is not None
            and len(path) >= 2
            and len(path.cells) == len(path.levels)
            and np.all((path.levels >= 0) & (path.levels < instance.n_levels))
        )
        values = objectives.evaluate(path) if costable else [None] * 3
        record.update({name: None if v is None else float(v) for name, v in zip(OBJECTIVES, values)})
        out.append(record)
    return out


def run_evaluate(args):
    from flyover.instances import load
    from flyover.instances.paths import read_paths

    instance = load(args.instance)
    print(json.dumps(check_paths(instance, read_paths(args.path, instance)), indent=1))
