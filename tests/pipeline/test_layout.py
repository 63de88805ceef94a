"""dvc.yaml names the study's data paths literally; they must be flyover.pipeline.layout's."""

from pathlib import Path

import yaml

from flyover.pipeline import layout

ROOT = Path(__file__).resolve().parents[2]


def stage_paths(stage: dict, key: str, item: str = "ALG") -> set[str]:
    found = set()
    for entry in stage.get(key, []):
        name = next(iter(entry)) if isinstance(entry, dict) else entry
        found.add(name.replace("${item}", item))
    return found


def stages() -> dict:
    out = {}
    for name, stage in yaml.safe_load((ROOT / "dvc.yaml").read_text())["stages"].items():
        out[name] = stage.get("do", stage)
    return out


def data(paths: set[str]) -> set[str]:
    """The data paths among a stage's paths (not its source files, nor the committed inputs in
    reports/data/ such as the paper's Table I)."""
    return {
        p
        for p in paths
        if p.startswith(f"{layout.DATA}/")
        or p.startswith(f"{layout.REPORTS}/")
        and not p.endswith(".py")
        and not p.startswith(f"{layout.REPORTS}/data/")
    }


def test_dvc_outputs_are_the_layouts():
    s = stages()
    alg = layout.Path("ALG")
    assert data(stage_paths(s["instances"], "outs")) == {str(layout.INSTANCES)}
    assert data(stage_paths(s["reference"], "outs")) == {str(layout.REFERENCE), str(layout.REFERENCE_CACHE)}
    assert data(stage_paths(s["tune"], "outs")) == {str(layout.tuning_of("ALG")), str(layout.TUNING_CACHE / alg)}
    assert data(stage_paths(s["evaluate"], "outs")) == {str(layout.evaluation_of("ALG")), str(layout.runs_of("ALG"))}
    assert data(stage_paths(s["report"], "outs")) == {str(layout.REPORT_OUT), str(layout.PLOTS), str(layout.README)}
    assert stage_paths(s["report"], "metrics") == {str(layout.METRICS)}


def test_dvc_inputs_are_the_layouts():
    s = stages()
    assert data(stage_paths(s["reference"], "deps")) == {str(layout.INSTANCES)}
    assert data(stage_paths(s["tune"], "deps")) == {str(layout.INSTANCES), str(layout.REFERENCE)}
    assert data(stage_paths(s["evaluate"], "deps")) == {
        str(layout.INSTANCES),
        str(layout.REFERENCE),
        str(layout.tuning_of("ALG")),
    }
    assert data(stage_paths(s["report"], "deps")) == {
        str(p) for p in (layout.INSTANCES, layout.REFERENCE, layout.TUNING, layout.EVALUATION, layout.RUNS)
    }


def test_every_stage_reads_its_paths_from_the_layout():
    from flyover.pipeline import records, runs
    from flyover.pipeline.stages import instances, reference, report, tune

    assert instances.OUT == layout.INSTANCES
    assert (reference.INSTANCES, reference.OUT, reference.CACHE) == (
        layout.index(layout.INSTANCES),
        layout.REFERENCE,
        layout.REFERENCE_CACHE,
    )
    assert (tune.REFERENCE, tune.OUT, tune.CACHE) == (
        layout.index(layout.REFERENCE),
        layout.TUNING,
        layout.TUNING_CACHE,
    )
    assert (runs.INSTANCES, runs.REFERENCE, runs.RUNS) == (
        layout.index(layout.INSTANCES),
        layout.index(layout.REFERENCE),
        layout.RUNS,
    )
    assert records.TuningIndex.path("nsga2") == layout.index(layout.tuning_of("nsga2"))
    assert (report.OUT, report.PLOTS, report.METRICS, report.README) == (
        layout.REPORT_OUT,
        layout.PLOTS,
        layout.METRICS,
        layout.README,
    )
