"""Pipeline stage ``report``: Table I and II, the figures, metrics and results/README.md.

Reads only stored results (instances, reference fronts, tuned configurations, the runs' fronts
and checkpoints) and params.yaml's ``report`` section; recomputes every indicator, in the box
each table names (loading and scoring: flyover.pipeline.study; the indicators: reports.scoring).
This module writes the outputs. Everything it writes is generated: rerun the stage rather than
edit it.
"""

from __future__ import annotations

import os
import shutil
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

from flyover.core.errors import InputError
from flyover.core.io import atomic_path, write_json
from flyover.pipeline import layout
from flyover.pipeline.params import StudyParams
from flyover.pipeline.progress import stage_progress
from flyover.pipeline.records import InstanceEntry, TunedConfiguration, front_solutions
from flyover.pipeline.stage import run_stage
from flyover.pipeline.study import (  # noqa: F401 (Run, load_study, instance_rows: importable from here too)
    Run,
    Scores,
    Study,
    instance_rows,
    load_study,
    score,
)
from flyover.reports import figures, scoring, variants
from flyover.reports.configurators import (
    TuningRow,
    configurator_csv,
    configurator_markdown,
    configurator_table,
    repeated_incumbents,
    tunings_markdown,
)
from flyover.reports.machine import machine_info
from flyover.reports.paper import paper_tables
from flyover.reports.readme import write_readme
from flyover.reports.tables import (
    table_one,
    table_one_csv,
    table_one_latex,
    table_one_markdown,
    table_two,
    table_two_csv,
    table_two_latex,
    table_two_markdown,
)
from flyover.solvers.emo.components import OPERATOR_SETS, ORIGINAL, operator_set
from flyover.solvers.emo.table import ALGORITHMS

OUT = layout.REPORT_OUT
FIGURES = layout.FIGURES
PLOTS = layout.PLOTS
METRICS = layout.METRICS
README = layout.README


# ---- outputs ------------------------------------------------------------------------------------


def write_text(path: Path, text: str) -> Path:
    with atomic_path(path) as tmp:
        tmp.write_text(text)
    return path


def write_tables(study: Study, scores: Scores):
    rows = instance_rows(study)
    params = study.params
    one = table_one(
        rows, params.algorithms, scores.study_hv, table_one_variants(params.operators, params.tuning.configurators)
    )
    exact = {name: entry.exact for name, entry in study.reference.items()}
    two = table_two(
        rows,
        study.params.algorithms,
        scores.hv_percent,
        scores.igd_plus,
        exact,
        scores.approximate,
        study.params.operators,
    )
    for stem, (md, tex, csv) in {
        "table1": (table_one_markdown(one), table_one_latex(one), table_one_csv(one)),
        "table1_paper": paper_tables(one),
        "table2": (table_two_markdown(two), table_two_latex(two), table_two_csv(two)),
    }.items():
        write_text(OUT / f"{stem}.md", md)
        write_text(OUT / f"{stem}.tex", tex)
        write_text(OUT / f"{stem}.csv", csv)
    return one, two


def table_one_variants(operator_sets, configurators=(variants.MAC.name,)) -> tuple[str, ...]:
    """The paper's columns (tuned, default) where its operators are studied, then every other
    operator set's tuned columns, then the other configurators' (random-tuned) columns."""
    chosen = [v for v in variants.of_sets(operator_sets, configurators) if v.operators.original or v.tuned]

    def order(v):  # another configurator's last
        return (v.tuned and not v.source.original, not v.operators.original)

    return tuple(v.name for v in sorted(chosen, key=order))


def write_configurators(study: Study, scores: Scores) -> tuple[list, list[TuningRow]]:
    """The configurator table (where a second configurator ran) and what each tuning did."""
    params = study.params
    table = []
    if len(params.tuning.configurators) > 1:
        table = configurator_table(
            instance_rows(study), params.algorithms, params.operators, scores.study_hv, scores.hv_percent
        )
        write_text(OUT / "configurators.md", configurator_markdown(table))
        write_text(OUT / "configurators.csv", configurator_csv(table))
    tunings = tuning_rows(study)
    write_text(OUT / "tunings.md", tunings_markdown(tunings))
    return table, tunings


def tuning_rows(study: Study) -> list[TuningRow]:
    return [
        TuningRow(
            algorithm,
            operators,
            configurator,
            group,
            entry.trials,
            entry.configurations,
            entry.trials_per_configuration,
            entry.hv_zero_share,
            entry.smac_seed,
            entry.incumbent,
        )
        for algorithm, index in study.tuning.items()
        for configurator, operators, group, entry in index.entries()
    ]


def _named(t: TuningRow) -> str:
    return f"{t.algorithm} {t.operators} {t.configurator} {t.group}"


def tuning_curves(study: Study) -> pd.DataFrame:
    """One row per finished trial of every tuning: the incumbent's training cost (1 - HV ratio,
    tuning box) after that many target runs (TUNED.json's trajectory)."""
    rows = []
    for algorithm, index in study.tuning.items():
        for configurator, operators, group, entry in index.entries():
            for point in TunedConfiguration.read(entry.file).trajectory:
                rows.append(
                    {
                        "algorithm": algorithm,
                        "operators": operators,
                        "group": group,
                        "configurator": configurator,
                        "trials": point.trials,
                        "cost": 1.0 - point.hv_ratio,
                        "igd_plus": point.igd_plus,
                    }
                )
    return pd.DataFrame(rows, columns=["algorithm", "operators", "group", "configurator", "trials", "cost", "igd_plus"])


def write_figures(study: Study, scores: Scores) -> dict:
    algorithms = study.params.algorithms
    written: dict = {"fronts": []}
    for item in study.instances:
        fig = figures.fronts_figure(
            algorithms,
            scores.fronts_2d.get(item.name, {}),
            scores.reference_2d[item.name],
            f"{item.label} ({item.name}): non-dominated union over seeds, study box",
        )
        written["fronts"].append(figures.save(fig, FIGURES, f"fronts_{item.name}")[0])
    curves = pd.DataFrame(scores.curves)
    if len(curves):
        written["convergence"] = figures.save(figures.convergence_figure(curves, algorithms), FIGURES, "convergence")[0]
        if curves["cpu_seconds"].notna().any():
            written["convergence_cpu"] = figures.save(
                figures.convergence_figure(curves, algorithms, x="cpu_seconds"), FIGURES, "convergence_cpu"
            )[0]
    chosen = _pick(study, study.params.report.correlation_instance)
    everything = np.vstack([r.F for r in study.runs.get(chosen.name, [])] + [study.reference_F[chosen.name]])
    fig, r = figures.correlation_figure(
        everything, f"{chosen.label}: length vs energy, every solution found and the reference front"
    )
    written["correlation"] = figures.save(fig, FIGURES, "correlation")[0]
    written["correlation_r"] = r
    written["path"] = _path_figure(study, scores, _pick(study, study.params.report.path_instance))
    tuning = tuning_curves(study)
    if len(tuning):
        with atomic_path(OUT / "tuning_curves.csv") as tmp:
            tuning.to_csv(tmp, index=False, float_format="%.6g")
        written["tuning_curves"] = figures.save(
            figures.tuning_curve_figure(tuning, algorithms), FIGURES, "tuning_curves"
        )[0]
    return written


def _pick(study: Study, name: str | None) -> InstanceEntry:
    if name is None:
        return study.instances[0]
    for item in study.instances:
        if name in (item.name, item.label):
            return item
    raise InputError(f"report: instance {name!r} is not in the study")


def _path_figure(study: Study, scores: Scores, item: InstanceEntry) -> Path:
    """The knee (closest to the ideal in the study box) of the best run on the instance."""
    from flyover.instances.matfile import load
    from flyover.instances.paths import path_from_json

    instance = load(item.file)
    box = scores.study_boxes[item.name]
    runs = study.runs.get(item.name, [])
    if runs:
        best = max(runs, key=lambda r: scoring.study_hv(r.F, box))
        solutions, F, what = best.solutions, best.F, f"{best.algorithm} ({best.variant}, seed {best.seed})"
    else:
        solutions, F = front_solutions(study.reference[item.name].file, item.name), study.reference_F[item.name]
        what = "reference front"
    knee = solutions[int(np.argmin(np.linalg.norm(box.normalise(F), axis=1)))]
    path, _ = path_from_json(knee, instance)
    assert path is not None  # a front's solution is a path
    title = (
        f"{item.label}: a path of {what}; length {knee['length']:.0f} m, "
        f"energy {knee['energy']:.0f} J, risk {knee['risk']:.2f}"
    )
    return figures.save(figures.path_figure(instance, path.cells, path.levels, title), FIGURES, "path")[0]


def plot_columns(algorithms, operator_sets, configurators=variants.CONFIGURATORS) -> list[str]:
    """The columns of results/plots/convergence.csv (and dvc.yaml's plots) after the x columns:
    every variant of every configurator (a study without an algorithm, a set or a configurator
    leaves its columns empty)."""
    return [v.column(a) for a in algorithms for v in variants.of_sets(operator_sets, configurators)]


def write_plots(scores: Scores, algorithms, operator_sets=(ORIGINAL,)) -> pd.DataFrame:
    """Convergence data for ``dvc plots show``: median study-box HV over instances and seeds at
    each grid point, by evaluations (the first column) and by CPU seconds (``ALG_VARIANT_cpu``:
    the median CPU seconds of the runs at that point)."""
    curves = pd.DataFrame(scores.curves)
    with atomic_path(OUT / "convergence.csv") as tmp:
        curves.to_csv(tmp, index=False)
    columns = plot_columns(algorithms, operator_sets)
    names = ["evaluations", *columns, *(f"{c}_cpu" for c in columns)]
    if not len(curves):
        wide = pd.DataFrame(columns=names)
    else:
        curves = curves.assign(step=curves.groupby(["instance", "algorithm", "variant", "seed"]).cumcount())
        median = (
            curves.groupby(["algorithm", "variant", "step"])
            .agg(evaluations=("evaluations", "median"), hv=("hv", "median"), cpu_seconds=("cpu_seconds", "median"))
            .reset_index()
        )
        wide = median.pivot_table(index="step", columns=["algorithm", "variant"], values="hv")
        wide.columns = [f"{a}_{v}" for a, v in wide.columns]
        cpu = median.pivot_table(index="step", columns=["algorithm", "variant"], values="cpu_seconds", dropna=False)
        cpu.columns = [f"{a}_{v}_cpu" for a, v in cpu.columns]
        wide = wide.join(cpu)
        wide.insert(0, "evaluations", median.groupby("step")["evaluations"].median())
        wide = wide.reindex(columns=names)
    with atomic_path(PLOTS / "convergence.csv") as tmp:
        wide.to_csv(tmp, index=False, float_format="%.6g")
    return wide


def metrics(study: Study, one, two, written, configurators=(), tunings=()) -> dict:
    table1 = {
        row.label: {f"{a}_{v}": _number(one.percent[i, j]) for j, (a, v) in enumerate(one.columns)}
        for i, row in enumerate(one.rows)
    }
    table2: dict = {}
    for r in two:  # the paper's operators under their old keys, another set's prefixed with its name
        prefix = "" if operator_set(r.operators).original else f"{r.operators}_"
        table2.setdefault(r.row.label, {}).setdefault(r.algorithm, {}).update(
            {
                f"{prefix}hv_percent_tuned": _number(r.hv_percent["tuned"].median),
                f"{prefix}hv_percent_default": _number(r.hv_percent["default"].median),
                f"{prefix}igd_plus_tuned": _number(r.igd_plus["tuned"].median),
                f"{prefix}igd_plus_default": _number(r.igd_plus["default"].median),
                f"{prefix}p_hv_holm": _number(r.hv_test.p_holm),
                f"{prefix}better": r.hv_test.verdict,
            }
        )
    runs = sum(len(v) for v in study.runs.values())
    return {
        "profile": study.params.profile,
        "instances": len(study.instances),
        "runs_ok": runs,
        "runs_failed": len(study.failed),
        "exact_references": sum(e.exact for e in study.reference.values()),
        "tuned_better_hv": sum(r.hv_test.verdict == "tuned" for r in two),
        "default_better_hv": sum(r.hv_test.verdict == "default" for r in two),
        "length_energy_pearson_r": _number(written["correlation_r"]),
        "table1": table1,
        "table2": table2,
        "configurators": [
            {
                "algorithm": r.algorithm,
                "operators": r.operators,
                "test_case": r.test_case,
                **{f"hv_{s}": _number(v.median) for s, v in r.hv.items()},
                **{f"hv_percent_{s}": _number(v.median) for s, v in r.hv_percent.items()},
                **{f"p_holm_{a}_{b}": _number(c.p_holm) for (a, b), c in r.tests.items()},
                **{f"better_{a}_{b}": c.verdict for (a, b), c in r.tests.items()},
            }
            for r in configurators
        ],
        "tunings": [
            {
                "algorithm": t.algorithm,
                "operators": t.operators,
                "configurator": t.configurator,
                "group": t.group,
                "trials": t.trials,
                "configurations": t.configurations,
                "trials_per_configuration": None
                if t.trials_per_configuration is None
                else _number(t.trials_per_configuration),
                "hv_zero_share": None if t.hv_zero_share is None else _number(t.hv_zero_share),
                "smac_seed": t.smac_seed,
            }
            for t in tunings
        ],
        "stage_seconds": {k: round(v, 2) for k, v in study.stage_seconds.items()},
    }


def _number(value):
    value = float(value)
    return round(value, 6) if np.isfinite(value) else None


REPORT_FILES = (OUT, PLOTS, METRICS, README)
PREVIOUS = layout.REPORTS / ".previous"  # the last complete report while a new one is written


def build(params: StudyParams) -> dict:
    """The report, written in the place of the previous one, which is kept aside (``PREVIOUS``)
    until the new one is complete and put back if writing it fails or is interrupted (and, after
    a kill, by the next run)."""
    started = time.perf_counter()
    restore_previous()  # a stage killed while writing: its previous report first
    study = load_study(params)  # every input read and checked before the old report goes
    scores = score(study)
    set_previous_aside()
    try:
        result = _write_report(study, scores, started)
    except BaseException:
        restore_previous()
        raise
    shutil.rmtree(PREVIOUS, ignore_errors=True)
    return result


def set_previous_aside() -> None:
    PREVIOUS.mkdir(parents=True, exist_ok=True)
    for path in REPORT_FILES:
        if path.exists() or path.is_symlink():
            os.replace(path, PREVIOUS / path.name)


def restore_previous() -> None:
    """Put the previous report back in place of whatever a new one had written of itself."""
    if not PREVIOUS.is_dir():
        return
    for path in REPORT_FILES:
        kept = PREVIOUS / path.name
        if kept.exists() or kept.is_symlink():
            if path.is_dir() and not path.is_symlink():
                shutil.rmtree(path)
            elif path.exists() or path.is_symlink():
                path.unlink()
            os.replace(kept, path)
    shutil.rmtree(PREVIOUS, ignore_errors=True)


def _write_report(study, scores, started: float) -> dict:
    one, two = write_tables(study, scores)
    written = write_figures(study, scores)
    table, tunings = write_configurators(study, scores)
    if table:
        written["configurators"] = configurator_markdown(table)
    written["tunings"] = tunings_markdown(tunings)
    written["repeated_incumbents"] = [f"{_named(a)} = {_named(b)}" for a, b in repeated_incumbents(tunings)]
    # dvc.yaml's columns: every algorithm's and set's, the study's algorithms first in their order
    others = [a for a in ALGORITHMS if a not in study.params.algorithms]
    write_plots(scores, [*study.params.algorithms, *others], OPERATOR_SETS)
    study.stage_seconds["report"] = time.perf_counter() - started
    result = metrics(study, one, two, written, table, tunings)
    write_json(METRICS, result)
    write_readme(README, study, one, two, written, machine_info(), scores.approximate)
    return result


def main(params: StudyParams, argv) -> None:
    import matplotlib

    matplotlib.use("Agg")  # the stage only writes files: no display, whatever the machine has
    with stage_progress(params, "report", 1):
        result = build(params)
    print(
        f"report: {result['instances']} instances, {result['runs_ok']} runs "
        f"({result['runs_failed']} failed): {OUT}/, {METRICS}, {README}"
    )


if __name__ == "__main__":
    sys.exit(run_stage("report", main, kept="the previous report is kept"))
