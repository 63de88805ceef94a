"""Test cases of every size, drawn by the dataset's own model (SPEC §5).

The public files were studied field by field (docs/instances.md). Their obstacles, ceilings and
risks follow one simple model, and the files come from one continuous MATLAB random stream:
TestCase1_1 starts at MATLAB's default state (Mersenne Twister, seed 5489) and each file takes
``(L + 4) * n**2`` uniform numbers, in this order, every array filled column-major like MATLAB's
``rand(cells, ...)``:

1. ``risk_mat = rand(cells, L)``;
2. an obstacle top level per cell, ``randi([3, L])``;
3. whether the cell holds an obstacle, ``rand > 0.5`` (otherwise its level is 1);
4. whether the cell's ceiling is raised, ``rand > 0.5`` (otherwise the ceiling is the obstacle
   level: a free cell may then be flown at level 1 only, an obstacle only at its top);
5. a raised ceiling, ``randi([17, L])``, lifted to the obstacle level where it is lower.

``source="dataset"`` replays that stream (numpy's legacy ``RandomState`` is bit-identical to
MATLAB's ``rand`` for the same Mersenne Twister seed) and so gives the public files' fields
exactly — and, if the dataset's script went on in the same order, those of the files that could
not be brought here. Start and goal are not drawn from that stream (they look chosen by hand:
near opposite corners); both sources place them with a model fitted to the public points, and
``source="dataset"`` also follows the dataset's rule for the corners: the version fixes the start
corner (``DATASET_START_CORNER``; docs/instances.md).
``source="numpy"`` (the default) draws the same model from a numpy ``Generator`` seeded by
(seed, grid, levels, version), for any grid size and level count.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from flyover.core.errors import InputError
from flyover.instances.constants import DEFAULT, air_density_ratio
from flyover.instances.model import Instance, unused_columns

PAPER_SIZES = (50, 100, 150, 200, 250)  # test cases T1..T5 are n x n
PAPER_VERSIONS = (1, 2, 3, 4)
PAPER_LEVELS = 41
SOURCES = ("numpy", "dataset")
MATLAB_DEFAULT_SEED = 5489  # MATLAB's rng('default') Mersenne Twister state
MAX_SIDE = 1000  # cells along a grid side (the paper's largest is 250)
MAX_RISK_VALUES = MAX_SIDE * MAX_SIDE * PAPER_LEVELS  # cells x levels of the risk table (328 MB)


@dataclass(frozen=True)
class Model:
    """The generating model; the defaults are the values read off the public files."""

    obstacle_share: float = 0.5  # P(a cell holds an obstacle)
    obstacle_low: int = 3  # obstacle top levels are uniform on obstacle_low..L (for L = 41)
    raised_share: float = 0.5  # P(a cell's ceiling is raised above its obstacle level)
    raised_low: int = 17  # raised ceilings are uniform on raised_low..L (for L = 41)
    corner_band: float = 1.9  # start/goal lie within ceil(corner_band * sqrt(side)) of an edge
    start_level: int = 1  # 1-based, as StartAltitude

    def level_ranges(self, levels: int) -> tuple[int, int]:
        """1-based lowest obstacle level and lowest raised ceiling for ``levels`` levels: the
        dataset's values at 41 levels, scaled in proportion for other counts (at least 2)."""

        def scaled(low):
            return min(levels, max(2, round(low * levels / PAPER_LEVELS)))

        return scaled(self.obstacle_low), scaled(self.raised_low)


DATASET_MODEL = Model()


@dataclass(frozen=True)
class Fields:
    """The per-cell arrays of a test case, 0-based levels."""

    obstacle: np.ndarray  # (cells,)
    ceiling: np.ndarray  # (cells,)
    risk: np.ndarray  # (cells, levels)


# -- the public interface -------------------------------------------------------------------


def generate(
    size,
    version: int = 1,
    seed: int = 0,
    *,
    levels: int = PAPER_LEVELS,
    source: str = "numpy",
    model: Model = DATASET_MODEL,
) -> Instance:
    """One test case. ``size`` is n (an n x n grid) or (rows, cols). The same arguments give
    the identical instance. Bad arguments raise :class:`InputError`."""
    shape = _shape(size)
    _check_arguments(shape, version, seed, levels, source, model)
    fields_seed, placement_seed = np.random.SeedSequence([seed, shape[0], shape[1], levels, version]).spawn(2)
    if source == "dataset":
        uniform = _dataset_stream(shape[0], version)
    else:
        uniform = np.random.default_rng(fields_seed).random
    fields = draw_fields(uniform, shape[0] * shape[1], levels, model)
    placement_rng = np.random.default_rng(placement_seed)
    if source == "dataset":
        start, goal = place_for_version(placement_rng, shape, version, model.corner_band)
    else:
        start, goal = place_start_goal(placement_rng, shape, model.corner_band)
    return Instance(
        name=instance_name(shape, levels, version, seed, source),
        shape=shape,
        obstacle=fields.obstacle,
        ceiling=fields.ceiling,
        risk=fields.risk,
        rho=air_density_ratio(DEFAULT.altitudes(levels)),
        start=start,
        goal=goal,
        start_level=model.start_level - 1,
        unused=unused_columns(shape, start, goal),
    )


def paper_suite(seed: int = 0, source: str = "numpy") -> dict[str, Instance]:
    """All 20 test cases of the paper's sizes, keyed ``T{t}_{v}`` (T1 = 50 x 50, ... T5 = 250)."""
    return {
        f"T{t}_{v}": generate(n, v, seed, source=source)
        for t, n in enumerate(PAPER_SIZES, start=1)
        for v in PAPER_VERSIONS
    }


def instance_name(shape, levels, version, seed, source) -> str:
    rows, cols = shape
    grid = f"{rows}" if rows == cols else f"{rows}x{cols}"
    depth = "" if levels == PAPER_LEVELS else f"L{levels}"
    prefix = "dataset" if source == "dataset" else "gen"
    return f"{prefix}{grid}{depth}_v{version}_s{seed}"


# -- drawing the fields ---------------------------------------------------------------------


def _randi(u: np.ndarray, low: int, high: int) -> np.ndarray:
    """MATLAB's randi([low, high]) from uniforms in [0, 1): one uniform per integer."""
    return low + np.floor(u * (high - low + 1)).astype(np.int64)


def draw_fields(
    uniform: Callable[[int], np.ndarray], n_cells: int, levels: int, model: Model = DATASET_MODEL
) -> Fields:
    """Obstacles, ceilings and risks from a source of uniforms, in the dataset's draw order."""
    obstacle_low, raised_low = model.level_ranges(levels)
    risk = uniform(n_cells * levels).reshape(levels, n_cells).T  # rand(cells, L), column-major
    top = _randi(uniform(n_cells), obstacle_low, levels)
    has_obstacle = uniform(n_cells) > 1.0 - model.obstacle_share
    obstacle = np.where(has_obstacle, top, 1)
    raised = uniform(n_cells) > 1.0 - model.raised_share
    raised_ceiling = _randi(uniform(n_cells), raised_low, levels)
    ceiling = np.where(raised, np.maximum(raised_ceiling, obstacle), obstacle)
    return Fields(obstacle=obstacle - 1, ceiling=ceiling - 1, risk=np.ascontiguousarray(risk))


def _stream_offset(size: int, version: int) -> int:
    """Uniforms the dataset's script drew before test case (size, version): T1 v1..v4, T2 v1..v4..."""
    before = [(n, v) for n in PAPER_SIZES for v in PAPER_VERSIONS]
    index = before.index((size, version))
    return sum((PAPER_LEVELS + 4) * n * n for n, _ in before[:index])


def _dataset_stream(size: int, version: int) -> Callable[[int], np.ndarray]:
    state = np.random.RandomState(MATLAB_DEFAULT_SEED)
    skip, chunk = _stream_offset(size, version), 1 << 22
    while skip > 0:  # the Mersenne Twister has no cheap arbitrary jump; discard in chunks
        state.random_sample(min(skip, chunk))
        skip -= chunk
    return state.random_sample


# -- start and goal -------------------------------------------------------------------------


def edge_band(side: int, corner_band: float) -> int:
    """How far (in cells, 1-based) from an edge start and goal may lie on an axis of ``side``
    cells; at most half the axis, so the two ends never share a coordinate band."""
    return max(1, min(math.ceil(corner_band * math.sqrt(side)), side // 2))


def place_start_goal(
    rng: np.random.Generator, shape: tuple[int, int], corner_band: float
) -> tuple[tuple[int, int], tuple[int, int]]:
    """Start near a random corner, goal near the opposite one (0-based (row, col) each)."""
    ends = []
    for side in shape:
        start_low = bool(rng.integers(2))
        band = edge_band(side, corner_band)
        offsets = rng.integers(0, band, size=2)  # 0-based distance from the edge
        start = offsets[0] if start_low else side - 1 - offsets[0]
        goal = side - 1 - offsets[1] if start_low else offsets[1]
        ends.append((int(start), int(goal)))
    (start_row, goal_row), (start_col, goal_col) = ends
    return (start_row, start_col), (goal_row, goal_col)


# Where the dataset puts the start, per version: (near the first row?, near the first column?).
# All eight public files follow it, T1 and T2 alike (docs/instances.md); the goal is opposite.
DATASET_START_CORNER = {1: (True, False), 2: (True, True), 3: (False, False), 4: (False, True)}


def place_for_version(
    rng: np.random.Generator, shape: tuple[int, int], version: int, corner_band: float
) -> tuple[tuple[int, int], tuple[int, int]]:
    """Start near the version's corner (``DATASET_START_CORNER``), goal near the opposite one,
    each a uniform 1..band cells from its edges as in :func:`place_start_goal`."""
    ends = []
    for side, start_low in zip(shape, DATASET_START_CORNER[version]):
        offsets = rng.integers(0, edge_band(side, corner_band), size=2)
        start = offsets[0] if start_low else side - 1 - offsets[0]
        goal = side - 1 - offsets[1] if start_low else offsets[1]
        ends.append((int(start), int(goal)))
    (start_row, goal_row), (start_col, goal_col) = ends
    return (start_row, start_col), (goal_row, goal_col)


# -- argument checks ------------------------------------------------------------------------


def check_generate(
    size,
    version: int = 1,
    seed: int = 0,
    *,
    levels: int = PAPER_LEVELS,
    source: str = "numpy",
    model: Model = DATASET_MODEL,
) -> None:
    """What ``generate`` would refuse, refused without drawing anything (one-line InputError)."""
    _check_arguments(_shape(size), version, seed, levels, source, model)


def _shape(size) -> tuple[int, int]:
    try:
        rows, cols = (size, size) if np.isscalar(size) else tuple(size)
        if int(rows) != rows or int(cols) != cols:
            raise ValueError
    except (TypeError, ValueError):
        raise InputError(f"grid size must be n or (rows, cols) of whole numbers, got {size!r}") from None
    return int(rows), int(cols)


def _check_arguments(shape, version, seed, levels, source, model):
    rows, cols = shape
    if rows < 1 or cols < 1 or rows * cols < 2:
        raise InputError(f"grid {rows}x{cols} must have positive sides and at least 2 cells")
    if max(rows, cols) > MAX_SIDE:
        raise InputError(f"grid {rows}x{cols} is too large: a side may have at most {MAX_SIDE} cells")
    if int(levels) != levels or not 2 <= levels <= DEFAULT.max_levels():
        raise InputError(
            f"levels must be a whole number from 2 to {DEFAULT.max_levels()} "
            f"(above that the top level has no air), got {levels}"
        )
    if rows * cols * levels > MAX_RISK_VALUES:
        raise InputError(
            f"{rows}x{cols} cells at {levels} levels is too large: the risk table may "
            f"hold at most {MAX_RISK_VALUES} values"
        )
    if int(version) != version or version < 1:
        raise InputError(f"version must be a whole number >= 1, got {version}")
    if int(seed) != seed or seed < 0:
        raise InputError(f"seed must be a whole number >= 0, got {seed}")
    if source not in SOURCES:
        raise InputError(f"source must be one of {', '.join(SOURCES)}, got {source!r}")
    if not 1 <= model.start_level <= levels:
        raise InputError(f"start level {model.start_level} is outside 1..{levels}")
    if source == "dataset":
        if rows != cols or rows not in PAPER_SIZES or version not in PAPER_VERSIONS:
            raise InputError(
                f"the dataset stream holds only sizes {PAPER_SIZES} and versions "
                f"{PAPER_VERSIONS}, not {rows}x{cols} version {version}"
            )
        if levels != PAPER_LEVELS or model != DATASET_MODEL:
            raise InputError(f"the dataset stream needs {PAPER_LEVELS} levels and the dataset's model")
