"""A study run in parts (``only``): each part studies and reports its test cases or instances, the
parts' cached results make up the whole, and the whole's report equals the one-go report.
The stages run in-process on a tiny two-test-case variant of the tiny profile."""

from __future__ import annotations

import copy
import csv
import json
from pathlib import Path

import pytest
import yaml

from flyover.core.errors import InputError
from flyover.pipeline.params import parse

ROOT = Path(__file__).resolve().parents[2]
RAW = yaml.safe_load((ROOT / "params.yaml").read_text())


def _params(only=None):
    raw = copy.deepcopy(RAW)
    raw.update(algorithms=["nsga2"], only=only, operators=["paper"])  # the parts do not depend on the set
    tiny = raw["profiles"]["tiny"]
    tiny["instances"]["generated"] = {"sizes": [8, 10], "versions": [1, 2]}
    tiny["tuning"]["workers"] = 1  # one trial after another: the tuning repeats exactly
    return parse(raw, "tiny")


def _study(params) -> dict:
    """Every stage in dvc.yaml's order; what each computed rather than found cached."""
    from flyover.pipeline.stages import evaluate, instances, reference, report, tune

    instances.build(params)
    fronts = reference.build(params)
    tunings = tune.run_all(params, "nsga2")
    runs = evaluate.run_all(params, "nsga2")
    report.build(params)
    return {
        "reference": sorted(n for n, e in fronts.items() if not e.cached),
        "tuning": sorted(g for g, e in tunings.operators["paper"].items() if not e.cached),
        "runs": sum(not r.cached for r in runs.runs),
        "run_dirs": {g: e.run_dir for g, e in tunings.operators["paper"].items()},
    }


def _report() -> dict:
    out = Path("results/out")
    tables = {f.name: list(csv.DictReader(f.open())) for f in sorted(out.glob("*.csv"))}
    for row in tables["convergence.csv"]:
        row.pop("cpu_seconds")  # a measurement of the machine, as the stages' seconds are
    metrics = json.loads(Path("results/metrics.json").read_text())
    metrics.pop("stage_seconds")
    return {"tables": tables, "metrics": metrics}


def _rows(report: dict) -> list[str]:
    return sorted({r["instance"] for r in report["tables"]["table1.csv"]})


@pytest.mark.slow
def test_parts_add_up_to_the_whole_study_and_its_report(tmp_path, monkeypatch):
    whole_dir, parts_dir = tmp_path / "whole", tmp_path / "parts"
    whole_dir.mkdir(), parts_dir.mkdir()
    monkeypatch.chdir(whole_dir)
    one_go = _study(_params())
    one_go_report = _report()
    names = _rows(one_go_report)
    assert len(names) == 4 and one_go["runs"] == 4 * 2 * 2

    monkeypatch.chdir(parts_dir)
    first = _study(_params("8x8"))  # a test case
    assert first["tuning"] == ["8x8"] and first["runs"] == 2 * 2 * 2
    assert _rows(_report()) == sorted(n for n in names if n.startswith("gen8_"))
    second = _study(_params(["10x10-1"]))  # an instance, by its label: tuned on its whole test case
    assert second["tuning"] == ["10x10"] and second["runs"] == 2 * 2
    assert second["run_dirs"]["10x10"] == one_go["run_dirs"]["10x10"]
    assert second["reference"] == ["gen10_v1_s2021", "gen10_v2_s2021"]
    assert _rows(_report()) == ["gen10_v1_s2021"]
    third = _study(_params("gen10_v2_s2021"))  # an instance, by its name
    assert third["tuning"] == [] and third["reference"] == [] and third["runs"] == 2 * 2

    whole = _study(_params())  # everything was computed by the parts
    assert (whole["reference"], whole["tuning"], whole["runs"]) == ([], [], 0)
    assert _report() == one_go_report


def test_only_names_test_cases_instances_or_labels_and_refuses_others():
    from flyover.pipeline.params import selection as select
    from flyover.pipeline.plan import make_plan

    entries = [("a1", "T1", "T1-1"), ("a2", "T1", "T1-2"), ("b1", "T2", "T2-1")]
    assert select(entries, ()) == ({"a1", "a2", "b1"}, {"a1", "a2", "b1"})
    assert select(entries, ("T2",)) == ({"b1"}, {"b1"})
    assert select(entries, ("T1-2",)) == ({"a2"}, {"a1", "a2"})  # its test case trains the tuning
    assert select(entries, ("a1", "T2")) == ({"a1", "b1"}, {"a1", "a2", "b1"})
    with pytest.raises(InputError, match="no test case or instance T9 .*test cases: T1, T2"):
        select(entries, ("T2", "T9"))

    whole, part = make_plan(_params()), make_plan(_params("8x8"))
    assert (len(whole.instances), len(part.instances), part.references) == (4, 2, 2)
    assert part.evaluation_runs * 2 == whole.evaluation_runs and part.tuning_runs * 2 == whole.tuning_runs
    assert part.total_seconds < whole.total_seconds
    with pytest.raises(InputError, match="only: must be all"):
        _params([""])


def test_flyover_study_writes_the_only_line_and_plan_takes_only(tmp_path, monkeypatch, capsys):
    from flyover.cli import main
    from flyover.pipeline.cli import select_only
    from flyover.pipeline.params import load

    for name in ("params.yaml", "dvc.yaml"):
        (tmp_path / name).write_text((ROOT / name).read_text())
    params_file = tmp_path / "params.yaml"
    select_only(params_file, ("T1", "TestCase2_1"))
    assert load(params_file).only == ("T1", "TestCase2_1")
    assert params_file.read_text().count("\nonly: [T1, TestCase2_1]\n") == 1
    select_only(params_file, ())
    assert load(params_file).only == () and "\nonly: all\n" in params_file.read_text()

    monkeypatch.chdir(tmp_path)
    assert main(["plan", "--profile", "paper", "--only", "T1,T2"]) == 0
    printed = capsys.readouterr().out
    assert "(only T1, T2 of this profile)" in printed and "8 instances" in printed
    assert main(["plan", "--profile", "paper", "--only", "T7"]) == 2
    err = capsys.readouterr().err
    assert "no test case or instance T7" in err and err.count("\n") == 1
    select_only(params_file, ("T7",))
    assert main(["plan", "--profile", "paper"]) == 2
    err = capsys.readouterr().err
    assert "params.yaml: only: no test case or instance T7" in err and err.count("\n") == 1
