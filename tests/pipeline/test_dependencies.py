"""dvc.yaml's code dependencies and the cache keys' code lists, held to the import closure.

A stage's ``deps`` must list exactly the project's Python files its module may run (its import
closure, ``flyover.pipeline.sources.closure``): a file missing there would change the stage's
work without DVC rerunning it, a file listed that the stage no longer imports reruns it for
nothing. The sources each cache key hashes are derived from the same closure.
"""

import sys
from pathlib import Path

import pytest
import yaml

from flyover.pipeline.sources import closure

ROOT = Path(__file__).resolve().parents[2]
STAGES = yaml.safe_load((ROOT / "dvc.yaml").read_text())["stages"]
SOURCE_FOLDERS = ("flyover", "instances", "solvers", "tuning", "reports")


def code_deps(stage: str) -> set[str]:
    entry = STAGES[stage].get("do", STAGES[stage])
    return {d for d in entry["deps"] if d.split("/")[0] in SOURCE_FOLDERS and not d.startswith("reports/data/")}


@pytest.mark.parametrize("stage", sorted(STAGES))
def test_a_stage_lists_exactly_the_code_it_runs(stage):
    needed = set(closure(f"flyover.pipeline.stages.{stage}"))
    listed = code_deps(stage)
    assert not needed - listed, (
        f"dvc.yaml's {stage} stage misses {sorted(needed - listed)} (python -m flyover.pipeline.sources)"
    )
    assert not listed - needed, f"dvc.yaml's {stage} stage lists files it does not import: {sorted(listed - needed)}"


def test_the_closure_follows_imports_inside_functions_and_packages(tmp_path):
    package = tmp_path / "flyover"
    (package / "pipeline").mkdir(parents=True)
    (tmp_path / "solvers").mkdir()
    (package / "__init__.py").write_text("")
    (package / "pipeline" / "__init__.py").write_text("")
    (package / "pipeline" / "stage.py").write_text("def main():\n    from flyover.solvers.deep import run\n")
    (tmp_path / "solvers" / "__init__.py").write_text("")
    (tmp_path / "solvers" / "deep.py").write_text("from . import shared\n")
    (tmp_path / "solvers" / "shared.py").write_text("import numpy\n")
    (tmp_path / "solvers" / "unused.py").write_text("")
    assert closure("flyover.pipeline.stage", root=tmp_path) == (
        "flyover/__init__.py",
        "flyover/pipeline/__init__.py",
        "flyover/pipeline/stage.py",
        "solvers/__init__.py",
        "solvers/deep.py",
        "solvers/shared.py",
    )


def executed_files(work) -> set[str]:
    """The project's files (relative to the root) whose Python code ran during ``work()``."""
    ran: set[str] = set()

    def seen(frame, event, arg):
        if event == "call":
            ran.add(frame.f_code.co_filename)

    sys.setprofile(seen)
    try:
        work()
    finally:
        sys.setprofile(None)
    out = set()
    for name in ran:
        path = Path(name).resolve()
        if path.is_relative_to(ROOT) and path.relative_to(ROOT).parts[0] in SOURCE_FOLDERS:
            out.add(path.relative_to(ROOT).as_posix())
    return out


def test_a_run_and_a_reference_execute_only_code_their_keys_hash(tmp_path):
    """What a cached run and a cached reference front are computed by, traced as they compute,
    lies within the code their keys hash (a module imported where the static closure cannot see
    it would change results without invalidating them)."""
    from flyover.instances.generator import generate
    from flyover.instances.matfile import save
    from flyover.pipeline import runs
    from flyover.pipeline.params import ReferenceParams
    from flyover.pipeline.stages import reference
    from flyover.solvers.emo.run import default_config

    instance = generate(12, 1, 3)
    file = str(save(instance, tmp_path / "tiny.mat"))
    config = default_config("nsga2", operators="flyover").to_json()
    spec = runs.RunSpec("nsga2", "flyover_default", instance.name, file, 1, 300, config, None, "k")
    assert "run" in runs.compute(spec)  # (runs.compute records a failure instead of raising)
    ran = executed_files(lambda: runs.compute(spec))
    assert {"tuning/runner.py", "solvers/emo/search_operators.py"} <= ran
    assert ran <= set(runs.RUN_CODE), sorted(ran - set(runs.RUN_CODE))

    class Params:
        reference = ReferenceParams(exact_max_cells=200, time_limit=60.0, supported_weights=5, eps=0.01)

    ran = executed_files(lambda: reference.computed(instance, Params()))  # type: ignore[arg-type]
    assert {"solvers/exact/pareto.py"} <= ran
    assert ran <= set(reference.REFERENCE_CODE), sorted(ran - set(reference.REFERENCE_CODE))


def test_each_cache_key_hashes_the_code_its_result_comes_from():
    from flyover.pipeline import runs
    from flyover.pipeline.stages import reference, tune

    assert tune.TUNING_CODE == closure("flyover.tuning.tuner")
    for stage, code in (
        ("evaluate", runs.RUN_CODE),
        ("reference", reference.REFERENCE_CODE),
        ("tune", tune.TUNING_CODE),
    ):
        assert set(code) <= code_deps(stage)  # what a key hashes, DVC watches too
        assert "instances/constants.py" in code  # the vehicle constants change every objective value
    assert {"tuning/runner.py", "solvers/emo/run.py", "solvers/indicators.py"} <= set(runs.RUN_CODE)
    assert {"solvers/exact/policy.py", "tuning/reference.py"} <= set(reference.REFERENCE_CODE)
    assert "flyover/pipeline/params.py" not in runs.RUN_CODE + tune.TUNING_CODE + reference.REFERENCE_CODE


@pytest.mark.parametrize("stage", sorted(STAGES))
def test_no_stage_runs_another_stage(stage):
    others = {f"flyover/pipeline/stages/{s}.py" for s in STAGES} - {f"flyover/pipeline/stages/{stage}.py"}
    assert not others & set(closure(f"flyover.pipeline.stages.{stage}"))


def test_the_sync_command_leaves_a_synced_dvc_yaml_as_it_is_and_mends_a_stale_one():
    from flyover.pipeline.sources import synced_dvc_yaml

    text = (ROOT / "dvc.yaml").read_text()
    assert synced_dvc_yaml(text) == text
    stale = text.replace("      - flyover/pipeline/stages/report.py\n", "", 1)
    assert stale != text and synced_dvc_yaml(stale) == text
