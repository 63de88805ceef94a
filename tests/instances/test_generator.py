"""The generator against the public files: exact replay of their stream, statistics per size,
determinism, reachability on tiny grids checked by brute force."""

from collections import deque
from dataclasses import replace

import numpy as np
import pytest
from scipy.stats import chi2_contingency

from flyover.instances import InputError, load
from flyover.instances.generator import (
    DATASET_MODEL,
    PAPER_SIZES,
    PAPER_VERSIONS,
    Model,
    edge_band,
    generate,
    paper_suite,
    place_start_goal,
)
from flyover.instances.stats import instance_stats, scalars
from tests.conftest import public_file, public_files

SIZE_OF = {1: 50, 2: 100}


# -- the dataset's own stream ----------------------------------------------------------------


@pytest.mark.parametrize("test_case, version", [(1, 1), (1, 2), (1, 3), (2, 1), (2, 2), (2, 3)])
def test_dataset_stream_reproduces_the_public_fields(test_case, version):
    public = load(public_file(f"TestCase{test_case}_{version}"))
    replay = generate(SIZE_OF[test_case], version, source="dataset")
    for field in ("obstacle", "ceiling", "risk"):
        np.testing.assert_array_equal(getattr(replay, field), getattr(public, field), err_msg=field)


def test_dataset_stream_reaches_every_paper_case():
    last = generate(PAPER_SIZES[-1], PAPER_VERSIONS[-1], source="dataset")
    assert last.shape == (250, 250) and last.n_levels == 41


# -- statistics against the public files, per size ------------------------------------------

# Absolute tolerances on the mean over versions. The public mean over 3 files has a sampling
# standard deviation of about 0.006 for shares, 0.2 levels for level means, 1.5 cells for the
# mean edge offset (T2); the tolerances are 3-5 of those.
TOLERANCE = {
    "obstacle_share": 0.03,
    "obstacle_level_mean": 1.0,
    "ceiling_equals_obstacle": 0.03,
    "ceiling_equals_obstacle_obstacles": 0.03,
    "free_ground_only": 0.04,
    "raised_ceiling_mean": 1.0,
    "risk_mean": 0.005,
    "risk_std": 0.005,
    "risk_q10": 0.01,
    "risk_q50": 0.01,
    "risk_q90": 0.01,
    "risk_level_mean_min": 0.02,
    "risk_level_mean_max": 0.02,
}
HISTOGRAMS = ("obstacle_hist", "ceiling_obstacle_hist", "ceiling_free_hist")


def mean_of(stats, key):
    return float(np.mean([scalars(s)[key] for s in stats]))


def histogram_p(public, generated, hist):
    table = np.array([np.sum([getattr(s, hist) for s in group], axis=0) for group in (public, generated)])
    return chi2_contingency(table[:, table.sum(axis=0) > 0])[1]


def placement_problems(public, size, model):
    """Public start/goal against the placement model: inside its bands, mean offset and
    straight-line distance close to the model's (from 4,000 draws)."""
    band = edge_band(size, model.corner_band)
    offsets = np.array([s.placement.edge_offsets for s in public]).ravel()
    rng = np.random.default_rng(0)
    draws = [place_start_goal(rng, (size, size), model.corner_band) for _ in range(4000)]
    model_distance = np.mean([np.hypot(s[0] - g[0], s[1] - g[1]) / size for s, g in draws])
    problems = []
    if offsets.max() > band:
        problems.append(f"a public start/goal lies {offsets.max()} cells from an edge, band {band}")
    if abs(offsets.mean() - (band + 1) / 2) > 3.0:
        problems.append(f"mean edge offset {offsets.mean():.2f} vs model {(band + 1) / 2:.2f}")
    public_distance = mean_of(public, "distance")
    if abs(public_distance - model_distance) > 0.15:
        problems.append(f"distance / n {public_distance:.3f} vs model {model_distance:.3f}")
    return problems


def fit_problems(public, generated, size, model):
    problems = [
        f"{key}: public {mean_of(public, key):.4f} generated {mean_of(generated, key):.4f}"
        for key, tol in TOLERANCE.items()
        if abs(mean_of(public, key) - mean_of(generated, key)) > tol
    ]
    problems += [
        f"{hist}: chi-square p = {p:.2g}" for hist in HISTOGRAMS if (p := histogram_p(public, generated, hist)) < 1e-3
    ]
    return problems + placement_problems(public, size, model)


def public_stats(test_case):
    return [instance_stats(load(f)) for f in public_files(test_case)]


def generated_stats(size, model=DATASET_MODEL, seed=11):
    return [instance_stats(generate(size, v, s, model=model)) for v in PAPER_VERSIONS for s in (seed, seed + 1)]


@pytest.mark.parametrize("test_case", [1, 2])
def test_generator_statistics_match_the_public_files(test_case):
    size = SIZE_OF[test_case]
    assert fit_problems(public_stats(test_case), generated_stats(size), size, DATASET_MODEL) == []


@pytest.mark.parametrize(
    "wrong",
    [
        Model(obstacle_share=0.4),
        Model(obstacle_low=2),
        Model(raised_low=12),
        Model(raised_share=0.6),
        Model(corner_band=4.0),
    ],
    ids=["share", "obstacle_low", "raised_low", "raised_share", "band"],
)
def test_the_fit_check_rejects_a_wrong_model(wrong):
    assert fit_problems(public_stats(1), generated_stats(50, wrong), 50, wrong) != []


# -- determinism, versions, sizes -------------------------------------------------------------


def test_same_arguments_same_instance():
    np.random.seed(1)
    first = generate(50, 2, 9)
    np.random.seed(2)  # the global numpy state plays no part
    assert generate(50, 2, 9) == first
    assert generate((4, 7), 3, 1, levels=5) == generate((4, 7), 3, 1, levels=5)


def test_versions_and_seeds_differ():
    base = generate(100, 1, 0)
    for other in (generate(100, 2, 0), generate(100, 1, 1)):
        assert not np.array_equal(base.obstacle, other.obstacle)
        assert not np.array_equal(base.risk, other.risk)
    versions = [generate(100, v, 0) for v in PAPER_VERSIONS]
    assert len({int((v.obstacle > 0).sum()) for v in versions}) == 4  # obstacle counts differ
    assert len({(v.start, v.goal) for v in versions}) == 4


def test_every_paper_size_and_version():
    suite = paper_suite(seed=3)
    assert len(suite) == 20 and len({inst.name for inst in suite.values()}) == 20
    for key, inst in suite.items():
        t, v = (int(x) for x in key[1:].split("_"))
        n = PAPER_SIZES[t - 1]
        assert inst.shape == (n, n) and inst.n_levels == 41 and inst.start_level == 0
        assert abs(float((inst.obstacle > 0).mean()) - 0.5) < 0.05
        assert inst.goal_reachable()


def test_start_and_goal_near_opposite_corners():
    band = edge_band(200, DATASET_MODEL.corner_band)
    rng = np.random.default_rng(1)
    ends = [place_start_goal(rng, (200, 200), DATASET_MODEL.corner_band) for _ in range(500)]
    ends += [(inst.start, inst.goal) for inst in (generate(200, v, 4) for v in PAPER_VERSIONS)]
    corners = set()
    for start, goal in ends:
        for a, b in zip(start, goal):
            low, high = sorted((a, b))
            assert low < band and high >= 200 - band  # one end near each edge, on both axes
        corners.add((start[0] < band, start[1] < band))
    assert len(corners) == 4  # the start is near any of the four corners


def reachable_by_search(inst) -> bool:
    """Breadth-first search over cells by the 5 moves, written independently of the model."""
    rows, cols = inst.shape
    east = 1 if inst.goal[1] >= inst.start[1] else -1
    lo, hi = sorted((inst.start[1], inst.goal[1]))
    seen, queue = {inst.start}, deque([inst.start])
    while queue:
        r, c = queue.popleft()
        if (r, c) == inst.goal:
            return True
        for dr, dc in ((-1, 0), (1, 0), (0, east), (-1, east), (1, east)):
            nr, nc = r + dr, c + dc
            if 0 <= nr < rows and lo <= nc <= hi and (nr, nc) not in seen:
                cell = nr + rows * nc
                if inst.obstacle[cell] <= inst.ceiling[cell]:
                    seen.add((nr, nc))
                    queue.append((nr, nc))
    return False


def test_tiny_grids_are_valid_and_reachable():
    rng = np.random.default_rng(5)
    for i in range(300):
        rows, cols = int(rng.integers(1, 7)), int(rng.integers(1, 7))
        if rows * cols < 2:
            continue
        inst = generate((rows, cols), 1 + i % 3, i, levels=int(rng.integers(2, 6)))
        assert inst.start != inst.goal and not inst.unused[inst.start_cell] and not inst.unused[inst.goal_cell]
        assert np.all(inst.obstacle <= inst.ceiling) and np.all((inst.risk >= 0) & (inst.risk < 1))
        assert reachable_by_search(inst) and inst.goal_reachable()


def test_level_ranges_scale_with_the_level_count():
    assert DATASET_MODEL.level_ranges(41) == (3, 17)
    assert DATASET_MODEL.level_ranges(82) == (6, 34)
    assert DATASET_MODEL.level_ranges(3) == (2, 2)
    inst = generate(30, 1, 0, levels=4)
    assert inst.obstacle.max() <= 3 and set(np.unique(inst.obstacle + 1)) <= {1, 2, 3, 4}


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(size=1), "at least 2 cells"),
        (dict(size=(0, 5)), "positive"),
        (dict(size="big"), "grid size"),
        (dict(size=10, levels=1), "levels"),
        (dict(size=10, version=0), "version"),
        (dict(size=10, seed=-1), "seed"),
        (dict(size=10, source="matlab"), "source"),
        (dict(size=60, source="dataset"), "dataset stream"),
        (dict(size=50, version=5, source="dataset"), "dataset stream"),
        (dict(size=50, levels=20, source="dataset"), "41 levels"),
        (dict(size=10, model=replace(DATASET_MODEL, start_level=50)), "start level"),
        (dict(size=(10, 100000)), "at most 1000 cells"),
        (dict(size=10, levels=8867), "from 2 to 8866"),
        (dict(size=1000, levels=100), "risk table"),
    ],
)
def test_bad_arguments(kwargs, message):
    with pytest.raises(InputError, match=message):
        generate(**kwargs)
