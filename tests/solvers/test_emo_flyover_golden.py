"""``--operators flyover`` writes byte for byte what it wrote before its operators' Python was
moved into kernels (commit 960403b, the commands below: a generated 40x40 instance with 8 levels,
whose paths are longer than the altitude mutation's stretch, 2,000 evaluations, seed 5); and the
kernels that replaced numpy calls give what those calls gave."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

from flyover.cli import main
from flyover.instances.generator import generate
from flyover.instances.matfile import save
from flyover.solvers.emo.kernels import shared_cells

DIGESTS = {
    "nsga2": "3be62f59fd4aed3e91fd143f19de020cc663e6a08a6996f7d9d228b0e713ccf4",
    "nsga3": "03f4060aa23609ed84bd4404353108dbf5efcf70aadfa0f6ebf9a4b47eda8dc8",
    "spea2": "7f982cb9a439f106bf7d738b1fc165192cb1c2670a70e15facb778cc917578b3",
}


@pytest.fixture(scope="module")
def instance_file(tmp_path_factory):
    return save(generate(40, 1, 7, levels=8), tmp_path_factory.mktemp("golden") / "golden40.mat")


@pytest.mark.parametrize("algorithm", sorted(DIGESTS))
def test_flyover_operators_write_the_same_bytes_as_before(instance_file, tmp_path, algorithm):
    out = tmp_path / "front.json"
    args = ["solve", "--instance", str(instance_file), "--algorithm", algorithm, "--evaluations", "2000"]
    args += ["--seed", "5", "--operators", "flyover", "--no-timing", "--quiet", "--out", str(out)]
    assert main(args) in (0, None)
    assert hashlib.sha256(out.read_bytes()).hexdigest() == DIGESTS[algorithm]


@pytest.mark.parametrize("seed", range(30))
def test_shared_cells_are_intersect1d_in_the_first_paths_order(seed):
    rng = np.random.default_rng(seed)
    a = rng.permutation(60)[: rng.integers(0, 40)]
    b = rng.permutation(60)[: rng.integers(0, 40)]
    _, in_a, in_b = np.intersect1d(a, b, assume_unique=True, return_indices=True)
    order = np.argsort(in_a)
    got_a, got_b = shared_cells(a, b)
    assert np.array_equal(got_a, in_a[order]) and np.array_equal(got_b, in_b[order])
