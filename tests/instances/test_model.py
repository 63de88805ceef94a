"""The loader on the public files, the round trip, and the structure statistics by hand."""

import json
import math

import numpy as np
import pytest
import scipy.io

from flyover.instances import Instance, load, save
from flyover.instances.constants import DEFAULT, air_density_ratio
from flyover.instances.generator import Model, generate
from flyover.instances.model import unused_columns
from flyover.instances.stats import as_dict, instance_stats, scalars
from tests.conftest import PUBLIC_NAMES, public_file


def raw_fields(path):
    return scipy.io.loadmat(path)


# -- the loader on the public files ---------------------------------------------------------


@pytest.mark.parametrize("name", PUBLIC_NAMES)
def test_loader_reads_every_public_field(name):
    path = public_file(name)
    raw, inst = raw_fields(path), load(path)
    n = int(raw["size_mat"].ravel()[0])
    assert inst.shape == (n, n) and inst.n_levels == 41 and inst.name == name
    np.testing.assert_array_equal(inst.obstacle, raw["Vector_obs"].ravel().astype(int) - 1)
    np.testing.assert_array_equal(inst.ceiling, raw["Maxallowed_Altitude"].ravel().astype(int) - 1)
    np.testing.assert_array_equal(inst.risk, raw["risk_mat"])
    assert inst.start == tuple(raw["Start"].ravel().astype(int) - 1)
    assert inst.goal == tuple(raw["Goal"].ravel().astype(int) - 1)
    assert inst.start_level == 0  # StartAltitude 1 in every file
    # rho is eq. 2 at 5 m per level, up to the last bit of MATLAB's power function
    np.testing.assert_allclose(inst.rho, air_density_ratio(DEFAULT.altitudes(41)), rtol=1e-15, atol=0)
    # NonUsedIDX is exactly the columns outside the start-goal range
    np.testing.assert_array_equal(inst.unused, unused_columns(inst.shape, inst.start, inst.goal))
    assert inst.unused.sum() == raw["NonUsedIDX"].size
    assert inst.goal_reachable()


@pytest.mark.parametrize("name", ["TestCase1_1", "TestCase2_2"])
def test_neighbours_are_the_files_moves_without_unused_cells(name):
    path = public_file(name)
    raw, inst = raw_fields(path), load(path)
    listed = raw["Correct_neighborh"].ravel()
    for c in range(inst.n_cells):
        if inst.unused[c]:
            continue
        expected = {int(v) - 1 for v in np.ravel(listed[c])} - set(np.flatnonzero(inst.unused))
        assert {nxt for _, nxt in inst.neighbours(c)} == expected, c


# -- the round trip -------------------------------------------------------------------------


@pytest.mark.parametrize("name", PUBLIC_NAMES)
def test_round_trip_public(name, tmp_path):
    inst = load(public_file(name))
    again = load(save(inst, tmp_path / f"{name}.mat"))
    assert again == inst


@pytest.mark.parametrize(
    "size, levels, version, seed",
    [(50, 41, 1, 0), (100, 41, 4, 7), ((3, 9), 4, 2, 5), ((12, 5), 7, 1, 1), ((1, 6), 3, 1, 0)],
)
def test_round_trip_generated(size, levels, version, seed, tmp_path):
    inst = generate(size, version, seed, levels=levels)
    again = load(save(inst, tmp_path / f"{inst.name}.mat"))
    assert again == inst
    assert not any(p.name.startswith(".") for p in tmp_path.iterdir())  # no temporary left


def test_round_trip_detects_a_change(tmp_path):
    inst = generate((6, 6), 1, 3, levels=5)
    path = save(inst, tmp_path / f"{inst.name}.mat")
    fields = {k: v for k, v in raw_fields(path).items() if not k.startswith("__")}
    fields["risk_mat"] = fields["risk_mat"].copy()
    fields["risk_mat"][4, 2] = 0.25 if fields["risk_mat"][4, 2] != 0.25 else 0.5
    scipy.io.savemat(path, fields)
    assert load(path) != inst


# -- the statistics, by hand on a 3 x 4 grid ------------------------------------------------


def hand_instance():
    # cells are column-major: cell = row + 3 * col; 1-based levels in the comments
    obstacle = np.array([0, 2, 0, 0, 4, 0, 1, 0, 0, 0, 3, 0])  # obstacles at cells 1, 4, 6, 10
    ceiling = np.array([0, 2, 5, 3, 4, 0, 5, 0, 2, 0, 5, 4])
    risk = np.tile(np.array([0.0, 0.25, 0.5, 0.75, 1.0, 0.5]), (12, 1))
    start, goal = (0, 0), (2, 3)
    return Instance(
        name="hand",
        shape=(3, 4),
        obstacle=obstacle,
        ceiling=ceiling,
        risk=risk,
        rho=air_density_ratio(DEFAULT.altitudes(6)),
        start=start,
        goal=goal,
        start_level=0,
        unused=unused_columns((3, 4), start, goal),
    )


def test_statistics_by_hand():
    s = instance_stats(hand_instance())
    assert s.obstacle_share == 4 / 12
    assert s.obstacle_level.mean == pytest.approx((3 + 5 + 2 + 4) / 4)
    assert s.obstacle_hist == (0, 1, 1, 1, 1, 0)  # one obstacle each at levels 2, 3, 4, 5
    # obstacle cells 1, 4, 6, 10: ceilings (1-based) 3, 5, 6, 6 -> capped at cells 1 and 4
    assert s.ceiling_obstacle_hist == (0, 0, 1, 0, 1, 2)
    assert s.ceiling_equals_obstacle_obstacles == 2 / 4
    # free cells 0, 2, 3, 5, 7, 8, 9, 11: ceilings 1, 6, 4, 1, 1, 3, 1, 5 -> four at level 1
    assert s.ceiling_free_hist == (4, 0, 1, 1, 1, 1)
    assert s.free_ground_only == 4 / 8
    assert s.ceiling_equals_obstacle == (2 + 4) / 12
    assert s.raised_ceiling.mean == pytest.approx((6 + 6 + 6 + 4 + 3 + 5) / 6)
    assert s.risk.mean == pytest.approx(3.0 / 6)
    assert s.risk_level_mean_range == (0.0, 1.0)
    assert s.used_column_share == 1.0
    p = s.placement
    assert (p.start, p.goal) == ((1, 1), (3, 4))
    assert (p.row_span, p.col_span) == (2 / 3, 3 / 4)
    assert p.distance == pytest.approx(math.hypot(2 / 3, 3 / 4))
    assert p.edge_offsets == (1, 1, 1, 1)
    flat = scalars(s)
    assert flat["obstacle_share"] == s.obstacle_share and flat["risk_q50"] == pytest.approx(0.5)
    assert all(isinstance(v, float) for v in flat.values())


def test_statistics_of_a_grid_without_obstacles_are_valid_json():
    inst = generate((2, 3), 1, 0, levels=3, model=Model(obstacle_share=0.0))
    s = instance_stats(inst)
    assert s.obstacle_share == 0.0 and math.isnan(s.obstacle_level.mean)
    text = json.dumps(as_dict(s), allow_nan=False)
    assert json.loads(text)["obstacle_level"]["mean"] is None
