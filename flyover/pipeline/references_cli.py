"""``flyover references``: check, export and compute the published reference fronts
(``flyover.pipeline.references`` reads and verifies them; this module also computes them, as
the reference stage does, so that neither the stages nor the plan import the computation)."""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

from flyover.core.errors import InputError
from flyover.pipeline.references import (
    EPS,
    EXACT_MAX_CELLS,
    FOLDER,
    FORMAT,
    SUPPORTED_WEIGHTS,
    check,
    exported,
    file_of,
    instance_of,
    seal,
    verified,
    write,
)


def compute(label: str, eps: float | None = None, command: str | None = None) -> dict:
    """The published record of ``label``, computed now: exact for T1 and T2, else
    (1 + eps)-approximate (``EPS`` of its test case unless given), with no time limit;
    ``command`` is what its provenance says made it."""
    from flyover.pipeline.cache import instance_digest
    from flyover.pipeline.params import ReferenceParams
    from flyover.pipeline.stages.reference import computed

    instance = instance_of(label)
    default_eps = EPS.get(label.split("-")[0], 0.0)
    eps = default_eps if eps is None else eps
    no_limit = math.inf  # the searches run to their end
    settings = ReferenceParams(
        exact_max_cells=EXACT_MAX_CELLS, time_limit=no_limit, supported_weights=SUPPORTED_WEIGHTS, eps=eps
    )
    commit, began, cpu = _commit(), time.perf_counter(), _cpu_seconds()
    result = computed(instance, _Params(settings))  # type: ignore[arg-type]  # its reference section is all it reads
    cpu, wall = _cpu_seconds() - cpu, time.perf_counter() - began
    record = {
        "format": FORMAT,
        "label": label,
        "instance": instance.name,
        "instance_key": instance_digest(instance),
        "result": result.to_json(),
        "provenance": {
            "commit": commit,
            "command": command or _command(label, None if eps == default_eps else eps),
            "cpu_seconds": round(cpu, 1),
            "wall_seconds": round(wall, 1),
            "peak_gb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20, 2),
            "labels_popped": result.front.get("stats", {}).get("labels_popped"),
            "load": round(os.getloadavg()[0], 2),
            "date": time.strftime("%Y-%m-%d"),
        },
    }
    return seal(record)


def _command(label: str, eps: float | None) -> str:
    return f"flyover references compute {label}" + ("" if eps is None else f" --eps {eps:g}")


class _Params:
    """What the reference stage's ``computed`` reads of the study's parameters."""

    def __init__(self, reference):
        self.reference = reference


def _cpu_seconds() -> float:
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def _commit() -> str | None:
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=FOLDER.parent, capture_output=True, text=True, check=True
        )
    except (OSError, subprocess.CalledProcessError):
        return None
    return out.stdout.strip()


def register(subparsers) -> None:
    command = subparsers.add_parser(
        "references",
        help="check, export or compute the published reference fronts of the paper's 20 instances",
        description="The paper profile's reference fronts, published in references/ with their "
        "certificate: the lower-bound set and rho = HV(front) / HV(lower bound) in Table II's box "
        "(the true HV % lies within [rho p, p] of a p measured against the front).",
    )
    actions = command.add_subparsers(dest="action", required=True)
    checking = actions.add_parser("check", help="verify every published reference (exit 0 only if all do)")
    checking.add_argument("--json", action="store_true", help="print the rows as JSON")
    checking.add_argument("--markdown", action="store_true", help="print the rows as a Markdown table")
    checking.add_argument("--folder", type=Path, help=argparse.SUPPRESS)
    checking.set_defaults(run=run_check)
    export = actions.add_parser("export", help="write one reference's front, lower bound, box and rho as JSON")
    export.add_argument("label", help="T1-1 ... T5-4")
    export.add_argument("--out", required=True, help="JSON file to write")
    export.add_argument("--folder", type=Path, help=argparse.SUPPRESS)
    export.set_defaults(run=run_export)
    computing = actions.add_parser(
        "compute", help="compute one reference again (no time limit: a T5 front takes about 35 min and 11 GB)"
    )
    computing.add_argument("label", help="T1-1 ... T5-4")
    computing.add_argument("--eps", type=float, help="(1+eps)-approximate (default: the published one's)")
    computing.add_argument("--folder", type=Path, help="folder to write (default: references/)")
    computing.set_defaults(run=run_compute)


def run_check(args) -> int:
    rows = check(args.folder)
    if args.json:
        print(json.dumps(rows, indent=1))
    elif args.markdown:
        print("\n".join(markdown_table(rows)))
    else:
        print(f"{'label':<6} {'instance':<27} {'exact':<5} {'eps':>6} {'rho':>7} {'points':>6} {'CPU s':>7} {'GB':>5}")
        for r in rows:
            if not r["ok"]:
                print(
                    f"{r['label']:<6} {r['instance']:<27} {r['error']}"
                    if r["ok"] is None
                    else f"{r['label']:<6} {r['error']}"
                )
                continue
            eps = "-" if r["eps"] is None else f"{r['eps']:g}"
            print(
                f"{r['label']:<6} {r['instance']:<27} {str(r['exact']).lower():<5} {eps:>6} {r['rho']:7.4f} "
                f"{r['points']:6d} {r['cpu_seconds']:7.1f} {r['peak_gb']:5.2f}"
            )
    bad = sum(r["ok"] is False for r in rows)
    published = sum(r["ok"] is not None for r in rows)
    summary = f"flyover references: {published - bad} of {published} published verified ({len(rows)} instances)"
    print(summary, file=sys.stderr if args.json or args.markdown else sys.stdout)
    return 0 if not bad else 2


def markdown_table(rows: list[dict]) -> list[str]:
    out = [
        "| Dataset | instance | reference | ρ | points | CPU s | peak GB | labels popped |",
        "|---|---|---|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        if not r["ok"]:
            what = "not published" if r["ok"] is None else f"not verified: {r['error']}"
            out.append(f"| {r['label']} | {r['instance']} | {what} | | | | | |")
            continue
        kind = "exact" if r["exact"] else f"(1+{r['eps']:g})-approximate"
        popped = "–" if r["labels_popped"] is None else f"{r['labels_popped']:,}"
        out.append(
            f"| {r['label']} | {r['instance']} | {kind} | {r['rho']:.4f} | {r['points']:,} | "
            f"{r['cpu_seconds']:,.0f} | {r['peak_gb']:.2f} | {popped} |"
        )
    return out


def run_export(args) -> int:
    from flyover.core.io import write_json

    record = verified(file_of(args.label, args.folder))
    out = write_json(args.out, exported(record))
    print(f"flyover references: {args.label} ({len(record['result']['front']['solutions'])} points) -> {out}")
    return 0


def run_compute(args) -> int:
    if args.eps is not None and not (0 < args.eps < 1):
        raise InputError(f"--eps must lie in (0, 1), got {args.eps:g}")
    instance_of(args.label)  # a bad label is refused before any work
    record = compute(args.label, args.eps)
    path = write(record, args.folder)
    p, c = record["provenance"], record["certificate"]
    print(
        f"flyover references: {args.label}: {record['result']['entry']['points']} points, rho {c['rho']:.4f}, "
        f"{p['cpu_seconds']:.0f} s of CPU, {p['peak_gb']:.1f} GB -> {path}"
    )
    return 0
