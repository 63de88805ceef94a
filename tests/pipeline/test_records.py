"""The study's records: each written record reads back equal, and a damaged one is refused with
one DamagedRecord (an InputError) naming its file."""

import json
from dataclasses import replace

import pytest

from flyover.core.errors import InputError
from flyover.pipeline import records
from flyover.pipeline.records import (
    DamagedRecord,
    EvaluationSummary,
    InstanceEntry,
    InstanceIndex,
    ReferenceEntry,
    ReferenceIndex,
    ReferenceResult,
    RunRecord,
    TuningEntry,
    TuningIndex,
)

INSTANCE = InstanceEntry("gen8_v1_s0", "data/instances/gen8_v1_s0.mat", "8x8-1", "8x8", "generated", None, 8, 1, 0)
REFERENCE = ReferenceEntry(
    exact=False,
    method="approx",
    eps=0.01,
    note="n",
    points=3,
    ideal=(1.0, 2.0, 0.5),
    payoff_nadir=(4.0, 8.0, 2.5),
    seconds=1.5,
    bound=((1.0, 0.0, 0.0, 1.0),),
    file="data/reference/gen8_v1_s0.json",
    supported="data/reference/gen8_v1_s0.supported.json",
)
CONFIG = {"algorithm": "nsga2", "pop_size": 20, "cr": 0.9, "mp": 1.0, "mu": None, "mode": "three"}


@pytest.fixture
def scratch(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return tmp_path


def test_every_record_reads_back_what_was_written(scratch):
    index = InstanceIndex((INSTANCE,), ("skipped one",), (), 1.0)
    index.write()
    assert InstanceIndex.read() == index
    ReferenceIndex({INSTANCE.name: REFERENCE}, 2.0).write()
    assert ReferenceIndex.read()[INSTANCE.name] == REFERENCE and REFERENCE.kind == "approximate"
    result = ReferenceResult(REFERENCE, {"instance": INSTANCE.name, "solutions": []}, ((1.0, 2.0, 3.0),))
    result.write(scratch / "cache.json")
    read = ReferenceResult.read(scratch / "cache.json")
    assert read.entry == replace(REFERENCE, file=None, supported=None) and read.supported == result.supported
    entry = TuningEntry((INSTANCE.name,), "data/tuning/nsga2/8x8.json", "run", False, 4, CONFIG, False, 3.0, 3.5)
    tuning = TuningIndex("nsga2", "test_case", "three", {"trials": 4}, {"paper": {"8x8": entry}}, 4.0)
    tuning.write()
    assert TuningIndex.read("nsga2") == tuning and tuning.groups("paper") == {INSTANCE.name: "8x8"}
    runs = (
        RunRecord(INSTANCE.name, "tuned", 1, CONFIG, "data/runs/a.json", "k", "ok", cached=True, seconds=2.0),
        RunRecord(INSTANCE.name, "default", 1, CONFIG, "data/runs/b.json", "k", "failed", error="E: x", seconds=0.1),
    )
    summary = EvaluationSummary("nsga2", 400, 1, "three", runs, 5.0)
    summary.write()
    assert EvaluationSummary.read("nsga2") == summary and summary.to_json()["failed"] == 1


@pytest.mark.parametrize(
    "damage, problem",
    [
        (lambda d: d["instances"]["gen8_v1_s0"].pop("ideal"), "instances.gen8_v1_s0.ideal: missing"),
        (lambda d: d["instances"]["gen8_v1_s0"].update(seconds=float("nan")), "must be a finite number"),
        (lambda d: d["instances"]["gen8_v1_s0"].update(exact="yes"), "exact: must be true or false"),
        (lambda d: d["instances"]["gen8_v1_s0"].update(payoff_nadir=[1, 2]), "payoff_nadir: must be a list of 3"),
        (lambda d: d.update(instances=[]), "instances: must be an object"),
    ],
)
def test_a_damaged_reference_index_is_one_error_naming_its_file(scratch, damage, problem):
    ReferenceIndex({INSTANCE.name: REFERENCE}, 2.0).write()
    path = records.REFERENCE_INDEX
    data = json.loads(path.read_text())
    damage(data)
    path.write_text(json.dumps(data))
    with pytest.raises(DamagedRecord, match=problem) as caught:
        ReferenceIndex.read()
    assert isinstance(caught.value, InputError) and str(caught.value).startswith(f"{path}: ")
    assert "\n" not in str(caught.value)


@pytest.mark.parametrize(
    "config, problem",
    [
        (dict(CONFIG, popsize=20), r"runs\[0\]\.config: 'popsize' is not a field of a run's configuration"),
        ([20, 0.9], r"runs\[0\]\.config: must be an object"),
    ],
)
def test_a_run_configuration_holds_only_a_configurations_fields(scratch, config, problem):
    run = RunRecord(INSTANCE.name, "tuned", 1, CONFIG, "data/runs/a.json", "k", "ok", cached=True, seconds=2.0)
    EvaluationSummary("nsga2", 400, 1, "three", (run,), 5.0).write()
    path = records.layout.evaluation_of("nsga2")
    data = json.loads(path.read_text())
    data["runs"][0]["config"] = config
    path.write_text(json.dumps(data))
    with pytest.raises(DamagedRecord, match=problem):
        EvaluationSummary.read("nsga2")


@pytest.mark.parametrize("text", ["", "{not json", "[1, 2]"])
def test_a_file_that_is_no_record_is_refused(scratch, text):
    (scratch / "index.json").write_text(text)
    with pytest.raises(DamagedRecord, match="index.json: not a JSON"):
        InstanceIndex.read(scratch / "index.json")
    with pytest.raises(DamagedRecord, match="no such file"):
        InstanceIndex.read(scratch / "missing.json")


def test_a_link_at_a_record_in_the_studys_folders_is_one_line_of_damage_never_read(tmp_path, monkeypatch, capsys):
    """A link planted at a cached record was read through ("not a JSON record ...") and then
    replaced by its writer (a second line); a reader that swallowed the error removed it without
    a word. Now the reader names it (not followed, not removed) and the writer replaces it quietly;
    a link no reader named is still replaced in one line."""
    from flyover.core import io
    from flyover.core.io import write_json
    from flyover.pipeline.records import DamagedRecord, read_record

    monkeypatch.setattr(io, "_OWN_FOLDERS", {str(tmp_path / "data")})
    (tmp_path / "data").mkdir()
    outside = tmp_path / "victim.txt"
    outside.write_text('{"a": 1}')
    link = tmp_path / "data" / "TUNED.json"
    link.symlink_to(outside)
    with pytest.raises(
        DamagedRecord, match=r"TUNED.json: a symbolic link \(not followed: replaced, its target left alone\)"
    ):
        read_record(link)
    assert link.is_symlink()  # a reader changes nothing
    write_json(link, {"b": 2})
    assert capsys.readouterr().err == "" and not link.is_symlink() and read_record(link) == {"b": 2}
    assert outside.read_text() == '{"a": 1}'
    other = tmp_path / "data" / "runhistory.json"
    other.symlink_to(outside)
    write_json(other, {"c": 3})
    assert capsys.readouterr().err == f"{other}: a symbolic link: replaced by the file, its target left alone\n"
    elsewhere = tmp_path / "mine.json"  # outside the study's folders a link is the user's: followed
    elsewhere.symlink_to(outside)
    assert read_record(elsewhere) == {"a": 1}
