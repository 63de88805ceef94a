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

import shutil
import sys
import threading
import time
from contextlib import contextmanager
from dataclasses import asdict
from pathlib import Path

from flyover.core.errors import InputError
from flyover.pipeline import layout
from flyover.pipeline.cache import code_digest, instance_digest, key
from flyover.pipeline.params import StudyParams
from flyover.pipeline.progress import stage_progress
from flyover.pipeline.records import (
    InstanceEntry,
    InstanceIndex,
    ReferenceIndex,
    TunedConfiguration,
    TuningEntry,
    TuningIndex,
)
from flyover.pipeline.sources import closure
from flyover.pipeline.stage import run_stage
from flyover.reports import variants
from flyover.solvers.emo.components import ORIGINAL

INSTANCES = layout.index(layout.INSTANCES)
REFERENCE = layout.index(layout.REFERENCE)
CACHE = layout.TUNING_CACHE
OUT = layout.TUNING
# The sources a tuning's result depends on: what tuning.tuner.tune runs (a change there starts
# a new tuning).
TUNING_CODE = closure("flyover.tuning.tuner")


def groups(params: StudyParams) -> dict[str, list[InstanceEntry]]:
    """Training sets: test case -> its instances, or instance -> itself; only those holding an
    instance studied (all, or those of ``only``)."""
    out: dict[str, list[InstanceEntry]] = {}
    for item in InstanceIndex.read(INSTANCES).instances:
        out.setdefault(item.group if params.tuning.per == "test_case" else item.name, []).append(item)
    return {name: items for name, items in out.items() if any(i.studied for i in items)}


def settings_for(
    params: StudyParams, algorithm: str, group: str, items: list[InstanceEntry], operators: str = ORIGINAL
):
    from flyover.instances.constants import DEFAULT
    from flyover.instances.matfile import load
    from flyover.tuning.seeds import tuning_seeds
    from flyover.tuning.tuner import TuningSettings

    index = ReferenceIndex.read(REFERENCE)
    reference = [index[i.name] for i in items]
    tuning = params.tuning
    variant = variants.tuned(operators)
    fields: dict = dict(
        algorithm=algorithm,
        instances=tuple(i.file for i in items),
        evaluations=tuning.evaluations,
        trials=tuning.trials,
        objectives=tuple(tuning.objectives),
        seeds=tuple(tuning_seeds(tuning.seeds)),
        mode=params.mode,
        ranges={k: tuple(v) for k, v in tuning.ranges.items()},
        per=tuning.per,
        references=tuple(r.file for r in reference),
        workers=tuning.workers,
        dask_scheduler=tuning.dask_scheduler,
        boxes=tuple((i.file, r.box) for i, r in zip(items, reference)),
        supported=tuple((i.file, r.supported) for i, r in zip(items, reference) if r.supported),
    )
    if not variant.operators.original:  # a paper tuning's key is what it was before operator sets existed
        fields["operators"] = operators
    digests = [instance_digest(load(i.file)) for i in items]
    exact = [r.exact for r in reference]
    same = {k: v for k, v in fields.items() if k not in ("workers", "dask_scheduler", "boxes", "supported")}
    run_key = key(
        settings=same, instances=digests, exact=exact, code=code_digest(TUNING_CODE), constants=DEFAULT.as_dict()
    )
    return TuningSettings(run_dir=str(CACHE / algorithm / variant.run_folder(group, run_key)), **fields)


def tuned_file(algorithm: str, group: str, operators: str = ORIGINAL) -> Path:
    """The stage's output for one training set and operator set."""
    return OUT / algorithm / variants.tuned(operators).tuned_file(group)


def tune_group(
    params: StudyParams,
    algorithm: str,
    group: str,
    items: list[InstanceEntry],
    progress=None,
    operators: str = ORIGINAL,
) -> TuningEntry:
    from flyover.core.io import atomic_path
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
    tuned = TunedConfiguration.read(target)
    return TuningEntry(
        instances=tuple(i.name for i in items),
        file=str(target),
        run_dir=settings.run_dir,
        cached=cached,
        trials=tuned.trials,
        incumbent=tuned.incumbent,
        hv_all_zero=tuned.hv_all_zero,
        tuning_seconds=tuned.seconds,
        seconds=time.perf_counter() - started,
    )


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


def run_all(params: StudyParams, algorithm: str) -> TuningIndex:
    from flyover.tuning.tuner import HV_ZERO_WARNING

    started = time.perf_counter()
    out = OUT / algorithm
    if out.exists():
        shutil.rmtree(out)
    by_operators: dict = {}
    training_sets = groups(params)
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
                    f"{what}: {entry.trials} trials{' (cached)' if entry.cached else ''}, incumbent {entry.incumbent}"
                )
                if entry.hv_all_zero:
                    progress.say(f"{what}: warning: {HV_ZERO_WARNING}")
    index = TuningIndex(
        algorithm, params.tuning.per, params.mode, asdict(params.tuning), by_operators, time.perf_counter() - started
    )
    index.write()
    return index


def main(params: StudyParams, argv) -> None:
    if len(argv) != 1 or argv[0] not in params.algorithms:
        raise InputError(
            f"usage: python -m flyover.pipeline.stages.tune ALGORITHM (one of {', '.join(params.algorithms)})"
        )
    run_all(params, argv[0])


if __name__ == "__main__":
    sys.exit(run_stage("tune", main))
