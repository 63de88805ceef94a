"""The random configurator in the study: its setting, variants, records, seeds, plan and report
table, on small inputs (no tuning runs)."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from flyover.core.errors import InputError
from flyover.pipeline.params import load, parse
from flyover.reports import variants

ROOT = Path(__file__).resolve().parents[2]
RAW = yaml.safe_load((ROOT / "params.yaml").read_text())


@pytest.fixture
def scratch(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return tmp_path


# ---- the setting ---------------------------------------------------------------------------------


def test_configurators_default_to_mac_and_a_profile_can_add_random():
    assert parse(copy.deepcopy(RAW), "paper").tuning.configurators == ("mac",)
    assert parse(copy.deepcopy(RAW), "quick").tuning.configurators == ("mac", "random")
    raw = copy.deepcopy(RAW)
    raw["profiles"]["paper"]["tuning"]["configurators"] = ["mac", "random"]
    assert parse(raw, "paper").tuning.configurators == ("mac", "random")


@pytest.mark.parametrize(
    "value, said",
    [(["mac", "smac"], "smac"), (["random"], "include mac"), (["mac", "mac"], "twice"), ("mac", "list"), ([], "list")],
)
def test_the_params_check_refuses_a_configurator_list_the_tuner_would_not_take(value, said):
    raw = copy.deepcopy(RAW)
    raw["tuning"]["configurators"] = value
    raw["profiles"]["quick"]["tuning"].pop("configurators", None)
    with pytest.raises(InputError) as refused:
        parse(raw, "quick")
    assert "tuning.configurators" in str(refused.value) and said in str(refused.value)


def test_every_consumer_follows_the_configurator_table():
    """One entry per configurator (tuning.configurators): the tuner's facade, TUNED.json's facade
    name, the command line's help and check, the params check, the variants, the configurator
    table's columns and the figures' colours all read it."""
    from flyover.reports import configurators as table
    from flyover.reports.figures import CONFIGURATOR_COLOURS
    from flyover.tuning import tuner
    from flyover.tuning.cli import register
    from flyover.tuning.configurators import CONFIGURATORS, DEFAULT_CONFIGURATOR, TABLE

    assert DEFAULT_CONFIGURATOR == "mac" and CONFIGURATORS == ("mac", "random")
    assert variants.CONFIGURATORS == tuner.CONFIGURATORS == CONFIGURATORS
    assert table.SOURCES == (*CONFIGURATORS, "default") and len(table.PAIRS) == 3
    assert CONFIGURATOR_COLOURS == {name: entry.colour for name, entry in TABLE.items()}
    assert [variants.source(name).label for name in CONFIGURATORS] == ["tuned", "random-tuned"]
    for entry in TABLE.values():  # each names a facade function of the tuner
        assert callable(getattr(tuner, entry.facade.rpartition(":")[2]))
    import argparse

    parser = argparse.ArgumentParser()
    register(parser.add_subparsers())
    [tune] = parser._subparsers._group_actions[0].choices.values()
    [option] = [a for a in tune._actions if "--configurator" in a.option_strings]
    assert option.default == "mac" and all(f"{name}: " in option.help for name in CONFIGURATORS)


# ---- the variants --------------------------------------------------------------------------------


def test_random_variants_are_derived_by_variant_and_source():
    paper, flyover = (
        variants.Variant(variants.operator_set("paper"), variants.source("random")),
        variants.Variant(variants.operator_set("flyover"), variants.source("random")),
    )
    assert (paper.name, flyover.name) == ("random", "flyover_random")
    assert paper.column("nsga2") == "nsga2_random" and paper.run_file(3) == "random-s3.json"
    assert paper.tuned_file("T1") == "T1.random.json" and flyover.tuned_file("T1") == "T1.flyover.random.json"
    assert paper.run_folder("T1", "K") == "T1-random-K" and flyover.run_folder("T1", "K") == "T1-flyover-random-K"
    # SMAC3's own keep the names they had
    mac = variants.tuned("flyover")
    assert (mac.tuned_file("T1"), mac.run_folder("T1", "K")) == ("T1.flyover.json", "T1-flyover-K")
    assert variants.named("flyover_random") == flyover and paper.tuned and paper.block_label != mac.block_label
    assert variants.variants(["paper"]) == ("tuned", "default")
    assert variants.variants(["paper", "flyover"], ["mac", "random"]) == (
        "tuned",
        "default",
        "random",
        "flyover_tuned",
        "flyover_default",
        "flyover_random",
    )


def test_table_one_gets_the_random_columns_only_where_random_ran():
    from flyover.pipeline.stages.report import table_one_variants

    assert table_one_variants(["paper", "flyover"]) == ("tuned", "default", "flyover_tuned")
    assert table_one_variants(["paper", "flyover"], ["mac", "random"]) == (
        "tuned",
        "default",
        "flyover_tuned",
        "random",
        "flyover_random",
    )


# ---- the seeds -----------------------------------------------------------------------------------


@pytest.mark.parametrize("profile", ["quick", "paper", "tiny"])
def test_no_two_tunings_of_a_profile_share_a_smac_seed(profile, monkeypatch):
    """Every tuning the tune stage makes (algorithm, operator set, configurator, training set),
    with the tag it passes (the profile): all SMAC3 seeds distinct, and none shared with another
    profile's tuning of the same thing."""
    from flyover.pipeline.plan import planned_instances
    from flyover.tuning.tuner import TuningSettings

    monkeypatch.chdir(ROOT)
    params = load(ROOT / "params.yaml", profile)
    groups: dict = {}
    for item in planned_instances(params)[0]:
        groups.setdefault(item.group, []).append(f"data/instances/{item.name}.mat")
    seeds = {}
    for algorithm in params.algorithms:
        for variant in variants.tuned_by(params.operators, ["mac", "random"]):
            for group, files in groups.items():
                settings = TuningSettings(
                    algorithm,
                    tuple(files),
                    100,
                    "run",
                    operators=variant.operators.name,
                    configurator=variant.source.name,
                    tag=profile,
                )
                seeds[(algorithm, variant.name, group)] = settings.resolved_smac_seed
                other = TuningSettings(**{**settings.__dict__, "tag": "another"})
                assert other.resolved_smac_seed != settings.resolved_smac_seed
    assert len(seeds) > 1 and len(set(seeds.values())) == len(seeds)


def test_the_tune_stage_tags_its_tunings_and_keeps_the_configurators_apart(scratch):
    from flyover.pipeline.stages.instances import build as build_instances
    from flyover.pipeline.stages.reference import build as build_reference
    from flyover.pipeline.stages.tune import groups, settings_for, tuned_file

    raw = copy.deepcopy(RAW)
    raw["profiles"]["tiny"]["instances"].update(generated={"sizes": [8], "versions": [1]})
    params = parse(raw, "tiny")
    build_instances(params)
    build_reference(params)
    ((group, items),) = groups(params).items()
    mac = settings_for(params, "nsga2", group, items, "paper")
    random = settings_for(params, "nsga2", group, items, "paper", "random")
    assert mac.configurator == "mac" and random.configurator == "random" and mac.tag == random.tag == "tiny"
    assert mac.resolved_smac_seed != random.resolved_smac_seed
    assert Path(mac.run_dir).name.startswith(f"{group}-") and Path(random.run_dir).name.startswith(f"{group}-random-")
    assert Path(mac.run_dir).name.split("-")[-1] != Path(random.run_dir).name.split("-")[-1]  # the keys differ
    assert tuned_file("nsga2", group).name == f"{group}.json"
    assert tuned_file("nsga2", group, "paper", "random").name == f"{group}.random.json"


# ---- the records ---------------------------------------------------------------------------------

TRAJECTORY = [
    {"trials": 1, "hv_ratio": 0.5, "igd_plus": 0.2, "count": 9.0, "config_trials": 1, "config": {"pop_size": 100}},
    {"trials": 4, "hv_ratio": 0.7, "igd_plus": 0.1, "count": 12.0, "config_trials": 2, "config": {"pop_size": 50}},
]


def test_a_tuned_file_reads_with_what_the_tuning_did_and_an_old_one_as_smac3s(scratch):
    from flyover.pipeline.records import DamagedRecord, TunedConfiguration

    base = {"incumbent": {"pop_size": 50}, "trials": 4, "seconds": 1.0}
    Path("old.json").write_text(json.dumps(base))
    old = TunedConfiguration.read("old.json")
    assert old.configurator == "mac" and old.hv_zero_share is None and old.trajectory == ()
    new = dict(
        base,
        configurator="random",
        smac_seed=123,
        hv_zero_share=0.0,
        exact_hv_zero_share=1.0,
        configurations=3,
        trials_per_configuration={"min": 1, "median": 1.0, "max": 2, "mean": 1.33, "histogram": {"1": 2, "2": 1}},
        trajectory=TRAJECTORY,
    )
    Path("new.json").write_text(json.dumps(new))
    read = TunedConfiguration.read("new.json")
    assert (read.configurator, read.smac_seed, read.configurations) == ("random", 123, 3)
    assert [p.trials for p in read.trajectory] == [1, 4] and read.trajectory[1].hv_ratio == 0.7
    assert read.trials_per_configuration.mean == 1.33 and read.trials_per_configuration.histogram == {"1": 2, "2": 1}
    per = dict(new["trials_per_configuration"], histogram={"1": "two"})
    Path("bad.json").write_text(json.dumps(dict(new, trials_per_configuration=per)))
    with pytest.raises(DamagedRecord, match="trials_per_configuration.histogram.1"):
        TunedConfiguration.read("bad.json")
    Path("bad.json").write_text(json.dumps(dict(new, trajectory=[{"trials": "x"}])))
    with pytest.raises(DamagedRecord, match="trajectory.0"):
        TunedConfiguration.read("bad.json")


def test_the_tuning_index_keeps_the_mac_layout_and_lists_the_other_configurators(scratch):
    from flyover.pipeline.records import TuningEntry, TuningIndex

    mac = TuningEntry(("a",), "T1.json", "run", False, 4, {"pop_size": 50}, False, 1.0, 1.0, "mac", 7, 0.0, 3, 1.3)
    random = TuningEntry(("a",), "T1.random.json", "r", False, 4, {"pop_size": 60}, False, 1.0, 1.0, "random", 8)
    index = TuningIndex(
        "nsga2", "test_case", "three", {}, {"paper": {"T1": mac}}, 2.0, {"random": {"paper": {"T1": random}}}
    )
    index.write()
    assert TuningIndex.read("nsga2") == index
    written = json.loads(TuningIndex.path("nsga2").read_text())
    assert written["operators"]["paper"]["T1"]["file"] == "T1.json"  # SMAC3's where they always were
    assert index.tunings("paper", "random")["T1"] == random and index.groups("paper", "random") == {"a": "T1"}
    assert [(c, o, g) for c, o, g, _ in index.entries()] == [("mac", "paper", "T1"), ("random", "paper", "T1")]
    alone = TuningIndex("nsga2", "test_case", "three", {}, {"paper": {"T1": mac}})
    assert "configurators" not in alone.to_json()


def test_the_stage_warns_of_hv_zero_only_where_the_share_says_so():
    from flyover.tuning.results import HV_ZERO_WARNING, hv_zero_warning

    assert hv_zero_warning(0.0) is None and hv_zero_warning(0.049) is None and hv_zero_warning(None) is None
    assert hv_zero_warning(1.0) == HV_ZERO_WARNING and "50 %" in hv_zero_warning(0.5)
    source = (ROOT / "flyover/pipeline/stages/tune.py").read_text()
    assert "hv_zero_warning(entry.hv_zero_share)" in source and "hv_all_zero:" not in source


# ---- the configurator table ----------------------------------------------------------------------


def _fixture():
    from flyover.reports.tables import InstanceRow

    rows = [InstanceRow("a", "T1-1", "T1", False), InstanceRow("b", "T1-2", "T1", False)]
    rng = np.random.default_rng(0)
    hv, percent = {}, {}
    for name in ("a", "b"):
        hv[name] = {
            ("nsga2", "tuned"): list(0.9 + 0.01 * rng.random(6)),
            ("nsga2", "random"): list(0.5 + 0.01 * rng.random(6)),
            ("nsga2", "default"): list(0.5 + 0.01 * rng.random(6)),
        }
        percent[name] = {k: [100 * v for v in values] for k, values in hv[name].items()}
    return rows, hv, percent


def test_the_configurator_table_tests_mac_random_and_default_with_holm():
    from flyover.reports.configurators import PAIRS, configurator_csv, configurator_markdown, configurator_table
    from flyover.reports.stats import holm, ranksum

    rows, hv, percent = _fixture()
    (row,) = configurator_table(rows, ["nsga2"], ["paper"], hv, percent)
    assert (row.algorithm, row.operators, row.test_case) == ("nsga2", "paper", "T1")
    assert row.hv["mac"].n == 12 and row.hv["mac"].median > 0.9 and row.hv_percent["random"].median < 51
    raw = [
        ranksum(hv["a"][("nsga2", x)] + hv["b"][("nsga2", x)], hv["a"][("nsga2", y)] + hv["b"][("nsga2", y)])[1]
        for x, y in (("tuned", "random"), ("tuned", "default"), ("random", "default"))
    ]
    expected = holm(raw)  # one family: the table's three tests
    assert [row.tests[p].p_holm for p in PAIRS] == pytest.approx(list(expected))
    assert row.tests[("mac", "random")].verdict == "mac" and row.tests[("mac", "default")].verdict == "mac"
    assert row.tests[("random", "default")].verdict == "none"  # random is no better than default here
    assert "nsga2" in configurator_csv([row]) and "(mac)" in configurator_markdown([row])


def test_repeated_incumbents_are_named():
    from flyover.reports.configurators import TuningRow, repeated_incumbents

    same = {"pop_size": 288, "cr": 0.868}
    a = TuningRow("spea2", "paper", "mac", "T1", 100, 10, 10.0, 0.0, 1, same)
    b = TuningRow("nsga3", "paper", "mac", "T1", 100, 10, 10.0, 0.0, 2, dict(same))
    c = TuningRow("nsga2", "paper", "mac", "T1", 100, 10, 10.0, 0.0, 3, {"pop_size": 100})
    assert repeated_incumbents([a, b, c]) == [(a, b)]


def test_the_tuning_curve_figure_draws_both_configurators(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import pandas as pd

    from flyover.reports.figures import save, tuning_curve_figure

    curves = pd.DataFrame(
        [
            {"algorithm": "nsga2", "operators": "paper", "group": "T1", "configurator": c, "trials": t, "cost": v}
            for c in ("mac", "random")
            for t, v in ((1, 0.5), (5, 0.3))
        ]
    )
    fig = tuning_curve_figure(curves, ["nsga2"])
    labels = {line.get_label() for line in fig.axes[0].get_lines()}
    assert labels == {"mac", "random"}
    assert save(fig, tmp_path, "curves")[0].exists()
