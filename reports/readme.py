"""results/README.md: the study's tables and figures in one page, with the machine, the time per
stage and the exact parameters used."""

from __future__ import annotations

import datetime as dt
import math
import os
from pathlib import Path

import yaml

from flyover.core.io import atomic_path
from flyover.reports.paper import paper_tables
from flyover.reports.tables import ALGORITHM_LABELS, table_one_markdown, table_two_markdown
from flyover.reports.variants import source


def _rel(path, readme: Path) -> str:
    return os.path.relpath(path, readme.parent)


def _stage_table(seconds: dict) -> list[str]:
    lines = ["| stage | seconds |", "|---|---:|"]
    lines += [f"| {name} | {value:.1f} |" for name, value in seconds.items()]
    lines.append(f"| **total** | **{sum(seconds.values()):.1f}** |")
    return lines


def reference_table(study, true_factors: dict | None = None) -> list[str]:
    """``true_factors[name]`` = (eps, rho) of a non-exact reference (``Scores.approximate``): the
    true HV % is at least rho times the one measured against it."""
    true_factors = true_factors or {}
    lines = [
        "| instance | reference | method | ε | HV bound ρ | points | seconds | note |",
        "|---|---|---|---:|---:|---:|---:|---|",
    ]
    for item in study.instances:
        e = study.reference[item.name]
        kind = "exact" if e.exact else ("(1+ε)-approximate" if e.eps else "supported")
        eps = f"{e.eps:g}" if e.eps else "–"
        lines.append(
            f"| {item.label} ({item.name}) | {kind} | {e.method} | {eps} | "
            f"{_bound_cell(e, true_factors.get(item.name))} | {e.points} | {e.seconds:.1f} | {e.note} |"
        )
    return lines


def _bound_cell(entry, true_factor) -> str:
    if entry.exact:
        return "exact"
    rho = None if true_factor is None else true_factor[1]
    return f"{rho:.3f}" if rho is not None and math.isfinite(rho) else "–"


def _tuning_table(study) -> list[str]:
    lines = [
        "| algorithm | operators | trained on | trials | pop | CR | MP | mu | components | seconds |",
        "|---|---|---|---:|---:|---:|---:|---:|---|---:|",
    ]
    for algorithm, index in study.tuning.items():
        for configurator, operators, group, g in index.entries():
            c = g.incumbent or {}
            mu = "1/len" if c.get("mu") is None else f"{c['mu']:.3g}"
            by = operators if source(configurator).original else f"{operators} ({configurator} configurator)"
            lines.append(
                f"| {ALGORITHM_LABELS[algorithm]} | {by} | {group}: {', '.join(g.instances)} | "
                f"{g.trials} | {c.get('pop_size')} | {c.get('cr', float('nan')):.3g} | "
                f"{c.get('mp', float('nan')):.3g} | {mu} | {_components(c)} | "
                f"{g.tuning_seconds or 0:.0f} |"
            )
    return lines


def _components(config: dict) -> str:
    """The operator components a tuned configuration chose, and their parameters ("—": the paper's)."""
    shown = {
        k: v for k, v in config.items() if k not in ("algorithm", "mode", "operators", "pop_size", "cr", "mp", "mu")
    }
    return ", ".join(f"{k} {v:.3g}" if isinstance(v, float) else f"{k} {v}" for k, v in shown.items()) or "—"


def _configurator_section(written: dict, path: Path) -> list[str]:
    """The configurator table, what each tuning did, and the tuning curves (where written)."""
    lines = []
    if written.get("configurators"):
        lines += [
            "## Configurators — MAC-tuned, random-tuned and default",
            "",
            "Per algorithm, operator set and test case, over its instances and evaluation seeds: HV "
            "(study box, Table I's) and HV % of the reference front (exact box, Table II's), median "
            "[interquartile range], of SMAC3's MAC-tuned configuration, the random configurator's "
            "(SMAC3's random facade: the same space, target runs, instances, seeds and incumbent "
            "rule) and the default; p: two-sided Wilcoxon rank-sum tests on the study-box HV, "
            "Holm-corrected over the table's tests, with the significantly better source at α = 0.05.",
            "",
            written["configurators"],
        ]
    if written.get("tunings"):
        lines += [
            "What each tuning did: target runs, distinct configurations evaluated, trials per "
            "configuration (mean), the share of successful trials with HV 0 in the tuning box, "
            "SMAC3's seed (derived from the tuning: algorithm, operator set, training set, "
            "configurator, profile) and the incumbent.",
            "",
            written["tunings"],
        ]
        repeated = written.get("repeated_incumbents", [])
        lines += [
            "Incumbents repeated across tunings: " + ("none." if not repeated else "; ".join(repeated) + "."),
            "",
        ]
    if written.get("tuning_curves"):
        lines += [
            "Tuning curves: the incumbent's training cost (1 − HV ratio in the tuning box, mean "
            "over its trials) against the target runs used, MAC and random on one plot:",
            "",
            f"![tuning curves]({_rel(written['tuning_curves'], path)})",
            "",
        ]
    return lines


def write_readme(path: Path, study, one, two, written: dict, machine: dict, true_factors: dict | None = None) -> Path:
    p = study.params
    seeds = p.evaluation.seeds
    lines = [
        f"# flyover study report — profile `{p.profile}`",
        "",
        f"Generated by `dvc repro` (`python -m flyover.pipeline.stages.report`) on "
        f"{dt.datetime.now(dt.UTC):%Y-%m-%d %H:%M UTC}. Every number and figure here is "
        "recomputed from the stored runs; do not edit this file, rerun the pipeline.",
        "",
        f"{len(study.instances)} instances · {len(p.algorithms)} algorithms × (tuned, default) × "
        f"operators ({', '.join(p.operators)}) · "
        f"{seeds} evaluation seeds · {p.evaluation.evaluations} evaluations per run · "
        f"tuning: {p.tuning.trials} target runs of {p.tuning.evaluations} evaluations per "
        f"algorithm and {p.tuning.per.replace('_', ' ')} · mode `{p.mode}` · "
        f"{sum(len(v) for v in study.runs.values())} runs finished, {len(study.failed)} failed.",
        "",
        "## Table I — HV as a percentage of the best variant (the paper's table)",
        "",
        f"Median over {seeds} seeds of each variant's hypervolume, as a percentage of the best median "
        "on the instance (the best is 100 %). Study box (SPEC §7: ideal point to the worst value of "
        "each objective over every run compared and the reference front), paper's two-objective "
        "space (½ length~ + ½ energy~, risk~), reference point 1.1. † generated look-alike instance; "
        "‡ reconstructed from the dataset's own random stream (the file was never published; "
        "docs/instances.md). Beyond the paper's six columns: each algorithm tuned with another "
        "operator set (flyover: docs/emo.md), where params.yaml's operators list it.",
        "",
        table_one_markdown(one),
        "## Table I beside the paper's",
        "",
        "The paper's instances only (published and reconstructed; generated look-alikes are left "
        "out). Each cell: ours | the paper's Table I (single runs; ours are medians over seeds), HV "
        "as a percentage of the row's best; the best tuned and the best default algorithm per row; "
        "how often tuned beats default; the spread of the values (out/table1_paper.{md,csv,tex}).",
        "",
        paper_tables(one)[0],
        *_configurator_section(written, path),
        "## Table II — against the reference front",
        "",
        "HV % of the exact front where the reference is exact; where it is a (1+ε)-approximate front "
        "A (every Pareto-optimal point (1+ε)-dominated by a point of A), HV % of A, with the true HV % "
        "of the exact front within [ρ·value, value] (shown for the median); where it is only the "
        "supported points, HV % of them, bounded the same way. ρ = HV(reference) / U, U the smaller "
        "of HV(A/(1+ε)) (approximate fronts) and the volume of the polytope that the weighted-sum "
        "optima of a supported-points sweep cut from the box (every feasible point satisfies "
        "w·f ≥ min w·f; docs/exact.md). IGD+ to "
        "the reference. Exact box (ideal to the exact front's nadir; payoff-table nadir where the "
        "reference is not exact), three objectives; median [interquartile range] over seeds. "
        "p: two-sided Wilcoxon "
        "rank-sum test of tuned against default, Holm-corrected over the table's tests; Better: "
        "the variant significantly better at α = 0.05 on HV or IGD+. Operators: the operator set of "
        "the row's tuned and default variants.",
        "",
        table_two_markdown(two),
        "## Figures",
        "",
    ]
    for file in written["fronts"]:
        lines += [f"![fronts]({_rel(file, path)})", ""]
    if "convergence" in written:
        lines += [
            "HV convergence (study box, two-objective space; median over instances and seeds of "
            "the test case, band: interquartile range), recomputed from the runs' checkpoints:",
            "",
            f"![convergence]({_rel(written['convergence'], path)})",
            "",
        ]
    if "convergence_cpu" in written:
        lines += [
            "The same against the runs' CPU seconds (the median time of each grid point; the "
            "flyover operators' graph searches cost time that evaluations do not count):",
            "",
            f"![convergence against CPU seconds]({_rel(written['convergence_cpu'], path)})",
            "",
        ]
    lines += [
        f"Length versus energy (the paper's Fig. 2), Pearson r = {written['correlation_r']:.3f}:",
        "",
        f"![correlation]({_rel(written['correlation'], path)})",
        "",
        "One planned path over the obstacles and its altitude profile (the paper's Fig. 3):",
        "",
        f"![path]({_rel(written['path'], path)})",
        "",
        "Tables as LaTeX and CSV: `results/out/table1.{tex,csv}`, `results/out/table2.{tex,csv}`; "
        "every figure also as PDF in `results/out/figures/`.",
        "",
        "## Reference fronts",
        "",
        "HV bound ρ: where the reference is not exact, the true HV % of a run (against the exact "
        "front) lies within [ρ·value, value] of the HV % measured against the reference (Table II).",
        "",
        *reference_table(study, true_factors),
        "",
        "## Tuned configurations",
        "",
        *_tuning_table(study),
        "",
        "## Time per stage",
        "",
        "Wall-clock of the stage's last run (a stage that reused cached runs or tunings is faster than from nothing).",
        "",
        *_stage_table(study.stage_seconds),
        "",
    ]
    if study.failed:
        lines += ["## Failed runs", ""]
        lines += [
            f"- {algorithm} {f.variant} on {f.instance}, seed {f.seed}: {f.error}" for algorithm, f in study.failed
        ]
        lines.append("")
    lines += [
        "## Machine",
        "",
        f"- {machine['platform']}, Python {machine['python']}",
        f"- {machine['cpu']}, {machine['cores']} cores, {machine['memory_gib']} GiB",
        "- " + ", ".join(f"{k} {v}" for k, v in machine["packages"].items()),
        "",
        "## Parameters used",
        "",
        "```yaml",
        yaml.safe_dump(p.as_dict(), sort_keys=False).rstrip(),
        "```",
        "",
    ]
    with atomic_path(path) as tmp:
        tmp.write_text("\n".join(lines))
    return path
