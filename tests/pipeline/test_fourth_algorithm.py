"""SMS-EMOA, added to the algorithm table by one entry (and its arguments' function): every
consumer of the table takes it, from the command line to Table I of a study."""

from __future__ import annotations

import copy
import csv
from pathlib import Path

import pytest
import yaml

from flyover.pipeline.params import parse
from flyover.solvers.emo.table import ALGORITHMS, LABELS, PAPER_ALGORITHMS, algorithm

ROOT = Path(__file__).resolve().parents[2]
RAW = yaml.safe_load((ROOT / "params.yaml").read_text())


def _params(algorithms):
    raw = copy.deepcopy(RAW)
    raw.update(algorithms=algorithms, operators=["paper"])
    tiny = raw["profiles"]["tiny"]
    tiny["instances"]["generated"] = {"sizes": [8], "versions": [1]}
    tiny["tuning"]["workers"] = 1
    return parse(raw, "tiny")


def test_the_study_default_stays_the_papers_three():
    assert "smsemoa" in ALGORITHMS and "smsemoa" not in PAPER_ALGORITHMS
    assert RAW["algorithms"] == list(PAPER_ALGORITHMS)
    raw = copy.deepcopy(RAW)
    del raw["algorithms"]
    assert parse(raw, "tiny").algorithms == PAPER_ALGORITHMS


def test_every_consumer_of_the_table_takes_smsemoa(monkeypatch):
    from dataclasses import replace

    from flyover.cli import COMMANDS
    from flyover.pipeline.plan import make_plan
    from flyover.solvers.emo.table import TABLE
    from flyover.tuning.space import config_space
    from flyover.warmup import commands

    assert "SMS-EMOA" in COMMANDS["solve"][1] and LABELS["smsemoa"] == "SMS-EMOA"
    space = config_space("smsemoa", RAW["tuning"]["ranges"], operators="flyover", seed=1)
    assert space.get_default_configuration()["pop_size"] == algorithm("smsemoa").pop_size
    assert any("smsemoa" in command for command in commands(Path("/nowhere")))  # warmed like the others
    raw = copy.deepcopy(RAW)
    raw.update(algorithms=["nsga2", "smsemoa"])
    paper = parse(raw, "paper")  # (its runs outweigh every fixed cost)
    assert paper.algorithms == ("nsga2", "smsemoa")
    cheap = make_plan(paper).total_seconds
    monkeypatch.setitem(TABLE, "smsemoa", replace(TABLE["smsemoa"], cost_factor=5.0))
    assert make_plan(paper).total_seconds > 1.5 * cheap  # the plan reads the entry's cost factor


@pytest.mark.slow
def test_a_tiny_study_with_smsemoa_puts_it_in_table_one(tmp_path, monkeypatch):
    from flyover.pipeline.stages import evaluate, instances, reference, report, tune

    monkeypatch.chdir(tmp_path)
    params = _params(["nsga2", "smsemoa"])
    instances.build(params)
    reference.build(params)
    for name in params.algorithms:
        tune.run_all(params, name)
        evaluate.run_all(params, name)
    report.build(params)
    rows = list(csv.DictReader(Path("results/out/table1.csv").open()))
    cells = {(r["algorithm"], r["variant"]): float(r["hv_percent_of_best"]) for r in rows}
    assert {("smsemoa", "tuned"), ("smsemoa", "default"), ("nsga2", "tuned")} <= set(cells)
    assert all(0 < cells[key] <= 100 for key in cells)
    readme = Path("results/README.md").read_text()
    assert "SMS-EMOA (tuned)" in readme and "SMS-EMOA (default)" in readme
