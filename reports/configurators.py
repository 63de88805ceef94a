"""The configurator table: does SMAC3's MAC-style search beat random sampling at the same budget?

Per algorithm, operator set and test case, the evaluation seeds' HV (study box, Table I's) and HV
as a percentage of the reference front's (exact box, Table II's) of the MAC-tuned, random-tuned and
default variants (every instance of the test case, every seed), with two-sided Wilcoxon rank-sum
tests of MAC against random, MAC against default and random against default on the study-box HV,
Holm-corrected over the whole table (``reports.stats``). And per tuning, what it did: distinct
configurations, trials per configuration, the share of trials with HV 0, SMAC3's seed.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

from flyover.reports import variants as variant_names
from flyover.reports.stats import Comparison, Summary, compare_all, summary
from flyover.reports.tables import ALGORITHM_LABELS, InstanceRow, csv_text, iqr_text, md_row

# the table's columns, by configuration source: every configurator, SMAC3's first, then the default
SOURCES = (*variant_names.CONFIGURATORS, variant_names.DEFAULT.name)
PAIRS = tuple(itertools.combinations(SOURCES, 2))  # the tests of a row: each pair of columns, in order


@dataclass(frozen=True)
class ConfiguratorRow:
    algorithm: str
    operators: str
    test_case: str
    hv: dict[str, Summary]  # source -> study-box HV over the test case's instances and seeds
    hv_percent: dict[str, Summary]  # source -> HV % of the reference front
    tests: dict[tuple[str, str], Comparison]  # (first, second) -> test on the study-box HV


def _values(table: dict, instances, column) -> list[float]:
    return [v for name in instances for v in table.get(name, {}).get(column, [])]


def configurator_table(
    rows: list[InstanceRow], algorithms, operator_sets, study_hv: dict, hv_percent: dict
) -> list[ConfiguratorRow]:
    """``study_hv[instance][(algorithm, variant)]`` and ``hv_percent[...]``: per-seed values. One
    row per algorithm, operator set and test case; the tests' verdicts name the significantly
    better source ("none" when Holm's p is not below 0.05)."""
    groups: dict[str, list[str]] = {}
    for row in rows:
        groups.setdefault(row.group, []).append(row.instance)
    cells = []
    for algorithm in algorithms:
        for operators in operator_sets:
            names = {
                s: variant_names.Variant(variant_names.operator_set(operators), variant_names.source(s)).name
                for s in SOURCES
            }
            for group, instances in groups.items():
                hv = {s: _values(study_hv, instances, (algorithm, names[s])) for s in SOURCES}
                percent = {s: _values(hv_percent, instances, (algorithm, names[s])) for s in SOURCES}
                cells.append((algorithm, operators, group, hv, percent))
    pairs = [(hv[a], hv[b]) for *_, hv, _ in cells for a, b in PAIRS]
    comparisons = iter(compare_all(pairs))  # Holm over every test of the table
    out = []
    for algorithm, operators, group, hv, percent in cells:
        tests = {}
        for a, b in PAIRS:
            c = next(comparisons)
            verdict = {"tuned": a, "default": b}.get(c.verdict, "none")  # compare_all's names: first, second
            tests[(a, b)] = Comparison(c.statistic, c.p, c.p_holm, verdict)
        out.append(
            ConfiguratorRow(
                algorithm,
                operators,
                group,
                {s: summary(v) for s, v in hv.items()},
                {s: summary(v) for s, v in percent.items()},
                tests,
            )
        )
    return out


def _cell(s: Summary, digits: int) -> str:
    return iqr_text(s, digits, missing="–")


def _p(c: Comparison) -> str:
    if c.p_holm != c.p_holm:  # NaN: a sample is empty
        return "–"
    mark = f" ({c.verdict})" if c.verdict != "none" else ""
    return f"{c.p_holm:.3g}{mark}"


def configurator_markdown(rows: list[ConfiguratorRow]) -> str:
    head = (
        "| Algorithm | Operators | Test case | HV MAC | HV random | HV default | HV % MAC | HV % random "
        "| HV % default | p MAC–random | p MAC–default | p random–default |"
    )
    lines = [head, "|" + "---|" * 12]
    for r in rows:
        lines.append(
            md_row(
                [
                    ALGORITHM_LABELS.get(r.algorithm, r.algorithm),
                    r.operators,
                    r.test_case,
                    *(_cell(r.hv[s], 4) for s in SOURCES),
                    *(_cell(r.hv_percent[s], 1) for s in SOURCES),
                    *(_p(r.tests[pair]) for pair in PAIRS),
                ]
            )
        )
    return "\n".join(lines) + "\n"


def configurator_csv(rows: list[ConfiguratorRow]) -> str:
    return csv_text(
        [
            "algorithm",
            "operators",
            "test_case",
            *(f"hv_{s}_{q}" for s in SOURCES for q in ("median", "q25", "q75", "n")),
            *(f"hv_percent_{s}_median" for s in SOURCES),
            *(f"{k}_{a}_{b}" for a, b in PAIRS for k in ("p_holm", "better")),
        ],
        (
            [
                r.algorithm,
                r.operators,
                r.test_case,
                *(v for s in SOURCES for v in (r.hv[s].median, r.hv[s].q25, r.hv[s].q75, r.hv[s].n)),
                *(r.hv_percent[s].median for s in SOURCES),
                *(v for pair in PAIRS for v in (r.tests[pair].p_holm, r.tests[pair].verdict)),
            ]
            for r in rows
        ),
    )


# ---- what each tuning did -----------------------------------------------------------------------


@dataclass(frozen=True)
class TuningRow:
    algorithm: str
    operators: str
    configurator: str
    group: str
    trials: int | None
    configurations: int | None
    trials_per_configuration: float | None  # the mean
    hv_zero_share: float | None  # successful trials with HV 0 in the tuning box
    smac_seed: int | None
    incumbent: dict | None


def tunings_markdown(rows: list[TuningRow]) -> str:
    def number(value, fmt):
        return "–" if value is None else format(value, fmt)

    lines = [
        "| Algorithm | Operators | Configurator | Training set | Trials | Configurations | Trials per "
        "configuration | HV-0 share | SMAC3 seed | Incumbent |",
        "|" + "---|" * 10,
    ]
    for r in rows:
        incumbent = ", ".join(
            f"{k} {v:.3g}" if isinstance(v, float) else f"{k} {v}"
            for k, v in (r.incumbent or {}).items()
            if k not in ("algorithm", "mode") and v is not None
        )
        lines.append(
            f"| {ALGORITHM_LABELS.get(r.algorithm, r.algorithm)} | {r.operators} | {r.configurator} | {r.group} "
            f"| {number(r.trials, 'd')} | {number(r.configurations, 'd')} "
            f"| {number(r.trials_per_configuration, '.2f')} "
            f"| {'–' if r.hv_zero_share is None else f'{100 * r.hv_zero_share:.1f} %'} "
            f"| {number(r.smac_seed, 'd')} | {incumbent} |"
        )
    return "\n".join(lines) + "\n"


def repeated_incumbents(rows: list[TuningRow]) -> list[tuple[TuningRow, TuningRow]]:
    """Pairs of different tunings whose incumbents are the same configuration."""
    out = []
    for i, a in enumerate(rows):
        for b in rows[i + 1 :]:
            if a.incumbent and a.incumbent == b.incumbent:
                out.append((a, b))
    return out
