"""The study as the report sees it: every stored result loaded (:func:`load_study`) and scored
in the boxes the tables name (:func:`score`). Reads files only; writes nothing.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from flyover.core.errors import InputError
from flyover.pipeline import layout
from flyover.pipeline.params import StudyParams
from flyover.pipeline.records import (
    DamagedRecord,
    EvaluationSummary,
    InstanceEntry,
    InstanceIndex,
    ReferenceEntry,
    ReferenceIndex,
    StoredRun,
    TuningIndex,
)
from flyover.reports import scoring
from flyover.reports.tables import InstanceRow
from flyover.solvers.emo.checkpoint import Checkpoint
from flyover.solvers.exact.front import read_front

GRID_POINTS = 21  # evaluation counts at which each run's HV convergence is read


# ---- what was stored ----------------------------------------------------------------------------


@dataclass
class Run:
    algorithm: str
    variant: str
    instance: str
    seed: int
    evaluations: int
    F: np.ndarray
    solutions: list
    checkpoints: tuple[Checkpoint, ...]
    cpu_curve: tuple = ((), ())  # (evaluations, CPU seconds) after each generation, where recorded

    def cpu_seconds_at(self, evaluations) -> np.ndarray:
        """The run's process CPU seconds when it had made ``evaluations`` (NaN where not recorded)."""
        done, seconds = self.cpu_curve
        if not len(seconds):
            return np.full(len(evaluations), np.nan)
        return np.interp(evaluations, done, seconds)


@dataclass
class Study:
    params: StudyParams
    instances: list[InstanceEntry]  # the studied ones (not a training-only instance)
    reference: dict  # name -> ReferenceEntry
    reference_F: dict  # name -> (m, 3)
    runs: dict = field(default_factory=dict)  # name -> [Run]
    failed: list = field(default_factory=list)  # (algorithm, RunRecord) of each failed run
    tuning: dict = field(default_factory=dict)  # algorithm -> TuningIndex
    evaluation: dict = field(default_factory=dict)  # algorithm -> EvaluationSummary
    stage_seconds: dict = field(default_factory=dict)


def load_study(params: StudyParams) -> Study:
    from flyover.instances.matfile import load

    instances = InstanceIndex.read(layout.index(layout.INSTANCES))
    reference = ReferenceIndex.read(layout.index(layout.REFERENCE))
    studied = instances.studied
    study = Study(params, studied, {i.name: reference[i.name] for i in studied}, {})
    study.stage_seconds = {"instances": instances.seconds, "reference": reference.seconds}
    for name, entry in study.reference.items():
        study.reference_F[name] = read_front(entry.file, name).points
    files, loaded = {i.name: i.file for i in studied}, {}
    for algorithm in params.algorithms:
        tuning = study.tuning[algorithm] = TuningIndex.read(algorithm)
        summary = study.evaluation[algorithm] = EvaluationSummary.read(algorithm)
        study.stage_seconds[f"tune@{algorithm}"] = tuning.seconds
        study.stage_seconds[f"evaluate@{algorithm}"] = summary.seconds
        for record in summary.runs:
            if not record.ok:
                study.failed.append((algorithm, record))
                continue
            if record.instance not in files:
                raise DamagedRecord(
                    f"lists a run of {record.instance}, not an instance of the study (rerun the evaluate stage)",
                    str(layout.evaluation_of(algorithm)),
                )
            if record.instance not in loaded:
                loaded[record.instance] = load(files[record.instance])
            try:
                run = _verified_run(record, loaded[record.instance], study.reference[record.instance])
            except DamagedRecord:
                # the evaluate stage's summary goes with it, so that `dvc repro` runs that stage
                # again (it recomputes the damaged run), where DVC saw it up to date
                layout.evaluation_of(algorithm).unlink(missing_ok=True)
                raise
            study.runs.setdefault(record.instance, []).append(
                Run(
                    algorithm,
                    record.variant,
                    record.instance,
                    record.seed,
                    run.evaluations,
                    run.F,
                    run.solutions,
                    run.checkpoints,
                    run.cpu_curve,
                )
            )
    return study


def _verified_run(record, instance, reference: ReferenceEntry) -> StoredRun:
    """The run file the evaluation summary lists, trusted only when it is that run (its key) and
    its objectives are what its paths cost (``StoredRun.verified``); else one line naming it."""
    try:
        run = StoredRun.verified(record.file, instance, reference.ideal)
        if run.key != record.key:
            raise DamagedRecord(f"holds the run of key {run.key}, not {record.key}", record.file)
    except InputError as error:
        problem = f"{error.problem} (rerun `flyover study`: the run is made again)"
        raise DamagedRecord(problem, error.where or record.file) from None
    return run


def instance_rows(study: Study) -> list[InstanceRow]:
    return [
        InstanceRow(i.name, i.label, i.group, i.source == "generated", i.source == "reconstructed")
        for i in study.instances
    ]


# ---- scores -------------------------------------------------------------------------------------


@dataclass
class Scores:
    study_hv: dict = field(default_factory=dict)  # name -> (alg, variant) -> [HV]
    hv_percent: dict = field(default_factory=dict)  # name -> (alg, variant) -> [%]
    igd_plus: dict = field(default_factory=dict)
    fronts_2d: dict = field(default_factory=dict)  # name -> (alg, variant) -> (n, 2)
    reference_2d: dict = field(default_factory=dict)
    approximate: dict = field(default_factory=dict)  # name -> (eps or None, true-HV factor) of a non-exact reference
    study_boxes: dict = field(default_factory=dict)
    curves: list = field(default_factory=list)  # tidy rows for the convergence figure


def reference_bound(ref: ReferenceEntry, reference_F) -> tuple | None:
    """(eps or None, rho) of a non-exact reference (its index entry and points): a true HV % lies
    within [rho * p, p] of an HV % p measured against it (:func:`reports.scoring.hv_true_factor`,
    in the exact box); None for an exact reference or one nothing bounds."""
    if ref.exact:
        return None
    exact = scoring.exact_box(ref.ideal, ref.payoff_nadir, reference_F, False)
    eps, optima = ref.eps or None, None if ref.bound is None else [list(row) for row in ref.bound]
    lower = None if ref.file is None else read_front(ref.file).lower  # the apex search's lower-bound set
    factor = scoring.hv_true_factor(reference_F, eps, exact, optima, lower)
    return (eps, factor) if eps is not None or np.isfinite(factor) else None


def score(study: Study) -> Scores:
    scores = Scores()
    for item in study.instances:
        name, runs = item.name, study.runs.get(item.name, [])
        ref = study.reference[name]
        reference_F = study.reference_F[name]
        box = scoring.study_box(ref.ideal, [r.F for r in runs] + [reference_F])
        exact = scoring.exact_box(ref.ideal, ref.payoff_nadir, reference_F, ref.exact)
        scores.study_boxes[name] = box
        bound = reference_bound(ref, reference_F)
        if bound is not None:
            scores.approximate[name] = bound
        scores.reference_2d[name] = scoring.front_2d(reference_F, box)
        by_variant: dict = {}
        for run in runs:
            column = (run.algorithm, run.variant)
            scores.study_hv.setdefault(name, {}).setdefault(column, []).append(scoring.study_hv(run.F, box))
            scores.hv_percent.setdefault(name, {}).setdefault(column, []).append(
                scoring.hv_percent(run.F, reference_F, exact)
            )
            scores.igd_plus.setdefault(name, {}).setdefault(column, []).append(
                scoring.igd_plus_to(run.F, reference_F, exact)
            )
            by_variant.setdefault(column, []).append(run.F)
            grid = np.linspace(0, run.evaluations, GRID_POINTS).round()
            hvs, cpu = scoring.convergence(run.checkpoints, box, grid), run.cpu_seconds_at(grid)
            for evaluations, hv, seconds in zip(grid, hvs, cpu):
                scores.curves.append(
                    {
                        "test_case": item.group,
                        "instance": name,
                        "algorithm": run.algorithm,
                        "variant": run.variant,
                        "seed": run.seed,
                        "evaluations": int(evaluations),
                        "cpu_seconds": float(seconds),
                        "hv": hv,
                    }
                )
        scores.fronts_2d[name] = {column: scoring.front_2d(np.vstack(Fs), box) for column, Fs in by_variant.items()}
    return scores
