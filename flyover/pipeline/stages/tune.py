"""Pipeline stage ``tune@ALGORITHM``: tuned configurations of one algorithm in ``data/tuning/``.

Reads params.yaml's ``tuning`` section (and the shared ``mode``). One tuning per test case (its
instances as the training set) or per instance (``tuning.per``), through ``tuning.tuner.tune``
with the tuning seeds of ``tuning.seeds.tuning_seeds`` (never used by the evaluation stage).

SMAC3's run folder lives in ``data/cache/tuning/ALGORITHM/GROUP-KEY/`` (a persistent DVC
output): KEY hashes the settings and the instances' content, so an interrupted tuning resumes from
its run history, and a finished one is reused as long as nothing it depends on changed. Beside
the run folders, ``GROUP[-OPERATORS]-box-KEY.json`` keeps the tuning box that the MAC and the random
tuning of one training set share (KEY: what the pilot runs depend on). The stage's output is
``data/tuning/ALGORITHM/GROUP.json`` (TUNED.json) plus ``index.json``.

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
from collections.abc import Mapping
from contextlib import contextmanager
from dataclasses import asdict
from pathlib import Path
from typing import Any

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
from flyover.solvers.emo.components import ORIGINAL, operator_set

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
    params: StudyParams,
    algorithm: str,
    group: str,
    items: list[InstanceEntry],
    operators: str = ORIGINAL,
    configurator: str = variants.MAC.name,
):
    from flyover.instances.constants import DEFAULT
    from flyover.instances.matfile import load
    from flyover.tuning.seeds import tuning_seeds
    from flyover.tuning.tuner import TuningSettings

    index = ReferenceIndex.read(REFERENCE)
    reference = [index[i.name] for i in items]
    tuning = params.tuning
    variant = _variant(operators, configurator)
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
        configurator=configurator,
        tag=params.profile,  # SMAC3's seed derives from it too: the profiles' tunings are independent
    )
    if not variant.operators.original:  # a paper tuning's key is what it was before operator sets existed
        fields["operators"] = operators
    digests = [instance_digest(load(i.file)) for i in items]
    exact = [r.exact for r in reference]
    same = {k: v for k, v in fields.items() if k not in ("workers", "dask_scheduler", "boxes", "supported")}
    run_key = key(
        settings=same, instances=digests, exact=exact, code=code_digest(TUNING_CODE), constants=DEFAULT.as_dict()
    )
    # the MAC and the random tuning of this algorithm, operator set and training set share one
    # tuning box and its pilot runs: only what the pilots depend on enters its key
    pilots = {name: fields[name] for name in ("algorithm", "instances", "evaluations", "mode", "references")}
    pilot_key = key(
        pilots=dict(pilots, operators=operators),
        instances=digests,
        exact=exact,
        code=code_digest(TUNING_CODE),
        constants=DEFAULT.as_dict(),
    )
    return TuningSettings(
        run_dir=str(CACHE / algorithm / variant.run_folder(group, run_key)),
        shared_box=str(CACHE / algorithm / variant.box_file(group, pilot_key)),
        **fields,
    )


def _variant(operators: str, configurator: str) -> variants.Variant:
    return variants.Variant(operator_set(operators), variants.source(configurator))


def tuned_file(algorithm: str, group: str, operators: str = ORIGINAL, configurator: str = variants.MAC.name) -> Path:
    """The stage's output for one training set, operator set and configurator."""
    return OUT / algorithm / _variant(operators, configurator).tuned_file(group)


def tune_group(
    params: StudyParams,
    algorithm: str,
    group: str,
    items: list[InstanceEntry],
    progress=None,
    operators: str = ORIGINAL,
    configurator: str = variants.MAC.name,
) -> TuningEntry:
    from flyover.core.io import atomic_path
    from flyover.tuning.tuner import DamagedRunFolder, OtherSettings

    settings = settings_for(params, algorithm, group, items, operators, configurator)
    finished = Path(settings.run_dir) / "TUNED.json"
    started = time.perf_counter()
    tuned = _finished(finished, settings, progress)
    cached = tuned is not None
    if not cached:
        Path(settings.run_dir).mkdir(parents=True, exist_ok=True)
        try:
            _tune(settings, finished, progress)
        except (DamagedRunFolder, OtherSettings) as error:  # its trials cannot be trusted: the tuning starts again
            # (the folder is named by the settings' key: settings of another tuning in it were edited)
            say(progress, f"tune@{algorithm}: {error} (damaged: the tuning starts again)")
            shutil.rmtree(settings.run_dir)
            Path(settings.run_dir).mkdir(parents=True)
            _tune(settings, finished, progress)
        tuned = TunedConfiguration.read(finished)  # checked before it is copied
    assert tuned is not None
    target = tuned_file(algorithm, group, operators, configurator)
    target.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(target) as partial:
        shutil.copyfile(finished, partial)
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
        configurator=tuned.configurator,
        smac_seed=tuned.smac_seed,
        hv_zero_share=tuned.hv_zero_share,
        configurations=tuned.configurations,
        trials_per_configuration=None
        if tuned.trials_per_configuration is None
        else tuned.trials_per_configuration.mean,
    )


def _finished(path: Path, settings, progress=None) -> TunedConfiguration | None:
    """The finished tuning's TUNED.json, or None when there is none or it is damaged (named in
    one line, then made again: a rerun of the tuning continues from its run history). Damaged is
    also a file of another tuning (algorithm, configurator, SMAC3 seed) and an incumbent that is
    none of the configurations its trial journal ran."""
    algorithm = settings.algorithm
    if not path.exists() and not path.is_symlink():
        return None
    try:
        tuned = TunedConfiguration.read(path)
    except InputError as error:
        say(progress, f"tune@{algorithm}: {error} (damaged: made again from the run folder)")
        return None
    problem = _not_this_tuning(tuned, settings)
    if problem is not None:
        say(progress, f"tune@{algorithm}: {path}: {problem} (damaged: made again from the run folder)")
        return None
    return tuned


def _not_this_tuning(tuned: TunedConfiguration, settings) -> str | None:
    from flyover.tuning.resume import JOURNAL, read_journal
    from flyover.tuning.space import to_run_values
    from flyover.tuning.tuner import SMAC_FOLDER

    if tuned.incumbent.get("algorithm") != settings.algorithm or tuned.trials is None or tuned.trials < 1:
        return f"not a finished tuning of {settings.algorithm}"
    if tuned.configurator != settings.configurator or tuned.smac_seed != settings.resolved_smac_seed:
        return (
            f"is the tuning of {tuned.configurator} with SMAC3 seed {tuned.smac_seed}, not of "
            f"{settings.configurator} with seed {settings.resolved_smac_seed}"
        )
    journal = Path(settings.run_dir) / SMAC_FOLDER / str(settings.resolved_smac_seed) / JOURNAL
    ran = [to_run_values(e["config"], settings.algorithm, settings.mode) for e in read_journal(journal)]
    if not any(_same_configuration(tuned.incumbent, config) for config in ran):
        return "its incumbent is none of the configurations its trials ran"
    return None


def _same_configuration(incumbent: Mapping[str, Any], ran: Mapping[str, Any]) -> bool:
    return all(incumbent.get(name) == value for name, value in ran.items())


def _tune(settings, finished: Path, progress) -> None:
    from flyover.tuning.tuner import tune

    if progress is None:
        tune(settings, out=finished, progress=sys.stderr.isatty())
    else:
        with _trials_followed(settings, progress):  # the study's line stands for the tuner's
            tune(settings, out=finished, progress=False)


def say(progress, line: str) -> None:
    """One line of the stage's, above the study's progress line when there is one."""
    if progress is None:
        print(line, flush=True)
    else:
        progress.say(line)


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
    from flyover.tuning.results import hv_zero_warning

    started = time.perf_counter()
    out = OUT / algorithm
    training_sets = groups(params)
    ReferenceIndex.read(REFERENCE)  # the inputs read and checked before the old outputs go
    if out.exists():
        shutil.rmtree(out)
    by_configurator: dict = {c: {} for c in params.tuning.configurators}
    tunings = variants.tuned_by(params.operators, params.tuning.configurators)
    trials = params.tuning.trials * len(training_sets) * len(tunings)
    with stage_progress(params, f"tune@{algorithm}", trials) as progress:
        for variant in tunings:
            operators, configurator = variant.operators.name, variant.source.name
            summary = by_configurator[configurator].setdefault(operators, {})
            for group, items in training_sets.items():
                before = progress.done
                summary[group] = tune_group(params, algorithm, group, items, progress, operators, configurator)
                progress.advance(params.tuning.trials - (progress.done - before))
                entry = summary[group]
                what = f"tune@{algorithm}: {group} ({operators} operators, {configurator} configurator)"
                progress.say(
                    f"{what}: {entry.trials} trials{' (cached)' if entry.cached else ''}, "
                    f"{entry.configurations} configurations, SMAC3 seed {entry.smac_seed}, incumbent {entry.incumbent}"
                )
                warning = hv_zero_warning(entry.hv_zero_share)  # only where it is true
                if warning:
                    progress.say(f"{what}: warning: {warning}")
    mac = by_configurator.pop(variants.MAC.name)
    index = TuningIndex(
        algorithm,
        params.tuning.per,
        params.mode,
        asdict(params.tuning),
        mac,
        time.perf_counter() - started,
        by_configurator,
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
