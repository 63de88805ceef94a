"""Pipeline stage ``report``: Table I and II, the figures, metrics and reports/README.md.

Reads only stored results (instances, reference fronts, tuned configurations, the runs' fronts
and checkpoints) and params.yaml's ``report`` section; recomputes every indicator here, in the
box each table names (reports.scoring). Everything it writes is generated: rerun the stage
rather than edit it.
"""

from __future__ import annotations

import json
import shutil
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from flyover.io import atomic_path, write_json
from flyover.errors import InputError
from flyover.reports import figures, scoring
from flyover.reports.machine import machine_info
from flyover.pipeline.params import StudyParams, run_stage
from flyover.reports.readme import write_readme
from flyover.reports.tables import (InstanceRow, table_one, table_one_csv, table_one_latex, table_one_markdown,
                            table_two, table_two_csv, table_two_latex, table_two_markdown)
from flyover.solvers.exact.front import read_front

DATA = Path("data")
OUT = Path("reports/out")
FIGURES = OUT / "figures"
PLOTS = Path("reports/plots")
METRICS = Path("reports/metrics.json")
README = Path("reports/README.md")
GRID_POINTS = 21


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
    checkpoints: list


@dataclass
class Study:
    params: StudyParams
    instances: list[dict]
    reference: dict                     # name -> reference index entry
    reference_F: dict                   # name -> (m, 3)
    runs: dict = field(default_factory=dict)   # name -> [Run]
    failed: list = field(default_factory=list)
    tuning: dict = field(default_factory=dict)  # algorithm -> tuning index
    evaluation: dict = field(default_factory=dict)  # algorithm -> evaluation summary
    stage_seconds: dict = field(default_factory=dict)


def _json(path):
    return json.loads(Path(path).read_text())


def load_study(params: StudyParams) -> Study:
    instances = _json(DATA / "instances/index.json")
    reference = _json(DATA / "reference/index.json")
    study = Study(params, instances["instances"], reference["instances"], {})
    study.stage_seconds = {"instances": instances["seconds"], "reference": reference["seconds"]}
    for name, entry in study.reference.items():
        study.reference_F[name] = read_front(entry["file"], name).points
    for algorithm in params.algorithms:
        study.tuning[algorithm] = _json(DATA / "tuning" / algorithm / "index.json")
        summary = _json(DATA / "evaluation" / f"{algorithm}.json")
        study.evaluation[algorithm] = summary
        study.stage_seconds[f"tune@{algorithm}"] = study.tuning[algorithm]["seconds"]
        study.stage_seconds[f"evaluate@{algorithm}"] = summary["seconds"]
        for record in summary["runs"]:
            if record["status"] != "ok":
                study.failed.append(dict(record, algorithm=algorithm))
                continue
            run = _json(record["file"])
            F = np.array([[s["length"], s["energy"], s["risk"]] for s in run["solutions"]]).reshape(-1, 3)
            study.runs.setdefault(record["instance"], []).append(Run(
                algorithm, record["variant"], record["instance"], record["seed"], run["evaluations"],
                F, run["solutions"], run["checkpoints"]))
    return study


def instance_rows(study: Study) -> list[InstanceRow]:
    return [InstanceRow(i["name"], i["label"], i["group"], i["source"] == "generated")
            for i in study.instances]


# ---- scores -------------------------------------------------------------------------------------

@dataclass
class Scores:
    study_hv: dict = field(default_factory=dict)     # name -> (alg, variant) -> [HV]
    hv_percent: dict = field(default_factory=dict)   # name -> (alg, variant) -> [%]
    igd_plus: dict = field(default_factory=dict)
    fronts_2d: dict = field(default_factory=dict)    # name -> (alg, variant) -> (n, 2)
    reference_2d: dict = field(default_factory=dict)
    approximate: dict = field(default_factory=dict)  # name -> (eps, true-HV factor) of an approximate reference
    study_boxes: dict = field(default_factory=dict)
    curves: list = field(default_factory=list)       # tidy rows for the convergence figure


def score(study: Study) -> Scores:
    scores = Scores()
    for item in study.instances:
        name, runs = item["name"], study.runs.get(item["name"], [])
        ref = study.reference[name]
        reference_F = study.reference_F[name]
        box = scoring.study_box(ref["ideal"], [r.F for r in runs] + [reference_F])
        exact = scoring.exact_box(ref["ideal"], ref["payoff_nadir"], reference_F, ref["exact"])
        scores.study_boxes[name] = box
        if not ref["exact"] and ref.get("eps"):
            scores.approximate[name] = (ref["eps"], scoring.hv_true_factor(reference_F, ref["eps"], exact))
        scores.reference_2d[name] = scoring.front_2d(reference_F, box)
        by_variant: dict = {}
        for run in runs:
            column = (run.algorithm, run.variant)
            scores.study_hv.setdefault(name, {}).setdefault(column, []).append(scoring.study_hv(run.F, box))
            scores.hv_percent.setdefault(name, {}).setdefault(column, []).append(
                scoring.hv_percent(run.F, reference_F, exact))
            scores.igd_plus.setdefault(name, {}).setdefault(column, []).append(
                scoring.igd_plus_to(run.F, reference_F, exact))
            by_variant.setdefault(column, []).append(run.F)
            grid = np.linspace(0, run.evaluations, GRID_POINTS).round()
            for evaluations, hv in zip(grid, scoring.convergence(run.checkpoints, box, grid)):
                scores.curves.append({"test_case": item["group"], "instance": name,
                                      "algorithm": run.algorithm, "variant": run.variant,
                                      "seed": run.seed, "evaluations": int(evaluations), "hv": hv})
        scores.fronts_2d[name] = {column: scoring.front_2d(np.vstack(Fs), box)
                                  for column, Fs in by_variant.items()}
    return scores


# ---- outputs ------------------------------------------------------------------------------------

def write_text(path: Path, text: str) -> Path:
    with atomic_path(path) as tmp:
        tmp.write_text(text)
    return path


def write_tables(study: Study, scores: Scores):
    rows = instance_rows(study)
    one = table_one(rows, study.params.algorithms, scores.study_hv)
    exact = {name: entry["exact"] for name, entry in study.reference.items()}
    two = table_two(rows, study.params.algorithms, scores.hv_percent, scores.igd_plus, exact, scores.approximate)
    for stem, (md, tex, csv) in {"table1": (table_one_markdown(one), table_one_latex(one), table_one_csv(one)),
                                 "table2": (table_two_markdown(two), table_two_latex(two), table_two_csv(two))
                                 }.items():
        write_text(OUT / f"{stem}.md", md)
        write_text(OUT / f"{stem}.tex", tex)
        write_text(OUT / f"{stem}.csv", csv)
    return one, two


def write_figures(study: Study, scores: Scores) -> dict:
    algorithms = study.params.algorithms
    written = {"fronts": []}
    for item in study.instances:
        fig = figures.fronts_figure(algorithms, scores.fronts_2d.get(item["name"], {}),
                                    scores.reference_2d[item["name"]],
                                    f"{item['label']} ({item['name']}): non-dominated union over seeds, "
                                    "study box")
        written["fronts"].append(figures.save(fig, FIGURES, f"fronts_{item['name']}")[0])
    curves = pd.DataFrame(scores.curves)
    if len(curves):
        written["convergence"] = figures.save(figures.convergence_figure(curves, algorithms),
                                              FIGURES, "convergence")[0]
    chosen = _pick(study, study.params.report.correlation_instance)
    everything = np.vstack([r.F for r in study.runs.get(chosen["name"], [])]
                           + [study.reference_F[chosen["name"]]])
    fig, r = figures.correlation_figure(everything, f"{chosen['label']}: length vs energy, every "
                                                    "solution found and the reference front")
    written["correlation"] = figures.save(fig, FIGURES, "correlation")[0]
    written["correlation_r"] = r
    written["path"] = _path_figure(study, scores, _pick(study, study.params.report.path_instance))
    return written


def _pick(study: Study, name: str | None) -> dict:
    if name is None:
        return study.instances[0]
    for item in study.instances:
        if name in (item["name"], item["label"]):
            return item
    raise InputError(f"report: instance {name!r} is not in the study")


def _path_figure(study: Study, scores: Scores, item: dict) -> Path:
    """The knee (closest to the ideal in the study box) of the best run on the instance."""
    from flyover.instances.matfile import load
    from flyover.solvers.paths import path_from_json

    instance = load(item["file"])
    box = scores.study_boxes[item["name"]]
    runs = study.runs.get(item["name"], [])
    if runs:
        best = max(runs, key=lambda r: scoring.study_hv(r.F, box))
        solutions, what = best.solutions, f"{best.algorithm} ({best.variant}, seed {best.seed})"
    else:
        solutions, what = _json(study.reference[item["name"]]["file"])["solutions"], "reference front"
    F = np.array([[s["length"], s["energy"], s["risk"]] for s in solutions])
    knee = solutions[int(np.argmin(np.linalg.norm(box.normalise(F), axis=1)))]
    path, _ = path_from_json(knee, instance)
    title = (f"{item['label']}: a path of {what}; length {knee['length']:.0f} m, "
             f"energy {knee['energy']:.0f} J, risk {knee['risk']:.2f}")
    return figures.save(figures.path_figure(instance, path.cells, path.levels, title), FIGURES, "path")[0]


def write_plots(scores: Scores, algorithms) -> pd.DataFrame:
    """Convergence data for ``dvc plots show``: median study-box HV over instances and seeds."""
    curves = pd.DataFrame(scores.curves)
    with atomic_path(OUT / "convergence.csv") as tmp:
        curves.to_csv(tmp, index=False)
    columns = [f"{a}_{v}" for a in algorithms for v in ("tuned", "default")]
    if not len(curves):
        wide = pd.DataFrame(columns=["evaluations", *columns])
    else:
        curves = curves.assign(step=curves.groupby(["instance", "algorithm", "variant", "seed"]).cumcount())
        median = curves.groupby(["algorithm", "variant", "step"]).agg(evaluations=("evaluations", "median"),
                                                                        hv=("hv", "median")).reset_index()
        wide = median.pivot_table(index="step", columns=["algorithm", "variant"], values="hv")
        wide.columns = [f"{a}_{v}" for a, v in wide.columns]
        wide.insert(0, "evaluations", median.groupby("step")["evaluations"].median())
        wide = wide.reindex(columns=["evaluations", *columns])
    with atomic_path(PLOTS / "convergence.csv") as tmp:
        wide.to_csv(tmp, index=False, float_format="%.6g")
    return wide


def metrics(study: Study, one, two, written) -> dict:
    table1 = {row.label: {f"{a}_{v}": _number(one.percent[i, j]) for j, (a, v) in enumerate(one.columns)}
              for i, row in enumerate(one.rows)}
    table2 = {}
    for r in two:
        table2.setdefault(r.row.label, {})[r.algorithm] = {
            "hv_percent_tuned": _number(r.hv_percent["tuned"].median),
            "hv_percent_default": _number(r.hv_percent["default"].median),
            "igd_plus_tuned": _number(r.igd_plus["tuned"].median),
            "igd_plus_default": _number(r.igd_plus["default"].median),
            "p_hv_holm": _number(r.hv_test.p_holm), "better": r.hv_test.verdict}
    runs = sum(len(v) for v in study.runs.values())
    return {"profile": study.params.profile, "instances": len(study.instances), "runs_ok": runs,
            "runs_failed": len(study.failed),
            "exact_references": sum(bool(e["exact"]) for e in study.reference.values()),
            "tuned_better_hv": sum(r.hv_test.verdict == "tuned" for r in two),
            "default_better_hv": sum(r.hv_test.verdict == "default" for r in two),
            "length_energy_pearson_r": _number(written["correlation_r"]),
            "table1": table1, "table2": table2,
            "stage_seconds": {k: round(v, 2) for k, v in study.stage_seconds.items()}}


def _number(value):
    value = float(value)
    return round(value, 6) if np.isfinite(value) else None


def build(params: StudyParams) -> dict:
    started = time.perf_counter()
    for path in (OUT, PLOTS):
        if path.exists():
            shutil.rmtree(path)
    study = load_study(params)
    scores = score(study)
    one, two = write_tables(study, scores)
    written = write_figures(study, scores)
    write_plots(scores, params.algorithms)
    study.stage_seconds["report"] = time.perf_counter() - started
    result = metrics(study, one, two, written)
    write_json(METRICS, result)
    write_readme(README, study, one, two, written, machine_info())
    return result


def main(params: StudyParams, argv) -> None:
    result = build(params)
    print(f"report: {result['instances']} instances, {result['runs_ok']} runs "
          f"({result['runs_failed']} failed): {OUT}/, {METRICS}, {README}")


if __name__ == "__main__":
    sys.exit(run_stage("report", main))
