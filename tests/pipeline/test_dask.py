"""The reference and evaluation stages on a Dask cluster (a scheduler and two worker processes
over TCP, started here): the same files as the local run, and the runs really ran on the workers."""

from __future__ import annotations

import copy
import json
import shutil
from pathlib import Path

import pytest
import yaml

from flyover.pipeline.params import parse

ROOT = Path(__file__).resolve().parents[2]
RAW = yaml.safe_load((ROOT / "params.yaml").read_text())


def _params(scheduler=None):
    raw = copy.deepcopy(RAW)
    raw["profiles"]["tiny"]["instances"]["generated"] = {"sizes": [8], "versions": [1, 2]}
    raw["tuning"]["dask_scheduler"] = scheduler
    raw["operators"] = ["paper"]  # the cluster runs any run alike; one operator set keeps the test short
    return parse(raw, "tiny")


def _tuned_by_hand(algorithm: str, items) -> None:
    """The tuning stage's two files, with a configuration other than the default."""
    folder = Path("data/tuning") / algorithm
    folder.mkdir(parents=True)
    from flyover.pipeline.records import TuningEntry, TuningIndex

    group = items[0].group
    incumbent = {"pop_size": 30, "cr": 0.7, "mp": 0.5, "mu": 0.2}
    (folder / f"{group}.json").write_text(json.dumps({"incumbent": incumbent}))
    entry = TuningEntry(
        tuple(i.name for i in items), str(folder / f"{group}.json"), "run", True, 1, incumbent, False, 1.0, 1.0
    )
    TuningIndex(algorithm, "test_case", "three", {}, {"paper": {group: entry}}).write()


def _without_timings(value):
    if isinstance(value, dict):
        return {k: _without_timings(v) for k, v in value.items() if not k.endswith("seconds") and k != "cached"}
    if isinstance(value, list):
        return [_without_timings(v) for v in value]
    return value


def _outputs(folder: Path) -> dict:
    return {
        str(f.relative_to(folder)): _without_timings(json.loads(f.read_text())) for f in sorted(folder.rglob("*.json"))
    }


@pytest.fixture
def scratch(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return tmp_path


def test_reference_and_evaluation_stages_give_the_same_files_on_a_dask_cluster(scratch):
    from distributed import Client, LocalCluster

    from flyover.pipeline.stages import evaluate, reference
    from flyover.pipeline.stages.instances import build as build_instances

    items = build_instances(_params()).instances
    reference.build(_params())
    _tuned_by_hand("nsga2", items)
    local_summary = evaluate.run_all(_params(), "nsga2")
    local = {"reference": _outputs(Path("data/reference")), "runs": _outputs(Path("data/runs"))}
    assert not local_summary.failed and len(local["runs"]) == 2 * 2 * 2
    shutil.rmtree("data/runs")
    shutil.rmtree("data/cache/reference")

    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", protocol="tcp", dashboard_address=":0"
    ) as cluster:
        params = _params(cluster.scheduler_address)
        reference.build(params)
        summary = evaluate.run_all(params, "nsga2")
        with Client(cluster.scheduler_address) as client:
            ran = client.run_on_scheduler(lambda dask_scheduler: sorted(dask_scheduler.task_prefixes))
    assert {"compute", "computed"} <= set(ran)  # the runs and the fronts were the workers' tasks
    assert _outputs(Path("data/reference")) == local["reference"]
    assert _outputs(Path("data/runs")) == local["runs"]
    assert _without_timings(summary.to_json()["runs"]) == _without_timings(local_summary.to_json()["runs"])

    again = evaluate.run_all(params, "nsga2")  # all cached: nothing is sent to the cluster
    assert all(r.cached for r in again.runs)


def test_a_malformed_scheduler_address_is_one_input_error(scratch):
    from flyover.core.errors import InputError
    from flyover.pipeline.cluster import map_unordered

    with pytest.raises(InputError, match="cannot use the Dask scheduler notaurl"):
        list(map_unordered(abs, [1], "notaurl"))
