"""The published dataset rebuilt: TestCase1_1..TestCase2_4, and T3-T5 reconstructed.

A published file is the generator's replay of the dataset's random stream (obstacles, ceilings,
risks; ``generate(..., source="dataset")``) with the facts the stream does not hold, committed in
``instances.published`` (start, goal, start altitude, the exact ``rho`` row). The rebuilt
``Instance`` equals the one loaded from the published file, field for field. The file's derived
neighbour lists (``NonUsedIDX``, ``neighbour_set``, ``Correct_neighborh``), which the loader does not
read, are written in the writer's own order, not the published files'.

The 150x150 to 250x250 files were never published. ``reconstructed(size, version)`` gives the
dataset's stream for them with start and goal placed by the rule fitted to the eight public
files (``instances.generator.place_for_version``); their names end in ``_reconstructed``.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from flyover.core.errors import InputError
from flyover.instances.generator import PAPER_SIZES, PAPER_VERSIONS, generate
from flyover.instances.matfile import save
from flyover.instances.model import Instance, unused_columns
from flyover.instances.published import PUBLISHED, PUBLISHED_RHO_HEX

RECONSTRUCTED_SUFFIX = "_reconstructed"
PUBLISHED_SIZES = tuple(sorted({fact.size for fact in PUBLISHED.values()}))
RECONSTRUCTED_SIZES = tuple(n for n in PAPER_SIZES if n not in PUBLISHED_SIZES)
PLACEMENT_SEED = 0  # the seed of the reconstructed files' start/goal draw: one fixed dataset


def published_rho() -> np.ndarray:
    return np.array([float.fromhex(h) for h in PUBLISHED_RHO_HEX])


def test_case_name(size: int, version: int) -> str:
    """The dataset's file name: ``TestCase{t}_{v}`` with T1 = 50x50, ... T5 = 250x250."""
    return f"TestCase{PAPER_SIZES.index(size) + 1}_{version}"


def rebuild(name: str) -> Instance:
    """The published file ``name`` (e.g. ``"TestCase1_1"``) from the stream and its facts."""
    if name not in PUBLISHED:
        raise InputError(f"{name} is not a published dataset file (those are {', '.join(PUBLISHED)})")
    fact = PUBLISHED[name]
    fields = generate(fact.size, fact.version, source="dataset")
    start = (fact.start[0] - 1, fact.start[1] - 1)
    goal = (fact.goal[0] - 1, fact.goal[1] - 1)
    return replace(
        fields,
        name=name,
        rho=published_rho(),
        start=start,
        goal=goal,
        start_level=fact.start_altitude - 1,
        unused=unused_columns(fields.shape, start, goal),
    )


def reconstructed(size: int, version: int) -> Instance:
    """Test case (size, version) of the unpublished sizes: the stream's fields, start and goal by
    the fitted rule, the published ``rho`` row and start altitude."""
    if size not in RECONSTRUCTED_SIZES or version not in PAPER_VERSIONS:
        raise InputError(
            f"reconstructed test cases are sizes {RECONSTRUCTED_SIZES} and versions "
            f"{PAPER_VERSIONS}, not {size} version {version}"
        )
    instance = generate(size, version, PLACEMENT_SEED, source="dataset")
    return replace(instance, name=reconstructed_name(size, version), rho=published_rho())


def reconstructed_name(size: int, version: int) -> str:
    return test_case_name(size, version) + RECONSTRUCTED_SUFFIX


def is_reconstructed(name: str) -> bool:
    return name.endswith(RECONSTRUCTED_SUFFIX)


def dataset(with_reconstructed: bool = False) -> list[str]:
    """File stems in the dataset's order: the published ones, then the reconstructed ones."""
    names = list(PUBLISHED)
    if with_reconstructed:
        names += [reconstructed_name(n, v) for n in RECONSTRUCTED_SIZES for v in PAPER_VERSIONS]
    return names


def build(name: str) -> Instance:
    """A published or reconstructed file by its stem."""
    if is_reconstructed(name):
        for size in RECONSTRUCTED_SIZES:
            for version in PAPER_VERSIONS:
                if reconstructed_name(size, version) == name:
                    return reconstructed(size, version)
        raise InputError(f"{name} is not a reconstructed test case")
    return rebuild(name)


def write(out: Path, names) -> list[Path]:
    """Write each named file as ``out/<name>.mat`` (atomically, one by one); a symbolic link
    planted in ``out`` under one of those names is replaced by the file, its target left alone."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    return [save(build(name), out / f"{name}.mat", follow_links=False) for name in names]
