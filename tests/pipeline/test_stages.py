"""The stage entry points on tiny inputs, in a scratch folder: public files missing, the
supported-points fallback, a failing run recorded while the others finish, cached runs reused."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from flyover.pipeline.params import parse

ROOT = Path(__file__).resolve().parents[2]
RAW = yaml.safe_load((ROOT / "params.yaml").read_text())


def _params(**instances):
    raw = copy.deepcopy(RAW)
    raw["profiles"]["tiny"]["instances"].update(instances)
    raw["instances"]["public_dir"] = str(ROOT.parent / "shared" / "instances" / "public")
    return parse(raw, "tiny")


@pytest.fixture
def scratch(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return tmp_path


def test_instances_stage_skips_missing_public_files_and_labels_generated(scratch):
    from flyover.pipeline.stages.instances import build

    index = build(_params(public=["TestCase9_9"], generated={"sizes": [10], "versions": [1, 2]}))
    assert index.skipped and "TestCase9_9" in index.skipped[0]
    assert [(e.label, e.source) for e in index.instances] == [
        ("10x10-1", "generated"),
        ("10x10-2", "generated"),
    ]
    assert all(Path(e.file).exists() for e in index.instances)


def test_instances_stage_except_public_fills_each_slot_once(scratch):
    from flyover.pipeline.stages.instances import build
    from tests.conftest import public_file

    public_file("TestCase1_1")
    index = build(_params(public=["TestCase1_1"], generated={"sizes": [50], "versions": [1, 4]}, except_public=True))
    assert [(e.label, e.source) for e in index.instances] == [("T1-1", "public"), ("T1-4", "generated")]


def test_instances_stage_rebuilds_published_files_missing_from_public_dir(scratch):
    from flyover.instances import dataset, load
    from flyover.pipeline.stages.instances import build

    raw = copy.deepcopy(RAW)
    raw["instances"]["public_dir"] = str(scratch / "empty")
    raw["profiles"]["tiny"]["instances"].update(
        public=["TestCase1_2"], generated={}, reconstructed={"sizes": [150], "versions": [3]}
    )
    index = build(parse(raw, "tiny"))
    assert [(e.label, e.source, e.origin) for e in index.instances] == [
        ("T1-2", "public", "rebuilt"),
        ("T3-3", "reconstructed", None),
    ]
    assert load(index.instances[0].file) == dataset.rebuild("TestCase1_2")
    assert load(index.instances[1].file).name == "TestCase3_3_reconstructed"


def test_instances_stage_prefers_the_users_own_file(scratch):
    from flyover.instances import load
    from flyover.instances.generator import generate
    from flyover.instances.matfile import save
    from flyover.pipeline.stages.instances import build

    own = scratch / "mine"
    save(generate(50, 2, seed=7), own / "TestCase1_2.mat")
    raw = copy.deepcopy(RAW)
    raw["instances"]["public_dir"] = str(own)
    raw["profiles"]["tiny"]["instances"].update(public=["TestCase1_2"], generated={})
    index = build(parse(raw, "tiny"))
    assert [(e.source, e.origin) for e in index.instances] == [("public", str(own / "TestCase1_2.mat"))]
    assert np.array_equal(load(index.instances[0].file).risk, generate(50, 2, seed=7).risk)


def test_reference_stage_uses_an_approximate_front_beyond_exact_max_cells_and_says_so(scratch):
    from flyover.pipeline.stages.instances import build as build_instances
    from flyover.pipeline.stages.reference import build

    params = _params(generated={"sizes": [8], "versions": [1]})
    build_instances(params)
    raw = copy.deepcopy(RAW)
    raw["reference"].update(exact_max_cells=10, eps=0.05)
    index = build(parse(raw, "tiny"))
    (entry,) = index.values()
    assert entry.exact is False and entry.eps == 0.05 and entry.method == "approx"
    assert "(1+0.05)-approximate" in entry.note
    front = json.loads(Path(entry.file).read_text())
    assert front["exact"] is False and front["eps"] == 0.05 and front["solutions"]
    # the tuner's supported points, computed here once for every tuning of the instance
    from flyover.instances.matfile import load
    from flyover.pipeline.stages.tune import groups, settings_for
    from flyover.tuning.reference import read_points, supported_points

    ((group, items),) = groups(params).items()
    name, points = read_points(entry.supported)
    assert name == items[0].name and np.array_equal(points, supported_points(load(items[0].file)))
    assert settings_for(params, "nsga2", group, items).supported == ((items[0].file, entry.supported),)


def test_reference_stage_falls_back_to_supported_points_and_says_so(scratch):
    from flyover.pipeline.stages.instances import build as build_instances
    from flyover.pipeline.stages.reference import build

    params = _params(generated={"sizes": [8], "versions": [1]})
    build_instances(params)
    raw = copy.deepcopy(RAW)
    raw["reference"].update(exact_max_cells=10, time_limit=1e-9)
    index = build(parse(raw, "tiny"))
    (entry,) = index.values()
    assert entry.exact is False and entry.eps is None and "supported points" in entry.note
    front = json.loads(Path(entry.file).read_text())
    assert front["exact"] is False and front["method"] == "supported" and front["solutions"]


def test_reference_stage_skips_the_approximate_front_beyond_approx_max_cells(scratch, monkeypatch):
    import flyover.solvers.exact.pareto as pareto
    from flyover.pipeline.stages.instances import build as build_instances
    from flyover.pipeline.stages.reference import build

    build_instances(_params(generated={"sizes": [8], "versions": [1]}))
    raw = copy.deepcopy(RAW)
    raw["reference"].update(exact_max_cells=10, approx_max_cells=50, n_jobs=1)
    called = []
    real = pareto.pareto_front
    monkeypatch.setattr(pareto, "pareto_front", lambda *a, **k: called.append(k) or real(*a, **k))
    (entry,) = build(parse(raw, "tiny")).values()
    assert called == [] and entry.method == "supported" and "approx_max_cells = 50" in entry.note
    assert entry.supported


def test_reference_stage_falls_back_to_the_coarse_approximation(scratch, monkeypatch):
    """Beyond approx_max_cells, with coarse_eps set, the (1 + coarse_eps)-approximate front is the
    reference (and says so); if it does not finish either, the supported points."""
    import flyover.solvers.exact.pareto as pareto
    from flyover.pipeline.stages.instances import build as build_instances
    from flyover.pipeline.stages.reference import build

    build_instances(_params(generated={"sizes": [8], "versions": [1]}))
    raw = copy.deepcopy(RAW)
    raw["reference"].update(exact_max_cells=10, approx_max_cells=50, coarse_eps=0.5, n_jobs=1)
    called = []
    real = pareto.pareto_front
    monkeypatch.setattr(pareto, "pareto_front", lambda *a, **k: called.append(k.get("eps")) or real(*a, **k))
    (entry,) = build(parse(raw, "tiny")).values()
    assert called == [0.5] and entry.method == "approx" and entry.eps == 0.5 and not entry.exact
    assert "(1+0.5)-approximate front instead" in entry.note and entry.supported
    front = json.loads(Path(entry.file).read_text())
    assert front["eps"] == 0.5 and front["exact"] is False
    raw["reference"].update(time_limit=1e-9)
    (entry,) = build(parse(raw, "tiny")).values()
    assert entry.method == "supported" and "nor the (1+0.5)-approximate one" in entry.note


def _untimed(file) -> dict:
    front = json.loads(Path(file).read_text())
    front.pop("seconds")
    front["stats"] = {k: v for k, v in front.get("stats", {}).items() if not k.endswith("seconds")}
    return front


def test_reference_stage_in_parallel_writes_the_same_files(scratch):
    """reference.n_jobs = 2 (local processes, the largest instance first) gives the files of
    n_jobs = 1, and is not part of a cached front's key."""
    from flyover.pipeline.stages.instances import build as build_instances
    from flyover.pipeline.stages.reference import CACHE, build

    build_instances(_params(generated={"sizes": [8, 9], "versions": [1, 2]}))
    files = {}
    for n_jobs in (1, 2):
        raw = copy.deepcopy(RAW)
        raw["reference"].update(exact_max_cells=70, n_jobs=n_jobs)
        if CACHE.exists():
            cached = sorted(p.name for p in CACHE.iterdir())
            for p in CACHE.iterdir():
                p.unlink()
        index = build(parse(raw, "tiny"))
        files[n_jobs] = {
            name: (_untimed(e.file), e.supported and Path(e.supported).read_bytes()) for name, e in index.items()
        }
        assert not any(e.cached for e in index.values())
    assert files[1] == files[2] and len(files[1]) == 4
    assert cached == sorted(p.name for p in CACHE.iterdir())  # the same keys
    assert any(v[1] for v in files[1].values())  # some instance without an exact front


def test_evaluate_stage_records_a_failing_run_and_reuses_finished_ones(scratch):
    from flyover.pipeline.runs import RunSpec, cached, execute
    from flyover.pipeline.stages.instances import build as build_instances
    from flyover.pipeline.stages.reference import build as build_reference

    params = _params(generated={"sizes": [8], "versions": [1]})
    (item,) = build_instances(params).instances
    reference = build_reference(params)[item.name]
    good = RunSpec(
        "nsga2",
        "default",
        item.name,
        item.file,
        0,
        60,
        {"algorithm": "nsga2", "pop_size": 20, "cr": 0.9, "mp": 1.0, "mu": None, "mode": "three"},
        reference.file,
        "k1",
    )
    bad = RunSpec("nsga2", "tuned", item.name, item.file, 0, 60, dict(good.config, pop_size=2), reference.file, "k2")
    ok, failed = execute(good), execute(bad)
    assert ok.status == "ok" and not ok.cached and cached(good)
    assert failed.status == "failed" and "population" in failed.error and not bad.file.exists()
    run = json.loads(good.file.read_text())
    assert run["key"] == "k1" and run["checkpoints"] and run["solutions"]
    assert execute(good).cached is True
    stale = RunSpec(
        *[
            getattr(good, f)
            for f in (
                "algorithm",
                "variant",
                "instance",
                "instance_file",
                "seed",
                "evaluations",
                "config",
                "exact_front",
            )
        ],
        "k3",
    )
    assert not cached(stale)


def test_code_digest_changes_with_the_sources_but_not_with_stage_modules(scratch):
    from flyover.pipeline.cache import code_digest

    package = scratch / "pkg"
    package.mkdir()
    (package / "solver.py").write_text("x = 1\n")
    (package / "stage.py").write_text("y = 1\n")
    before = code_digest([package])
    (package / "stage.py").write_text("y = 2\n")
    assert code_digest([package]) == before
    (package / "solver.py").write_text("x = 2\n")
    assert code_digest([package]) != before


def test_reference_stage_keeps_each_finished_instance_across_an_interruption(scratch, monkeypatch):
    from dataclasses import replace

    import flyover.pipeline.stages.reference as stage
    from flyover.instances.constants import Constants
    from flyover.pipeline.stages.instances import build as build_instances

    params = _params(generated={"sizes": [8], "versions": [1, 2]})
    params = replace(params, reference=replace(params.reference, n_jobs=1))  # in this process: patched
    first_item, second_item = build_instances(params).instances
    real = stage.computed
    done = []

    def interrupted(instance, params):
        if done:
            raise KeyboardInterrupt  # killed while computing the second instance
        done.append(instance.name)
        return real(instance, params)

    monkeypatch.setattr(stage, "computed", interrupted)
    with pytest.raises(KeyboardInterrupt):
        stage.build(params)
    assert done == [first_item.name] and len(list(stage.CACHE.glob("*.json"))) == 1

    calls = []
    monkeypatch.setattr(
        stage, "computed", lambda instance, params: calls.append(instance.name) or real(instance, params)
    )
    index = stage.build(params)
    assert calls == [second_item.name]  # the finished instance was not recomputed
    assert index[first_item.name].cached and not index[second_item.name].cached
    again = stage.build(params)
    assert calls == [second_item.name] and all(e.cached for e in again.values())
    for name in (first_item.name, second_item.name):
        assert json.loads(Path(again[name].file).read_text())["solutions"]
        assert replace(again[name], cached=False) == replace(index[name], cached=False)

    # other vehicle constants or other reference parameters: computed again
    monkeypatch.setattr(stage, "DEFAULT", Constants(mass_kg=4.0))
    stage.build(params)
    assert calls[-2:] == [first_item.name, second_item.name]


def _with_operators(params, operators):
    from dataclasses import replace

    return replace(params, operators=tuple(operators))


def test_the_paper_operators_keep_their_keys_beside_another_set(scratch):
    """Adding the flyover set to a study leaves the paper's tunings and runs where and as they
    were (same run folder, same run files and keys), and gives the flyover set its own."""
    from flyover.core.io import write_json
    from flyover.pipeline.records import TuningEntry, TuningIndex
    from flyover.pipeline.runs import plan
    from flyover.pipeline.stages.instances import build as build_instances
    from flyover.pipeline.stages.reference import build as build_reference
    from flyover.pipeline.stages.tune import groups, settings_for, tuned_file

    params = _params(generated={"sizes": [8], "versions": [1]})
    (item,) = build_instances(params).instances
    build_reference(params)
    paper_only, both = _with_operators(params, ["paper"]), _with_operators(params, ["paper", "flyover"])
    ((group, items),) = groups(both).items()
    paper = settings_for(both, "nsga2", group, items, "paper")
    flyover = settings_for(both, "nsga2", group, items, "flyover")
    assert paper == settings_for(paper_only, "nsga2", group, items)
    assert paper.operators == "paper" and flyover.operators == "flyover"
    assert Path(paper.run_dir).name.startswith(f"{group}-") and "-flyover-" in Path(flyover.run_dir).name
    incumbents = {
        "paper": {"algorithm": "nsga2", "pop_size": 30, "cr": 0.8, "mp": 0.5, "mu": None, "mode": "three"},
        "flyover": {
            "algorithm": "nsga2",
            "pop_size": 30,
            "cr": 0.8,
            "mp": 0.5,
            "mu": None,
            "mode": "three",
            "operators": "flyover",
            "init": "guided",
            "bias": 2.0,
            "mutation": "altitude",
            "crossover": "relink",
        },
    }
    tunings = {}
    for operators, incumbent in incumbents.items():
        file = write_json(tuned_file("nsga2", group, operators), {"incumbent": incumbent})
        entry = TuningEntry((item.name,), str(file), "run", True, 1, incumbent, False, 1.0, 1.0)
        tunings[operators] = {group: entry}
    TuningIndex("nsga2", "test_case", "three", {}, tunings).write()
    before, after = plan(paper_only, "nsga2"), plan(both, "nsga2")
    assert after[: len(before)] == before
    added = after[len(before) :]
    assert {s.variant for s in added} == {"flyover_tuned", "flyover_default"}
    assert {s.key for s in added}.isdisjoint(s.key for s in before)
    tuned = next(s for s in added if s.variant == "flyover_tuned")
    assert (
        tuned.config["init"] == "guided"
        and tuned.config["bias"] == 2.0
        and tuned.file.name.startswith("flyover_tuned-s")
    )
    default = next(s for s in added if s.variant == "flyover_default")
    assert default.config["operators"] == "flyover" and default.config["init"] == "seeded"
