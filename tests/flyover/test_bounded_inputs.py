"""Bounded memory before work (issue 24, class 3): hostile params.yaml and .mat files are refused
from what they declare, before anything of their size is built or formatted."""

import time

import pytest

from flyover.errors import InputError
from flyover.paramsfile import read_yaml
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
