"""Pipeline stage ``tune@ALGORITHM``: tuned configurations of one algorithm in ``data/tuning/``.

Reads params.yaml's ``tuning`` section (and the shared ``mode``). One tuning per test case (its
instances as the training set) or per instance (``tuning.per``), through ``tuning.tuner.tune``
with the tuning seeds of ``tuning.seeds.tuning_seeds`` (never used by the evaluation stage).

SMAC3's run folder lives in ``data/cache/tuning/ALGORITHM/GROUP-KEY/`` (a persistent DVC
output): KEY hashes the settings and the instances' content, so an interrupted tuning resumes from
its run history, and a finished one is reused as long as nothing it depends on changed. The
stage's output is ``data/tuning/ALGORITHM/GROUP.json`` (TUNED.json) plus ``index.json``.

Each operator set of params.yaml's ``operators`` is tuned in turn: the paper's operators as
above (their keys are what they were before operator sets existed, so their finished tunings are
reused), another set over its components too (``TuningSettings.operators``), its run folder
``GROUP-OPERATORS-KEY/`` and its output ``GROUP.OPERATORS.json``; ``index.json`` lists them by
operator set.
"""

from __future__ import annotations

import json
import shutil
import sys
import threading
import time
from contextlib import contextmanager
from dataclasses import asdict
from pathlib import Path

from flyover.errors import InputError
from flyover.io import write_json
from flyover.pipeline import layout
from flyover.pipeline.cache import code_digest, instance_digest, key
from flyover.pipeline.params import StudyParams, run_stage
from flyover.pipeline.progress import stage_progress

INSTANCES = layout.index(layout.INSTANCES)
REFERENCE = layout.index(layout.REFERENCE)
CACHE = layout.TUNING_CACHE
OUT = layout.TUNING
# The sources a tuning's result depends on (a change there starts a new tuning).
TUNING_CODE = (
    "tuning",
    "solvers/emo",
    "solvers/objectives.py",
    "solvers/indicators.py",
    "solvers/paths.py",
    "solvers/exact",
    "instances/model.py",
    "instances/paths.py",
    "instances/constants.py",
)


def groups(params: StudyParams) -> dict[str, list[dict]]:
    """Training sets: test case -> its instances, or instance -> itself; only those holding an
    instance studied (all, or those of ``only``)."""
    out: dict[str, list[dict]] = {}
    for item in json.loads(INSTANCES.read_text())["instances"]:
        name = item["group"] if params.tuning.per == "test_case" else item["name"]
        out.setdefault(name, []).append(item)
    return {name: items for name, items in out.items() if any(i.get("studied", True) for i in items)}


def settings_for(params: StudyParams, algorithm: str, group: str, items: list[dict], operators: str = "paper"):
    from flyover.instances.constants import DEFAULT
    from flyover.instances.matfile import load
    from flyover.tuning.seeds import tuning_seeds
    from flyover.tuning.tuner import TuningSettings

    reference = json.loads(REFERENCE.read_text())["instances"]
    tuning = params.tuning
    fields = dict(
        algorithm=algorithm,
        instances=tuple(i["file"] for i in items),
        evaluations=tuning.evaluations,
        trials=tuning.trials,
        objectives=tuple(tuning.objectives),
        seeds=tuple(tuning_seeds(tuning.seeds)),
        mode=params.mode,
        ranges={k: tuple(v) for k, v in tuning.ranges.items()},
        per=tuning.per,
        references=tuple(reference[i["name"]]["file"] for i in items),
        workers=tuning.workers,
        dask_scheduler=tuning.dask_scheduler,
        boxes=tuple(
            (i["file"], (tuple(reference[i["name"]]["ideal"]), tuple(reference[i["name"]]["payoff_nadir"])))
            for i in items
        ),
        supported=tuple(
            (i["file"], reference[i["name"]]["supported"]) for i in items if reference[i["name"]].get("supported")
        ),
    )
    if operators != "paper":  # a paper tuning's key is what it was before operator sets existed
        fields["operators"] = operators
    digests = [instance_digest(load(i["file"])) for i in items]
    exact = [reference[i["name"]]["exact"] for i in items]
    same = {k: v for k, v in fields.items() if k not in ("workers", "dask_scheduler", "boxes", "supported")}
    run_key = key(
        settings=same, instances=digests, exact=exact, code=code_digest(TUNING_CODE), constants=DEFAULT.as_dict()
    )
    run_dir = CACHE / algorithm / ("-".join([group, run_key] if operators == "paper" else [group, operators, run_key]))
    return TuningSettings(run_dir=str(run_dir), **fields)


def tuned_file(algorithm: str, group: str, operators: str = "paper") -> Path:
    """The stage's output for one training set and operator set."""
    return OUT / algorithm / (f"{group}.json" if operators == "paper" else f"{group}.{operators}.json")


def tune_group(
    params: StudyParams, algorithm: str, group: str, items: list[dict], progress=None, operators: str = "paper"
) -> dict:
    from flyover.io import atomic_path
    from flyover.tuning.tuner import tune

    settings = settings_for(params, algorithm, group, items, operators)
    finished = Path(settings.run_dir) / "TUNED.json"
    started = time.perf_counter()
    cached = finished.exists()
    if not cached:
        Path(settings.run_dir).mkdir(parents=True, exist_ok=True)
        if progress is None:
            tune(settings, out=finished, progress=sys.stderr.isatty())
        else:
            with _trials_followed(settings, progress):  # the study's line stands for the tuner's
                tune(settings, out=finished, progress=False)
    target = tuned_file(algorithm, group, operators)
    target.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(target) as partial:
        shutil.copyfile(finished, partial)
    tuned = json.loads(target.read_text())
    return {
        "instances": [i["name"] for i in items],
        "file": str(target),
        "run_dir": settings.run_dir,
        "cached": cached,
        "trials": tuned.get("trials"),
        "incumbent": tuned.get("incumbent"),
        "hv_all_zero": bool(tuned.get("hv_all_zero", False)),
        "tuning_seconds": tuned.get("seconds"),
        "seconds": time.perf_counter() - started,
    }


@contextmanager
def _trials_followed(settings, progress, every: float = 2.0):
    """Count the tuning's finished trials (the lines of its journal) into ``progress`` while it runs."""
    from flyover.tuning.tuner import JOURNAL, SMAC_FOLDER

    journal = Path(settings.run_dir) / SMAC_FOLDER / str(settings.resolved_smac_seed) / JOURNAL
    stop, base = threading.Event(), progress.done

    def follow():
        while not stop.wait(every):
            try:
                with journal.open("rb") as lines:
                    trials = sum(1 for _ in lines)
            except OSError:
                continue
            progress.advance(min(trials, settings.trials) - (progress.done - base))

    thread = threading.Thread(target=follow, daemon=True)
    thread.start()
    try:
        yield
    finally:
        stop.set()
        thread.join()


def run_all(params: StudyParams, algorithm: str) -> dict:
    from flyover.tuning.tuner import HV_ZERO_WARNING

    started = time.perf_counter()
    out = OUT / algorithm
    if out.exists():
        shutil.rmtree(out)
    by_operators, training_sets = {}, groups(params)
    trials = params.tuning.trials * len(training_sets) * len(params.operators)
    with stage_progress(params, f"tune@{algorithm}", trials) as progress:
        for operators in params.operators:
            summary = by_operators[operators] = {}
            for group, items in training_sets.items():
                before = progress.done
                summary[group] = tune_group(params, algorithm, group, items, progress, operators)
                progress.advance(params.tuning.trials - (progress.done - before))
                entry, what = summary[group], f"tune@{algorithm}: {group} ({operators} operators)"
                progress.say(
                    f"{what}: {entry['trials']} trials{' (cached)' if entry['cached'] else ''}, "
                    f"incumbent {entry['incumbent']}"
                )
                if entry["hv_all_zero"]:
                    progress.say(f"{what}: warning: {HV_ZERO_WARNING}")
    index = {
        "algorithm": algorithm,
        "per": params.tuning.per,
        "mode": params.mode,
        "tuning": asdict(params.tuning),
        "operators": by_operators,
        "seconds": time.perf_counter() - started,
    }
    write_json(out / "index.json", index)
    return index


def main(params: StudyParams, argv) -> None:
    if len(argv) != 1 or argv[0] not in params.algorithms:
        raise InputError(
            f"usage: python -m flyover.pipeline.stages.tune ALGORITHM (one of {', '.join(params.algorithms)})"
        )
    run_all(params, argv[0])


if __name__ == "__main__":
    sys.exit(run_stage("tune", main))
