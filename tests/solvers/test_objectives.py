"""The objectives of SPEC §3 against hand computation and against the independent vectors."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flyover.instances import load
from flyover.instances.constants import DEFAULT, Constants
from flyover.solvers.objectives import Objectives, violations
from flyover.solvers.paths import FlightPath, path_from_json
from tests.conftest import public_file, tiny_instance, vectors


def hover(rho_ratio, c: Constants = DEFAULT):
    return (c.mass_kg * c.g) ** 1.5 / math.sqrt(2 * c.rho0 * rho_ratio * c.disc_area_m2 * c.rotors)


def hand_step(inst, rc_from, k_from, rc_to, k_to):
    """SPEC §3 for one step, written out with scalars only (0-based levels)."""
    d = 5.0 * math.hypot(rc_to[0] - rc_from[0], rc_to[1] - rc_from[1])
    h_from, h_to = 5.0 * (k_from + 1), 5.0 * (k_to + 1)
    climb = h_to - h_from
    dist = math.sqrt(d * d + climb * climb)
    rho_bar = (inst.rho[k_from] + inst.rho[k_to]) / 2
    energy = hover(rho_bar) * dist / 10.0 + 3.0 * 9.81 * max(climb, 0.0)
    c = inst.cell(*rc_from)
    lo, hi = sorted((k_from, k_to))
    risk = max(inst.risk[c, phi] for phi in range(lo, hi + 1))
    return np.array([dist, energy, risk])


@pytest.mark.parametrize("name", ["TestCase1_1", "TestCase2_1"])
def test_evaluator_matches_independent_vectors(name):
    inst = load(public_file(name))
    ref = vectors(name)
    paths = [path_from_json(p, inst)[0] for p in ref["paths"]]
    expected = np.array([[p["length"], p["energy"], p["risk"]] for p in ref["paths"]])
    assert all(violations(inst, p) == [] for p in paths)
    np.testing.assert_allclose(Objectives(inst).evaluate(paths), expected, rtol=1e-9, atol=0)


def test_two_and_three_step_paths_by_hand():
    inst = tiny_instance(3, rows=5, cols=5, levels=6, obstacle_share=0.0)
    obj = Objectives(inst)
    r0, c0 = inst.start
    e = inst.east
    # climb east, then a diagonal with descent, then a straight north step holding level
    rcs = [(r0, c0), (r0, c0 + e), (r0 + (1 if r0 < 4 else -1), c0 + 2 * e)]
    rcs.append((rcs[-1][0] + (1 if rcs[-1][0] < 4 else -1), rcs[-1][1]))
    ks = [0, 4, 2, 2]
    expected = sum(hand_step(inst, rcs[t], ks[t], rcs[t + 1], ks[t + 1]) for t in range(3))
    cells = [inst.cell(*rc) for rc in rcs]
    np.testing.assert_allclose(obj.evaluate(FlightPath(cells, ks)), expected, rtol=1e-12)
    two = sum(hand_step(inst, rcs[t], ks[t], rcs[t + 1], ks[t + 1]) for t in range(2))
    np.testing.assert_allclose(obj.evaluate(FlightPath(cells[:3], ks[:3])), two, rtol=1e-12)
    # a 5 m climb at 5 m horizontal: length 5*sqrt(2) exactly
    assert obj.evaluate(FlightPath(cells[:2], [0, 1]))[0] == pytest.approx(5 * math.sqrt(2), rel=1e-15)


def test_constants_are_overridable():
    inst = tiny_instance(1)
    walk = FlightPath([inst.start_cell, inst.cell(inst.start[0], inst.start[1] + inst.east)], [0, 3])
    base = Objectives(inst).evaluate(walk)
    heavy = Objectives(inst, Constants(mass_kg=6.0)).evaluate(walk)
    assert heavy[0] == base[0] and heavy[2] == base[2] and heavy[1] > base[1]


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), data=st.data())
def test_objectives_are_the_sum_of_steps(seed, data):
    inst = tiny_instance(seed, rows=6, cols=6, levels=8, obstacle_share=0.0)
    obj = Objectives(inst)
    m = data.draw(st.integers(2, 12))
    rows = [inst.start[0]]
    cols = [inst.start[1]]
    for _ in range(m - 1):
        rows.append(min(5, max(0, rows[-1] + data.draw(st.integers(-1, 1)))))
        cols.append(min(5, cols[-1] + data.draw(st.integers(0, 1))))
    levels = data.draw(st.lists(st.integers(0, 7), min_size=m, max_size=m))
    cells = inst.cell(np.array(rows), np.array(cols))
    steps = sum(
        hand_step(inst, (rows[t], cols[t]), levels[t], (rows[t + 1], cols[t + 1]), levels[t + 1]) for t in range(m - 1)
    )
    np.testing.assert_allclose(obj.evaluate(FlightPath(cells, levels)), steps, rtol=1e-12)
