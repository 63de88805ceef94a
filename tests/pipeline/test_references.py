"""The published reference fronts (references/): every one verifies with rho >= 0.99, its rho is
what moocore gives from the exported sets, the exact ones are the independent fronts, damage of
every kind is refused in one line, no feasible path beats a lower-bound set, and the reference
stage takes them."""

from __future__ import annotations

import copy
import gzip
import json
import shutil
import subprocess
import sys
from pathlib import Path

import moocore
import numpy as np
import pytest
import yaml

from flyover.core.errors import InputError
from flyover.pipeline import references
from flyover.pipeline.references import FOLDER, SUFFIX, file_of, labels, lower_bounded, seal, verified

ROOT = Path(__file__).resolve().parents[2]


def _record(label: str) -> dict:
    return json.loads(gzip.decompress(file_of(label).read_bytes()))


def _write(record: dict, folder: Path) -> Path:
    path = folder / f"{record['instance']}{SUFFIX}"
    path.write_bytes(gzip.compress(json.dumps(record).encode()))
    return path


# ---- the published set ----------------------------------------------------------------------


# T1-T4, T5-1 and T5-3 are published; the other T5 fronts are not yet (docs/exact.md): the stage computes them
NOT_YET = ("T5-2",)  # computed one at a time (25-58 min and 8-20 GB each), published as each ends
PUBLISHED = [label for label in labels() if label not in NOT_YET]


def test_the_published_references_verify_with_rho_at_least_0_99():
    rows = references.check()
    assert [r["label"] for r in rows] == labels() and len(rows) == 20
    published = [r for r in rows if r["ok"] is not None]
    assert [r["label"] for r in published] == PUBLISHED or [r["label"] for r in published] == labels()
    assert all(r["ok"] for r in published), [r["error"] for r in published if not r["ok"]]
    assert min(r["rho"] for r in published) >= 0.99
    assert [r["exact"] for r in published] == [True] * 8 + [False] * (len(published) - 8)
    assert all(r["eps"] is None if r["exact"] else 0 < r["eps"] <= 0.003 for r in published)
    assert all(r["commit"] and r["cpu_seconds"] > 0 and r["peak_gb"] > 0 for r in published)


def test_the_paper_profiles_settings_take_every_published_reference():
    from flyover.pipeline.params import load
    from flyover.pipeline.references import matches, published_kind

    settings = load(ROOT / "params.yaml", "paper").reference
    for label in PUBLISHED:
        instance = references.instance_of(label)
        assert matches(*published_kind(instance.name), settings, instance.n_cells), label


@pytest.mark.parametrize(
    "exact, eps, settings, cells, taken",
    [
        (True, None, dict(exact_max_cells=2500), 2500, True),  # the exact front asked for
        (False, 0.003, dict(exact_max_cells=2500), 2500, False),  # ... an approximate one is not it
        (True, None, dict(exact_max_cells=10, eps=0.05), 2500, True),  # tighter than asked
        (False, 0.003, dict(exact_max_cells=10, eps=0.01), 2500, True),
        (False, 0.003, dict(exact_max_cells=10, eps=0.003), 2500, True),
        (False, 0.003, dict(exact_max_cells=10, eps=0.001), 2500, False),  # another, tighter eps: computed
        (False, 0.003, dict(exact_max_cells=10, eps=0.001, approx_max_cells=100, coarse_eps=0.02), 2500, True),
        (False, 0.003, dict(exact_max_cells=10, eps=0.001, approx_max_cells=100), 2500, True),  # supported
        (False, None, dict(exact_max_cells=10, eps=0.01), 2500, False),  # supported points: never
    ],
)
def test_a_published_reference_is_taken_where_at_least_as_tight_as_the_settings_ask(exact, eps, settings, cells, taken):
    from flyover.pipeline.params import ReferenceParams
    from flyover.pipeline.references import matches

    reference = ReferenceParams(**dict(dict(time_limit=60.0, supported_weights=21), **settings))
    assert matches(exact, eps, reference, cells) is taken


@pytest.mark.parametrize("label", ["T1-1", "T2-1", "T3-1", "T4-4"])
def test_rho_from_the_export_is_what_moocore_gives(label, tmp_path):
    out = tmp_path / "export.json"
    done = subprocess.run(
        [sys.executable, "-m", "flyover", "references", "export", label, "--out", str(out)],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert done.returncode == 0, done.stderr
    data = json.loads(out.read_text())
    assert set(data) >= {"label", "instance", "front", "lower_bound", "box", "rho"} and data["label"] == label
    ideal, nadir = (np.array(data["box"][k]) for k in ("ideal", "nadir"))

    def hv(points):
        return moocore.hypervolume((np.array(points) - ideal) / (nadir - ideal), ref=np.full(3, 1.1))

    assert hv(data["front"]) / hv(data["lower_bound"]) == pytest.approx(data["rho"], abs=0.002)
    assert data["rho"] >= 0.99


@pytest.mark.parametrize("name", ["TestCase1_1", "TestCase2_1"])
def test_the_exact_ones_are_the_independent_fronts(name):
    from flyover.solvers.exact.front import nondominated_tolerant
    from tests.conftest import vectors

    independent = np.array(vectors(name)["fronts"]["length_energy_risk"], dtype=float)
    # the vectors compare floating-point sums exactly, so they keep points that differ from a
    # dominating one only in the last bits; the front's tolerance filter removes them
    independent = independent[nondominated_tolerant(independent)]
    label = f"T{name[8]}-{name[10]}"
    published = np.array(references.exported(verified(file_of(label)))["front"])
    order = np.lexsort(published.T[::-1])
    assert published.shape == independent.shape
    np.testing.assert_allclose(published[order], independent[np.lexsort(independent.T[::-1])], rtol=1e-6)


# ---- damage ---------------------------------------------------------------------------------


def _damaged_copies(folder: Path) -> dict[str, tuple[Path, str]]:
    """One damaged copy of T1-1's file per kind of damage, each in its own folder, with the words
    its refusal must hold."""
    good = _record("T1-1")
    raw = file_of("T1-1").read_bytes()
    out = {}

    def put(kind: str, data: bytes, words: str, name: str = file_of("T1-1").name):
        (folder / kind).mkdir()
        path = folder / kind / name
        path.write_bytes(data)
        out[kind] = (path, words)

    text = json.dumps(good)
    length = repr(good["result"]["front"]["solutions"][3]["length"])
    at = length.index(".") + 2  # the second decimal: a change the objectives' tolerance sees
    flipped = length[:at] + ("1" if length[at] != "1" else "2") + length[at + 1 :]
    put("digit", gzip.compress(text.replace(length, flipped, 1).encode()), "digest")
    edited = copy.deepcopy(good)
    edited["result"]["front"]["solutions"][3]["length"] = float(flipped)
    put("digit, resealed", gzip.compress(json.dumps(seal(edited)).encode()), "is not its path's")
    rho = copy.deepcopy(good)
    rho["certificate"]["rho"] = 0.999
    rho["digest"] = references.digest(rho)
    put("rho, resealed", gzip.compress(json.dumps(rho).encode()), "certificate.rho")
    removed = copy.deepcopy(good)
    del removed["result"]["front"]["solutions"][5]
    put("removed point", gzip.compress(json.dumps(seal(removed)).encode()), "its entry says")
    added = copy.deepcopy(good)
    added["result"]["front"]["solutions"].append(added["result"]["front"]["solutions"][0])
    put("added point", gzip.compress(json.dumps(seal(added)).encode()), "its entry says")
    put("another instance", file_of("T1-2").read_bytes(), "holds the reference of TestCase1_2")
    put("truncated", raw[: len(raw) // 2], "not a complete gzip file")
    byte = bytearray(raw)
    byte[len(byte) // 2] ^= 0x10
    put("flipped byte", bytes(byte), "gzip")
    inexact = copy.deepcopy(good)
    inexact["result"]["entry"]["exact"] = inexact["result"]["front"]["exact"] = False
    inexact["digest"] = references.digest(inexact)
    put("exact flag", gzip.compress(json.dumps(inexact).encode()), "says not exact")
    return out


def test_every_kind_of_damage_is_refused_naming_the_file(tmp_path):
    for kind, (path, words) in _damaged_copies(tmp_path).items():
        with pytest.raises(InputError) as caught:
            verified(path)
        message = str(caught.value)
        assert message.startswith(str(path)) and "\n" not in message, kind
        assert words in message, (kind, message)


def test_check_refuses_a_flipped_digit_in_one_line_without_traceback(tmp_path):
    folder = tmp_path / "references"
    shutil.copytree(FOLDER, folder)
    record = _record("T2-3")
    value = repr(record["certificate"]["hv_front"])
    flipped = value[:5] + ("7" if value[5] != "7" else "8") + value[6:]
    path = folder / file_of("T2-3").name
    path.write_bytes(gzip.compress(json.dumps(record).replace(value, flipped, 1).encode()))
    done = subprocess.run(
        [sys.executable, "-m", "flyover", "references", "check", "--folder", str(folder)],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert done.returncode == 2 and "Traceback" not in done.stdout + done.stderr
    (bad,) = [line for line in done.stdout.splitlines() if str(path) in line]
    assert bad.startswith("T2-3") and "digest" in bad
    assert f"{len(PUBLISHED) - 1} of {len(PUBLISHED)} published verified" in done.stdout


# ---- falsification: no feasible path beats a lower-bound set ---------------------------------


@pytest.mark.parametrize("label", ["T3-1", "T4-1", "T5-1"])
def test_fresh_runs_of_both_operator_sets_are_bounded_by_the_lower_bound(label):
    from flyover.solvers.emo.run import default_config, solve

    record = verified(file_of(label))
    instance = references.instance_of(label)
    lower = np.array(record["certificate"]["lower_bound"])
    found = [record["result"]["supported"]]
    for operators, algorithm, seed in [("paper", "nsga2", 17), ("flyover", "spea2", 23)]:
        found.append(solve(instance, default_config(algorithm, operators=operators), 1000, seed).F)
    points = np.vstack(found)
    assert lower_bounded(points, lower).all()
    # the same test finds a lower bound 2 % too high (the flyover runs start from weighted-sum
    # optima, Pareto-optimal points where the bound is tight)
    assert not lower_bounded(points, lower * 1.02).all()


# ---- the reference stage takes them ----------------------------------------------------------


def _study_params(**reference):
    from flyover.pipeline.params import parse

    raw = yaml.safe_load((ROOT / "params.yaml").read_text())
    raw["instances"]["public_dir"] = str(ROOT.parent / "shared" / "instances" / "public")
    raw["profiles"]["tiny"]["instances"].update(public=["TestCase1_1"], generated={"sizes": [8], "versions": [1]})
    raw["reference"].update(n_jobs=1, **reference)
    return parse(raw, "tiny")


@pytest.fixture
def study(tmp_path, monkeypatch):
    from flyover.pipeline.stages.instances import build

    monkeypatch.chdir(tmp_path)
    folder = tmp_path / "published"
    folder.mkdir()
    shutil.copy(file_of("T1-1"), folder)
    monkeypatch.setattr(references, "FOLDER", folder)
    build(_study_params())
    return folder


def test_the_stage_takes_a_matching_published_reference(study, monkeypatch, capsys):
    import flyover.pipeline.stages.reference as stage

    computed = []
    real = stage.computed

    def counted(instance, params):
        computed.append(instance.name)
        return real(instance, params)

    monkeypatch.setattr(stage, "computed", counted)
    index = stage.build(_study_params())
    taken = index["TestCase1_1"]
    assert taken.exact and taken.published == str(study / file_of("T1-1").name) and "published" in taken.note
    assert computed == [name for name in index if name != "TestCase1_1"]  # the generated one only
    front = json.loads(Path(taken.file).read_text())
    assert front["solutions"] == _record("T1-1")["result"]["front"]["solutions"]
    # settings that ask for a (1 + 0.05)-approximate front: the published exact one is not it
    computed.clear()
    stage.build(_study_params())
    assert computed == []  # cached now: nothing computed again


def test_a_users_own_file_of_a_published_name_is_computed(study, tmp_path, monkeypatch):
    """A TestCase1_1.mat of other content (a user's own) is not the published instance: its
    reference is computed, silently (the published file is not damaged)."""
    from dataclasses import replace

    import flyover.pipeline.stages.reference as stage
    from flyover.instances import dataset, save
    from flyover.pipeline.stages.instances import build

    own = tmp_path / "own"
    own.mkdir()
    published = dataset.rebuild("TestCase1_1")
    save(replace(published, risk=published.risk * 0.5), own / "TestCase1_1.mat")
    params = _study_params()
    params = replace(params, instances=replace(params.instances, public_dir=str(own)))
    build(params)
    entry = stage.build(params)["TestCase1_1"]
    assert entry.published is None and entry.exact


def test_the_stage_computes_instead_of_a_damaged_one_and_says_so(study, capsys):
    import flyover.pipeline.stages.reference as stage

    path = study / file_of("T1-1").name
    data = bytearray(path.read_bytes())
    path.write_bytes(bytes(data[:-9]))
    index = stage.build(_study_params())
    said = capsys.readouterr().out
    assert f"reference: {path}: not a complete gzip file" in said and "(damaged: computed instead)" in said
    assert index["TestCase1_1"].exact and index["TestCase1_1"].published is None


def test_a_damaged_long_front_is_refused_with_the_way_out(study, monkeypatch):
    import flyover.pipeline.stages.reference as stage

    monkeypatch.setitem(references.COMPUTE_MINUTES, "T1", 35)
    path = study / file_of("T1-1").name
    path.write_bytes(path.read_bytes()[:100])
    with pytest.raises(InputError) as caught:
        stage.build(_study_params())
    message = str(caught.value)
    assert message.startswith(str(path)) and "about 35 min" in message
    assert "flyover references compute T1-1" in message and "--recompute-references" in message


def test_published_false_computes_even_what_was_taken(study, monkeypatch):
    import flyover.pipeline.stages.reference as stage

    assert stage.build(_study_params())["TestCase1_1"].published is not None
    again = stage.build(_study_params(published=False))["TestCase1_1"]
    assert again.published is None and again.exact
