"""What a profile will run, and roughly how long it takes, before anything starts.

The model, from measurements on the development machine (2 cores, shared, 2026-12;
benchmarks/bench_study_run.py, docs/pipeline.md "Where the time goes"):
- a run costs evaluations x seconds per evaluation, the latter growing with the grid side n as
  (n / 50) ** 0.08: with the box known (the study's case) a paper-operator run of 20,000
  evaluations is mostly per-generation work that hardly grows with the grid (NSGA-II, CPU of one
  run on its own core, 2026-12-24: 2.20 s at 50x50, 2.22 s at 100x100, 2.28 s at 150x150, 2.60 s
  at 200x200, 2.40 s at 250x250; benchmarks/bench_run_cost.py, docs/emo.md); the rate at n = 50
  is calibrated on the runs already stored in data/runs/ when there are some (it includes the
  load of the machine), else 0.108 ms (the least-squares fit of those five) times the mean of the
  algorithms' factors (solvers.emo.table: SPEA-II's tuning trials, with larger populations, cost
  about 1.8 times NSGA-II's runs; NSGA-III's about NSGA-II's);
- a run of the flyover operator set costs 1.73 x (n / 50) ** 0.08 times a paper run of the same
  algorithm and evaluations (its searches on the state graph; the least-squares fit of the three
  algorithms' ratios at the five sizes above, 1.46-2.19, in the same benchmark); the stored runs
  calibrate the paper rate after dividing each run by its set's factor;
- an instance's box (graph, three exact single-objective optima; idle machine, 2026-12-15):
  0.6 s at 50x50, 2.3 s at 100x100, 6.8 s at 150x150, 17 s at 250x250, modelled as
  0.8 s x (cells / 2,500) ** 1.05, is computed once, by the reference stage, which hands it to
  every run;
- the tuner's fixed IGD+ reference (supported points, 16 Dijkstra runs) of an instance without
  an exact front is made once, by the reference stage, right after the box, whose graph it
  reuses: 1.9 to 2.4 boxes (CPU 12.5 s after a 6.7 s box at 150x150, 61.6 s after 25.8 s at
  250x250, load 9-11), modelled as 2.4;
- the instances stage builds every instance of the profile (then keeps those of ``only``): a
  reconstructed or generated one costs about 3.5 s of CPU at 250x250 (0.2 s to build it, 3.3 s
  to write its MAT file), modelled as proportional to its cells; a public file 0.2 s;
- a supported-points front costs about one box per four weight vectors (the paper profile's
  21 at 250x250: 118-240 s each, 179 s on average, in its whole run of 2026-12-15); the exact
  tri-objective front 0.5 s at 50x50 and 13 s at 100x100 (TestCase2_1),
  modelled as 1 s x (cells / 2,500) ** 1.85 and capped by the reference time limit; a
  (1 + 0.01)-approximate one interpolated between measurements (TestCase1_1 about 0.7 s,
  TestCase2_1 3.1 s; the paper profile's reconstructed T3 (150x150) 80-235 s, 158 s on average,
  and T4 (200x200) 366-567 s, 479 s on average, wall time in that run, two at a time, the machine
  shared with other work at a lower priority; 250x250: not done after 962 s of CPU), growing as
  cells ** 2.25 beyond, where it fits the
  time limit and ``approx_max_cells``, else a (1 + ``coarse_eps``)-approximate one when set (the
  reconstructed T5-1, 250x250, in 94 s at eps 0.05), else the supported points (after the time
  limit of each approximate front tried); the reference stage computes ``reference.n_jobs`` instances at
  a time;
- tuning adds SMAC3's time per trial (ask + tell, 0.24-0.28 s; docs/tuning.md) and a start-up
  per tuning (Dask cluster, compilation).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from flyover.core.errors import InputError
from flyover.core.guarded import local_processes
from flyover.pipeline import layout
from flyover.pipeline.params import StudyParams, selection
from flyover.pipeline.records import DamagedRecord, InstanceIndex, StoredRun
from flyover.reports import variants
from flyover.solvers.emo.components import ORIGINAL, operator_set
from flyover.solvers.emo.table import algorithm
from flyover.tuning.box import PILOT_RUNS

SECONDS_PER_EVALUATION_50 = 1.08e-4
SIZE_EXPONENT = 0.08
BOX_SECONDS_50 = 0.8
BOX_EXPONENT = 1.05
WEIGHTS_PER_BOX = 4  # supported points: weight vectors solved in the time of one box
FIXED_REFERENCE_BOXES = 2.4  # the tuner's supported points of an instance after its box, in boxes
INSTANCE_SECONDS_PUBLIC = 0.2  # a public file copied and read
INSTANCE_SECONDS_PER_CELL = 3.5 / 62500  # a built instance written as a MAT file: 3.5 s CPU at 250x250
SMAC_SECONDS_PER_TRIAL = 0.3
TUNE_SECONDS_PER_TUNING = 20.0  # Dask cluster start, SMAC3 set-up, numba compilation
EVALUATE_SECONDS_PER_STAGE = 15.0  # process start and compilation in each joblib worker
EXACT_SECONDS_50 = 1.0  # tri-objective exact front of a 50x50 case, graph included
# verifying a published reference (paths re-costed, certificate recomputed), per 50x50 of cells
VERIFY_SECONDS_50 = 0.1
EXACT_EXPONENT = 1.85
# (1 + 0.01)-approximate tri-objective fronts measured (cells, CPU seconds, graph included):
# TestCase1_1, TestCase2_1 (idle; docs/exact.md), the mean of the paper profile's T3 and T4 (its whole run,
# docs/results/paper/: reference table); generated 250x250 was not done after 962 s of CPU: 1,000 s stands for it
APPROX_MEASURED = ((2500, 0.7), (10000, 3.1), (22500, 158.0), (40000, 479.0), (62500, 1000.0))
APPROX_EXPONENT = 2.25  # beyond the measured sizes
# a (1 + 0.02)-approximate front (``coarse_eps``): the reconstructed T5-1, T5-3 and T5-4 (250x250) in
# 335, 665 and 614 s, two at a time on 2 cores (docs/exact.md, "Issue 22, second pass"), scaled as
# cells ** APPROX_EXPONENT below
COARSE_APPROX_MEASURED = (62500, 538.0)
PUBLIC_NAME = re.compile(r"TestCase(\d+)_(\d+)$")


@dataclass(frozen=True)
class PlannedInstance:
    name: str
    size: int
    source: str
    group: str
    rebuilt: bool = False  # a published file not in public_dir, rebuilt from the dataset's stream
    label: str = ""  # as in Table I (T1-2)


@dataclass(frozen=True)
class Plan:
    instances: list[PlannedInstance]  # the instances studied (all, or those of ``only``)
    missing_public: list[str]
    references: int  # reference fronts: every instance of a studied test case
    exact_references: int
    approximate_references: int  # (1 + eps)-approximate
    tuning_runs: int  # target runs of every tuning (each configurator's)
    evaluation_runs: int
    seconds: dict  # stage -> estimated seconds
    rate_50: float  # seconds per evaluation at n = 50 used
    calibrated: bool
    coarse_references: int = 0  # (1 + coarse_eps)-approximate
    pilot_runs: int = 0  # default-configuration runs fixing the tuning boxes, before the first trial
    tunings: int = 0  # tunings made: algorithms x operator sets x configurators x training sets

    @property
    def total_seconds(self) -> float:
        return float(sum(self.seconds.values()))


def planned_instances(params: StudyParams) -> tuple[list[PlannedInstance], list[str]]:
    from flyover.instances.dataset import PUBLISHED, reconstructed_name
    from flyover.instances.generator import PAPER_LEVELS, PAPER_SIZES, instance_name

    p = params.instances
    out, missing, taken = [], [], set()
    for name in p.public:
        file = Path(p.public_dir) / f"{name}.mat"
        match = PUBLIC_NAME.match(name)
        rebuilt = not file.exists()
        if rebuilt and name not in PUBLISHED:
            missing.append(str(file))
            continue
        size = PUBLISHED[name].size if rebuilt else 50 * int(match.group(1)) if match else _size_of(file)
        if match:
            taken.add((size, int(match.group(2))))
        group = _group(size, PAPER_SIZES)
        out.append(
            PlannedInstance(name, size, "public", group, rebuilt, label=f"{group}-{match.group(2) if match else name}")
        )
    for size in p.reconstructed_sizes:
        for version in p.reconstructed_versions:
            taken.add((size, version))
            group = _group(size, PAPER_SIZES)
            out.append(
                PlannedInstance(
                    reconstructed_name(size, version), size, "reconstructed", group, label=f"{group}-{version}"
                )
            )
    for size in p.sizes:
        for version in p.versions:
            if not (p.except_public and (size, version) in taken):
                group = _group(size, PAPER_SIZES)
                name = instance_name((size, size), PAPER_LEVELS, version, p.seed, "numpy")
                out.append(PlannedInstance(name, size, "generated", group, label=f"{group}-{version}"))
    return out, missing


def _size_of(file: Path) -> int:
    from flyover.instances.matfile import load

    return load(file).shape[0]


def _group(size: int, paper_sizes) -> str:
    return f"T{paper_sizes.index(size) + 1}" if size in paper_sizes else f"{size}x{size}"


INSTANCE_INDEX = layout.index(layout.INSTANCES)


def operator_factor(operators: str, size: int) -> float:
    """CPU of a run with this operator set over a paper run of the same evaluations on an n x n grid."""
    factor, exponent = operator_set(operators).cpu  # the registry's measurement (docs/emo.md)
    return factor * (size / 50) ** exponent


def seconds_per_evaluation(runs=layout.RUNS, index=INSTANCE_INDEX):
    """Paper-set rate at n = 50 from stored runs (median over runs, each scaled by size and by its
    operator set's factor), else the default."""
    try:
        sizes = {i.name: i.size for i in InstanceIndex.read(index).instances}
    except DamagedRecord:
        sizes = {}
    rates = []
    for file in Path(runs).glob("*/*/*.json"):
        size = sizes.get(file.parent.name)
        if size is None:  # not an instance of the index: no rate
            continue
        try:
            run = StoredRun.read(file)
            if run.seconds is None:  # written without timing: no rate
                continue
            factor = operator_factor(run.config.get("operators", ORIGINAL), size)
            rates.append(run.seconds / run.evaluations / (size / 50) ** SIZE_EXPONENT / factor)
        except (InputError, TypeError, ZeroDivisionError):  # no size, no timing or a damaged file: not a rate
            continue
    if len(rates) >= 3:
        return float(np.median(rates)), True
    return SECONDS_PER_EVALUATION_50, False


def coarse_seconds(cells: int) -> float:
    """A (1 + coarse_eps)-approximate front's time, from its one measurement."""
    measured_cells, seconds = COARSE_APPROX_MEASURED
    return seconds * (cells / measured_cells) ** APPROX_EXPONENT


def approximate_seconds(cells: int) -> float:
    """A (1 + 0.01)-approximate front's time: log-log interpolation between the measured sizes,
    the power APPROX_EXPONENT beyond them."""
    sizes, seconds = (np.log([m[i] for m in APPROX_MEASURED]) for i in (0, 1))
    x = np.log(cells)
    if x <= sizes[0] or x >= sizes[-1]:
        edge = 0 if x <= sizes[0] else -1
        return float(np.exp(seconds[edge] + APPROX_EXPONENT * (x - sizes[edge])))
    return float(np.exp(np.interp(x, sizes, seconds)))


def published_references(trained, settings, cells: dict) -> set[str]:
    """The instances whose published reference the reference stage takes (as far as the files'
    claims tell: the stage verifies them)."""
    if not settings.published:
        return set()
    from flyover.pipeline.references import matches, published_kind

    kinds = {i.name: published_kind(i.name) for i in trained}
    return {name for name, kind in kinds.items() if kind is not None and matches(*kind, settings, cells[name])}


def tuning_workers(params: StudyParams) -> int:
    """The trials a tuning runs at once: the local cluster's processes (at most the cores and the
    trials; what the tuner starts) or, on a Dask cluster, ``tuning.workers`` as given."""
    t = params.tuning
    return max(1, t.workers if t.dask_scheduler else local_processes(t.workers, t.trials))


def evaluation_workers(params: StudyParams) -> int:
    """The runs the evaluate stage computes at once (at most the cores: what the stage starts)."""
    e = params.evaluation
    return max(1, e.n_jobs if params.tuning.dask_scheduler else local_processes(e.n_jobs, e.n_jobs))


def make_plan(params: StudyParams) -> Plan:
    everything, missing = planned_instances(params)
    studied, kept = selection([(i.name, i.group, i.label) for i in everything], params.only)
    instances = [i for i in everything if i.name in studied]
    trained = [i for i in everything if i.name in kept]  # their test cases: reference fronts, tuning
    rate, calibrated = seconds_per_evaluation()
    if not calibrated:  # stored runs already hold their algorithms' mix
        rate *= float(np.mean([algorithm(a).cost_factor for a in params.algorithms]))
    scale = {i.name: (i.size / 50) ** SIZE_EXPONENT for i in trained}
    cells = {i.name: i.size * i.size for i in trained}
    r = params.reference
    exact = [i for i in trained if cells[i.name] <= r.exact_max_cells]
    box = {name: BOX_SECONDS_50 * (c / 2500) ** BOX_EXPONENT for name, c in cells.items()}
    exact_search = {name: EXACT_SECONDS_50 * (c / 2500) ** EXACT_EXPONENT for name, c in cells.items()}
    search = {name: approximate_seconds(c) for name, c in cells.items()}
    tried = [
        i for i in trained if i not in exact and (r.approx_max_cells is None or cells[i.name] <= r.approx_max_cells)
    ]
    approximate = [i for i in tried if search[i.name] <= r.time_limit]
    coarse_search = {name: coarse_seconds(c) for name, c in cells.items()}
    coarse = [
        i
        for i in trained
        if r.coarse_eps is not None
        and i not in exact
        and i not in approximate
        and coarse_search[i.name] <= r.time_limit
    ]
    front_seconds = {i.name: box[i.name] + min(exact_search[i.name], r.time_limit) for i in exact}
    front_seconds.update({i.name: box[i.name] + search[i.name] for i in approximate})
    taken = published_references(trained, r, cells)
    for i in trained:
        if i.name in taken:
            front_seconds[i.name] = VERIFY_SECONDS_50 * cells[i.name] / 2500
            continue
        failed = r.time_limit if i in tried and i not in approximate else 0.0  # an eps attempt cut off
        if i in coarse:
            front_seconds[i.name] = box[i.name] + failed + coarse_search[i.name]
        elif i not in exact and i not in approximate:  # the supported points, after failed attempts
            coarse_failed = r.time_limit if r.coarse_eps is not None else 0.0
            front_seconds[i.name] = box[i.name] * (1 + r.supported_weights / WEIGHTS_PER_BOX) + failed + coarse_failed
        if i not in exact:  # the tuner's supported points (its fixed IGD+ reference), once per instance
            front_seconds[i.name] += FIXED_REFERENCE_BOXES * box[i.name]
    # on a cluster: as many as it has, unknown; here: the processes the stage starts (guarded.local_processes)
    workers = 1 if params.tuning.dask_scheduler else max(1, local_processes(r.n_jobs, len(front_seconds)))
    reference_seconds = max([sum(front_seconds.values()) / workers, *front_seconds.values(), 0.0])
    t = params.tuning
    groups: dict[str, list[PlannedInstance]] = {}
    for i in trained if t.per == "test_case" else instances:
        groups.setdefault(i.group if t.per == "test_case" else i.name, []).append(i)
    # one tuning per algorithm, operator set, configurator (mac, and random where listed) and training set
    tuned = variants.tuned_by(params.operators, t.configurators)
    tunings = len(params.algorithms) * len(tuned)
    tuning_runs = tunings * len(groups) * t.trials
    # the pilot runs fixing the tuning boxes (tuning.box): PILOT_RUNS default runs per training
    # instance, once per algorithm and operator set (its configurators' tunings share the box)
    pilot_runs = len(params.algorithms) * len(params.operators) * sum(map(len, groups.values())) * PILOT_RUNS

    def run_seconds(operators: str, i: PlannedInstance) -> float:
        return t.evaluations * rate * scale[i.name] * operator_factor(operators, i.size)

    trial_seconds = sum(
        t.trials * (np.mean([run_seconds(v.operators.name, i) for i in members]) + SMAC_SECONDS_PER_TRIAL)
        for members in groups.values()
        for v in tuned
    )
    trained_here = [i for members in groups.values() for i in members]
    pilot_seconds = PILOT_RUNS * sum(run_seconds(operators, i) for i in trained_here for operators in params.operators)
    tuning_seconds = len(params.algorithms) * (trial_seconds + pilot_seconds) / tuning_workers(params)
    tuning_seconds += TUNE_SECONDS_PER_TUNING * tunings * len(groups)
    e = params.evaluation
    compared = variants.of_sets(params.operators, t.configurators)
    per_instance = len(params.algorithms) * len(compared) * e.seeds
    evaluation_seconds = sum(
        len(params.algorithms)
        * e.seeds
        * e.evaluations
        * rate
        * scale[i.name]
        * operator_factor(v.operators.name, i.size)
        for i in instances
        for v in compared
    ) / evaluation_workers(params)
    evaluation_seconds += EVALUATE_SECONDS_PER_STAGE * len(params.algorithms)
    report_seconds = 5.0 + 1.0 * len(instances) + 0.002 * per_instance * len(instances)
    return Plan(
        instances,
        missing,
        len(trained),
        len(exact),
        len(approximate),
        tuning_runs,
        per_instance * len(instances),
        {
            "instances": sum(
                INSTANCE_SECONDS_PUBLIC
                if i.source == "public" and not i.rebuilt
                else INSTANCE_SECONDS_PER_CELL * i.size**2
                for i in everything  # the stage builds every instance of the profile, then keeps those of ``only``
            ),
            "reference": reference_seconds,
            "tuning": tuning_seconds,
            "evaluation": evaluation_seconds,
            "report": report_seconds,
        },
        rate,
        calibrated,
        len(coarse),
        pilot_runs,
        tunings * len(groups),
    )


def describe(params: StudyParams, plan: Plan) -> str:
    def hours(s):
        return f"{s / 3600:.1f} h" if s >= 5400 else (f"{s / 60:.0f} min" if s >= 90 else f"{s:.0f} s")

    t, e = params.tuning, params.evaluation
    lines = [
        f"profile {params.profile}: {len(plan.instances)} instances "
        f"({sum(i.source == 'public' for i in plan.instances)} public, "
        f"{sum(i.source == 'reconstructed' for i in plan.instances)} reconstructed, "
        f"{sum(i.source == 'generated' for i in plan.instances)} generated), "
        f"{len(params.algorithms)} algorithms x operators ({', '.join(params.operators)})"
        + (f" (only {', '.join(params.only)} of this profile)" if params.only else "")
    ]
    rebuilt = [i.name for i in plan.instances if i.rebuilt]
    if rebuilt:
        lines.append(
            f"  rebuilt from the dataset's stream (not in {params.instances.public_dir}): " + ", ".join(rebuilt)
        )
    lines += [f"  missing public file (skipped): {m}" for m in plan.missing_public]
    supported = plan.references - plan.exact_references - plan.approximate_references - plan.coarse_references
    coarse = params.reference.coarse_eps
    lines += [
        f"  reference fronts: {plan.exact_references} exact, {plan.approximate_references} "
        f"(1+{params.reference.eps:g})-approximate, "
        + (f"{plan.coarse_references} (1+{coarse:g})-approximate, " if coarse is not None else "")
        + f"{supported} supported points  "
        f"~{hours(plan.seconds['reference'])}",
        f"  tuning: {plan.tunings} tunings ({', '.join(t.configurators)}): {plan.tuning_runs} target runs "
        f"and {plan.pilot_runs} pilot runs x {t.evaluations} evaluations "
        f"on {tuning_workers(params)} workers  ~{hours(plan.seconds['tuning'])}",
        f"  evaluation: {plan.evaluation_runs} runs "
        f"({', '.join(dict.fromkeys(v.source.suffix for v in variants.of_sets(params.operators, t.configurators)))}, "
        f"{e.seeds} seeds) x "
        f"{e.evaluations} evaluations on {evaluation_workers(params)} workers  ~{hours(plan.seconds['evaluation'])}",
        f"  report  ~{hours(plan.seconds['report'])}",
        f"  total from nothing  ~{hours(plan.total_seconds)} "
        f"({plan.rate_50 * 1e3:.2f} ms per evaluation at 50x50, "
        f"{'calibrated on the stored runs' if plan.calibrated else 'measured on a 2-core machine'}; "
        + "".join(
            f"{op} runs x{operator_factor(op, 50):.1f} at 50x50, x{operator_factor(op, 250):.1f} at 250x250; "
            for op in params.operators
            if not operator_set(op).original
        )
        + "cached runs and tunings are not redone)",
    ]
    return "\n".join(lines)
