"""Bounded memory before work (issue 24, class 3): hostile params.yaml and .mat files are refused
from what they declare, before anything of their size is built or formatted."""

import math
import struct
import time
import zlib

import numpy as np
import pytest

from flyover.core.errors import InputError
from flyover.core.paramsfile import read_yaml
from tests.conftest import tiny_instance
from tests.pipeline.test_plan import ROOT

# 1 KB: nine levels of nine aliases each, 9**9 strings once expanded, all inside one setting's value
BOMB = (
    "[&a ["
    + ",".join(['"lol"'] * 9)
    + "], "
    + ", ".join(f"&{b} [" + ",".join([f"*{a}"] * 9) + "]" for a, b in zip("abcdefgh", "bcdefghi"))
    + "]"
)


@pytest.mark.parametrize("key", ["mode", "only"])
def test_an_alias_bomb_in_params_is_refused_at_once(tmp_path, key):
    """Defect 11: a 1 KB alias bomb in `mode:` or `only:` made `flyover plan` take 2.5 GB in 42 s
    (the error message formatted the expanded value)."""
    from flyover.pipeline.params import load

    lines = [line for line in (ROOT / "params.yaml").read_text().splitlines() if not line.startswith(f"{key}:")]
    params = tmp_path / "params.yaml"
    params.write_text("\n".join(lines) + f"\n{key}: {BOMB}\n")
    assert len(BOMB) < 1100
    began = time.perf_counter()
    with pytest.raises(InputError, match="expands to more than") as caught:
        load(params)
    assert time.perf_counter() - began < 5 and len(str(caught.value)) < 300


def test_a_recursive_anchor_is_refused(tmp_path):
    params = tmp_path / "params.yaml"
    params.write_text("profile: &p [1, *p]\n")
    with pytest.raises(InputError, match="alias inside itself"):
        read_yaml(params)


def test_a_huge_params_file_is_refused_before_it_is_parsed(tmp_path):
    params = tmp_path / "params.yaml"
    params.write_text("# " + "x" * 2_000_000 + "\n")
    with pytest.raises(InputError, match="larger than"):
        read_yaml(params)


def test_the_shipped_params_file_is_read():
    assert read_yaml(ROOT / "params.yaml")["profile"]


# -- .mat files: sizes from the headers, before any array is built --------------------------


def _element(mdtype: int, data: bytes) -> bytes:
    return struct.pack("<II", mdtype, len(data)) + data + b"\0" * (-len(data) % 8)


def compressed_header_only(name: str, dims: tuple[int, ...]) -> bytes:
    """A compressed (miCOMPRESSED) double matrix whose header declares ``dims`` and whose payload
    is missing: inflating it as declared would need prod(dims) * 8 bytes."""
    body = (
        _element(6, struct.pack("<II", 6, 0))  # array flags: a double
        + _element(5, struct.pack(f"<{len(dims)}i", *dims))
        + _element(1, name.encode())
        + struct.pack("<II", 9, math.prod(dims) * 8)  # the real part's tag, no data
    )
    packed = zlib.compress(struct.pack("<II", 14, len(body) + math.prod(dims) * 8) + body)
    return struct.pack("<II", 15, len(packed)) + packed


def valid_fields(**changes) -> dict:
    from flyover.instances.matfile import _fields_from_instance

    return {**_fields_from_instance(tiny_instance(3)), **changes}


def run(capsys, *argv) -> tuple[int, str]:
    from flyover.cli import main

    code = main([str(a) for a in argv])
    return code, capsys.readouterr().err


def test_a_compressed_grid_of_3000_by_3000_is_refused_from_its_header(tmp_path, capsys):
    """Defect 10: a 4.3 MB compressed file of a 3000x3000 grid took 9.6 GB and 33 s in
    `flyover instances info` (and "cut short or damaged" under a memory limit)."""
    import io

    import scipy.io

    buffer = io.BytesIO()
    fields = valid_fields(size_mat=np.array([[3000, 3000]]))
    del fields["risk_mat"]
    scipy.io.savemat(buffer, fields)
    file = tmp_path / "huge.mat"
    file.write_bytes(buffer.getvalue() + compressed_header_only("risk_mat", (9_000_000, 41)))
    code, err = run(capsys, "instances", "info", file)
    assert code == 2 and len(err.splitlines()) == 1
    assert "field risk_mat declares 9000000x41 values: more than the 41,000,000" in err and str(file) in err


def test_thirty_thousand_levels_are_refused_before_any_level_table(tmp_path, capsys):
    """Defect 10: a 24 KB file with 30,000 levels made `solve` build a levels x levels array (> 3 GB)."""
    import scipy.io

    levels = 30_000
    n = tiny_instance(3).n_cells
    file = tmp_path / "levels.mat"
    fields = valid_fields(rho=np.full((1, levels), 0.9), risk_mat=np.full((n, levels), 0.5))
    scipy.io.savemat(file, fields, do_compression=True)
    assert file.stat().st_size < 100_000
    code, err = run(capsys, "instances", "info", file)
    from flyover.instances.constants import DEFAULT

    assert code == 2 and len(err.splitlines()) == 1
    assert f"field rho declares 30,000 levels: at most {DEFAULT.max_levels():,}" in err


@pytest.mark.parametrize("value", [1e308, 5e-324])
def test_a_density_that_makes_the_energy_non_finite_is_refused_in_one_line(tmp_path, capsys, value):
    """Defect 16: rho = 1e308 at one level was accepted, numpy printed two overflow warnings and the
    exact front built on infinite densities was still marked exact."""
    import warnings

    import scipy.io

    rho = valid_fields()["rho"].copy()
    rho[0, 1] = value
    file = tmp_path / "dense.mat"
    scipy.io.savemat(file, valid_fields(rho=rho))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for command in (["instances", "info", file], ["exact", "--instance", file, "--out", tmp_path / "f.json"]):
            code, err = run(capsys, *command)
            assert code == 2 and len(err.splitlines()) == 1, err
            assert f"rho at level 2 is {value:.6g}" in err and "energy objective would not be finite" in err
    assert not (tmp_path / "f.json").exists()


def test_constants_that_overflow_are_named():
    from flyover.instances.constants import Constants
    from flyover.instances.limits import non_finite_objective

    rho = tiny_instance(3).rho
    assert non_finite_objective(rho, 16) is None
    assert "would not be finite" in non_finite_objective(rho, 16, Constants(mass_kg=1e300))
    assert "would overflow" in non_finite_objective(np.full(41, 1e-300), 10**300)
