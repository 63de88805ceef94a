"""Pipeline stage ``instances``: the study's test cases in ``data/instances/``.

Reads params.yaml's ``instances`` section (merged with the chosen profile's): the public files
named there, copied from ``public_dir`` (relative to the repository) when it holds them, else
rebuilt from the dataset's stream when they are published dataset files (``instances.dataset``;
any other missing file is skipped with a message); the reconstructed T3-T5 files named by
``reconstructed: {sizes, versions}``; and one generated instance per (size, version). With
``except_public: true`` a (size, version) whose public file was found is not generated again,
so the paper profile's 20 slots T1-T5 x versions 1-4 are each filled once. With ``only`` (test
cases or instances) the index holds the test cases of those instances only, each instance marked
``studied`` or not (the others are still their test case's training set). Writes the ``.mat``
files and ``index.json`` (name, file, Table I label, test case, source, origin, studied, seconds).
"""

from __future__ import annotations

import re
import shutil
import sys
import time
from dataclasses import replace
from pathlib import Path

from flyover.core.errors import InputError
from flyover.core.io import copy_file
from flyover.instances import dataset
from flyover.instances.generator import PAPER_SIZES, generate
from flyover.instances.matfile import load, save
from flyover.pipeline import layout
from flyover.pipeline.params import StudyParams, selection
from flyover.pipeline.records import InstanceEntry, InstanceIndex
from flyover.pipeline.stage import run_stage

OUT = layout.INSTANCES
PUBLIC_NAME = re.compile(r"TestCase(\d+)_(\d+)$")


def entry(name: str, file: Path, source: str, rows: int, version: int | None, seed=None, origin=None) -> InstanceEntry:
    """``source``: public, reconstructed or generated; ``origin``: where a public file came from
    (copied from public_dir, or rebuilt from the dataset's stream)."""
    group, label = labels(rows, version, name)
    return InstanceEntry(name, str(file), label, group, source, origin, rows, version, seed)


def labels(rows: int, version: int | None, name: str) -> tuple[str, str]:
    """Test case (``T1`` for 50x50, ... ``T5`` for 250x250, else ``12x12``) and the paper's label."""
    group = f"T{PAPER_SIZES.index(rows) + 1}" if rows in PAPER_SIZES else f"{rows}x{rows}"
    return group, (f"{group}-{version}" if version is not None else f"{group}-{name}")


def public_instances(params, out: Path) -> tuple[list[InstanceEntry], list[str]]:
    folder = Path(params.public_dir)
    entries, skipped = [], []
    for name in params.public:
        source, target = folder / f"{name}.mat", out / f"{name}.mat"
        if source.exists():
            copy_file(source, target, follow_links=False)
            instance, origin = load(target), str(source)
        elif name in dataset.PUBLISHED:
            instance, origin = dataset.rebuild(name), "rebuilt"
            save(instance, target, follow_links=False)
        else:
            skipped.append(f"public file {source} not found: skipped")
            continue
        match = PUBLIC_NAME.match(name)
        version = int(match.group(2)) if match else None
        entries.append(entry(name, target, "public", instance.shape[0], version, origin=origin))
    return entries, skipped


def reconstructed_instances(params, out: Path) -> list[InstanceEntry]:
    entries = []
    for size in params.reconstructed_sizes:
        for version in params.reconstructed_versions:
            instance = dataset.reconstructed(size, version)
            target = save(instance, out / f"{instance.name}.mat", follow_links=False)
            entries.append(entry(instance.name, target, "reconstructed", size, version, dataset.PLACEMENT_SEED))
    return entries


def generated_instances(params, out: Path, taken: set[tuple[int, int | None]]) -> list[InstanceEntry]:
    entries = []
    for size in params.sizes:
        for version in params.versions:
            if params.except_public and (size, version) in taken:
                continue
            instance = generate(size, version, params.seed)
            target = save(instance, out / f"{instance.name}.mat", follow_links=False)
            entries.append(entry(instance.name, target, "generated", size, version, params.seed))
    return entries


def unique_labels(entries: list[InstanceEntry]) -> list[InstanceEntry]:
    out, seen = [], set()
    for e in entries:
        out.append(replace(e, label=f"{e.label} ({e.name})") if e.label in seen else e)
        seen.add(e.label)
    return out


def selected(entries: list[InstanceEntry], only: tuple[str, ...]) -> list[InstanceEntry]:
    """The instances of ``only``'s test cases (each marked ``studied`` or not: the others are their
    test case's training instances); the other files are removed again."""
    try:
        studied, kept = selection([(e.name, e.group, e.label) for e in entries], only)
    except InputError as error:
        raise error.at("params.yaml") from None
    for e in entries:
        if e.name not in kept:
            Path(e.file).unlink()
    return [replace(e, studied=e.name in studied) for e in entries if e.name in kept]


def build(params: StudyParams, out: Path = OUT) -> InstanceIndex:
    started = time.perf_counter()
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    try:
        public, skipped = public_instances(params.instances, out)
        reconstructed = reconstructed_instances(params.instances, out)
        taken = {(e.size, e.version) for e in public + reconstructed}
        entries = unique_labels(public + reconstructed + generated_instances(params.instances, out, taken))
        if not entries:
            raise InputError("no instance to study: every public file is missing and no size is generated")
        entries = selected(entries, params.only)
        index = InstanceIndex(tuple(entries), tuple(skipped), params.only, time.perf_counter() - started)
        index.write(out)
    except BaseException:  # refused, interrupted or failed: no half-written instance folder
        shutil.rmtree(out, ignore_errors=True)
        raise
    return index


def main(params: StudyParams, argv) -> None:
    index = build(params)
    for message in index.skipped:
        print(f"instances: {message}")
    for e in index.instances:
        rebuilt = " (rebuilt from the dataset's stream)" if e.rebuilt else ""
        role = "" if e.studied else "  (trains its test case's tuning only)"
        print(f"instances: {e.label:>10}  {e.source:<13} {e.file}{rebuilt}{role}")


if __name__ == "__main__":
    sys.exit(run_stage("instances", main))
