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
from pathlib import Path

from flyover.errors import InputError
from flyover.instances import dataset
from flyover.instances.generator import PAPER_SIZES, generate
from flyover.instances.matfile import load, save
from flyover.io import copy_file, write_json
from flyover.pipeline import layout
from flyover.pipeline.params import StudyParams, run_stage

OUT = layout.INSTANCES
PUBLIC_NAME = re.compile(r"TestCase(\d+)_(\d+)$")


def entry(name: str, file: Path, source: str, rows: int, version: int | None, seed=None, origin=None) -> dict:
    """``source``: public, reconstructed or generated; ``origin``: where a public file came from
    (copied from public_dir, or rebuilt from the dataset's stream)."""
    group, label = labels(rows, version, name)
    return {
        "name": name,
        "file": str(file),
        "label": label,
        "group": group,
        "source": source,
        "origin": origin,
        "size": rows,
        "version": version,
        "seed": seed,
    }


def labels(rows: int, version: int | None, name: str) -> tuple[str, str]:
    """Test case (``T1`` for 50x50, ... ``T5`` for 250x250, else ``12x12``) and the paper's label."""
    group = f"T{PAPER_SIZES.index(rows) + 1}" if rows in PAPER_SIZES else f"{rows}x{rows}"
    return group, (f"{group}-{version}" if version is not None else f"{group}-{name}")


def public_instances(params, out: Path) -> tuple[list[dict], list[str]]:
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


def reconstructed_instances(params, out: Path) -> list[dict]:
    entries = []
    for size in params.reconstructed_sizes:
        for version in params.reconstructed_versions:
            instance = dataset.reconstructed(size, version)
            target = save(instance, out / f"{instance.name}.mat", follow_links=False)
            entries.append(entry(instance.name, target, "reconstructed", size, version, dataset.PLACEMENT_SEED))
    return entries


def generated_instances(params, out: Path, taken: set[tuple[int, int]]) -> list[dict]:
    entries = []
    for size in params.sizes:
        for version in params.versions:
            if params.except_public and (size, version) in taken:
                continue
            instance = generate(size, version, params.seed)
            target = save(instance, out / f"{instance.name}.mat", follow_links=False)
            entries.append(entry(instance.name, target, "generated", size, version, params.seed))
    return entries


def unique_labels(entries: list[dict]) -> list[dict]:
    seen = set()
    for e in entries:
        if e["label"] in seen:
            e["label"] = f"{e['label']} ({e['name']})"
        seen.add(e["label"])
    return entries


def selected(entries: list[dict], only: tuple[str, ...], out: Path) -> list[dict]:
    """The instances of ``only``'s test cases (each marked ``studied`` or not: the others are their
    test case's training instances); the other files are removed again."""
    from flyover.pipeline.plan import select

    try:
        studied, kept = select([(e["name"], e["group"], e["label"]) for e in entries], only)
    except InputError as error:
        raise error.at("params.yaml") from None
    for e in entries:
        if e["name"] not in kept:
            Path(e["file"]).unlink()
    return [dict(e, studied=e["name"] in studied) for e in entries if e["name"] in kept]


def build(params: StudyParams, out: Path = OUT) -> dict:
    started = time.perf_counter()
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    try:
        public, skipped = public_instances(params.instances, out)
        reconstructed = reconstructed_instances(params.instances, out)
        taken = {(e["size"], e["version"]) for e in public + reconstructed}
        entries = unique_labels(public + reconstructed + generated_instances(params.instances, out, taken))
        if not entries:
            raise InputError("no instance to study: every public file is missing and no size is generated")
        entries = selected(entries, params.only, out)
        index = {
            "instances": entries,
            "skipped": skipped,
            "only": list(params.only) or "all",
            "seconds": time.perf_counter() - started,
        }
        write_json(out / "index.json", index)
    except BaseException:  # refused, interrupted or failed: no half-written instance folder
        shutil.rmtree(out, ignore_errors=True)
        raise
    return index


def main(params: StudyParams, argv) -> None:
    index = build(params)
    for message in index["skipped"]:
        print(f"instances: {message}")
    for e in index["instances"]:
        rebuilt = " (rebuilt from the dataset's stream)" if e["origin"] == "rebuilt" else ""
        role = "" if e["studied"] else "  (trains its test case's tuning only)"
        print(f"instances: {e['label']:>10}  {e['source']:<13} {e['file']}{rebuilt}{role}")


if __name__ == "__main__":
    sys.exit(run_stage("instances", main))
