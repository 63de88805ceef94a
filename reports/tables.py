"""Table I (the paper's layout) and Table II (against the reference front) from plain numbers.

Inputs are per-seed indicator values keyed by instance and by (algorithm, variant); this module
only summarises and formats (Markdown, LaTeX, CSV). Computing the indicators is reports.scoring's.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass

import numpy as np

from flyover.reports import variants as variant_names
from flyover.reports.stats import Comparison, Summary, compare_all, summary
from flyover.solvers.emo.components import ORIGINAL
from flyover.solvers.emo.table import LABELS

ALGORITHM_LABELS = LABELS  # from the algorithm table
VARIANTS = ("tuned", "default")  # the paper's six columns: each algorithm tuned, then default
VARIANT_LABELS = variant_names.LABELS


@dataclass(frozen=True)
class InstanceRow:
    instance: str  # file name, e.g. TestCase1_1
    label: str  # the paper's label, e.g. T1-1
    group: str  # test case, e.g. T1 (rules between groups)
    generated: bool
    reconstructed: bool = False  # rebuilt from the dataset's stream, the file was never published


# ---- Table I ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TableI:
    rows: list[InstanceRow]
    columns: list[tuple[str, str]]  # (algorithm, variant), tuned block first as in the paper
    percent: np.ndarray  # (rows, columns): median HV as % of the row's best median
    median_hv: np.ndarray  # (rows, columns): the medians themselves
    runs: np.ndarray  # (rows, columns): seeds that finished


def table_one(rows: list[InstanceRow], algorithms, hv: dict, variants=VARIANTS) -> TableI:
    """``hv[instance][(algorithm, variant)]`` = HV per seed (study box, two-objective space); one
    block of columns per variant, in the order of ``variants``."""
    columns = [(a, v) for v in variants for a in algorithms]
    medians = np.full((len(rows), len(columns)), np.nan)
    runs = np.zeros_like(medians, dtype=int)
    for i, row in enumerate(rows):
        for j, column in enumerate(columns):
            s = summary(hv.get(row.instance, {}).get(column, []))
            medians[i, j], runs[i, j] = s.median, s.n
    best = np.nanmax(np.where(np.isfinite(medians), medians, -np.inf), axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        percent = np.where(best > 0, 100.0 * medians / best, np.nan)
    return TableI(rows, columns, percent, medians, runs)


def table_one_markdown(table: TableI) -> str:
    head = ["Dataset"] + [f"{ALGORITHM_LABELS[a]} ({VARIANT_LABELS[v]})" for a, v in table.columns]
    lines = [md_row(head), md_row(["---"] + ["---:"] * len(table.columns))]
    for row, values in zip(table.rows, table.percent):
        cells = [_bold_best(percent_text(x), x) for x in values]
        lines.append(md_row([row_label(row)] + cells))
    return "\n".join(lines) + "\n"


def table_one_latex(table: TableI) -> str:
    blocks = list(dict.fromkeys(v for _, v in table.columns))
    head = [
        "".join(
            rf"& \multicolumn{{{sum(v == b for _, v in table.columns)}}}{{c}}{{{_block_label(b)}}} " for b in blocks
        )
        + r"\\",
        rf"\cline{{2-{1 + len(table.columns)}}}",
        "Dataset & " + " & ".join(ALGORITHM_LABELS[a] for a, _ in table.columns) + r" \\",
    ]
    body = [
        (row.group, " & ".join([latex_row_label(row)] + [latex_text(percent_text(x)) for x in values]) + r" \\")
        for row, values in zip(table.rows, table.percent)
    ]
    return "\n".join(latex_tabular("c " * (1 + len(table.columns)), head, body)) + "\n"


def _block_label(variant: str) -> str:
    return variant_names.named(variant).block_label


def table_one_csv(table: TableI) -> str:
    return csv_text(
        [
            "instance",
            "label",
            "generated",
            "algorithm",
            "variant",
            "hv_percent_of_best",
            "median_hv",
            "runs",
            "reconstructed",
        ],
        (
            [
                row.instance,
                row.label,
                int(row.generated),
                algorithm,
                variant,
                csv_number(table.percent[i, j]),
                csv_number(table.median_hv[i, j]),
                table.runs[i, j],
                int(row.reconstructed),
            ]
            for i, row in enumerate(table.rows)
            for j, (algorithm, variant) in enumerate(table.columns)
        ),
    )


# ---- Table II -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class TableIIRow:
    row: InstanceRow
    algorithm: str
    exact_reference: bool
    hv_percent: dict[str, Summary]  # variant -> HV as % of the reference front's HV
    igd_plus: dict[str, Summary]  # variant -> IGD+ to the reference front
    hv_test: Comparison  # tuned vs default on HV %, Holm over the table
    igd_test: Comparison  # tuned vs default on IGD+ (smaller is better)
    reference_eps: float | None = None  # the reference is a (1 + eps)-approximate front (None: supported points)
    hv_true_factor: float | None = None  # a non-exact reference: the true HV % lies within [factor * HV %, HV %]
    operators: str = ORIGINAL  # the operator set of the row's two variants


def table_two(
    rows: list[InstanceRow],
    algorithms,
    hv_percent: dict,
    igd_plus: dict,
    exact: dict,
    approximate: dict | None = None,
    operator_sets=(ORIGINAL,),
) -> list[TableIIRow]:
    """``hv_percent[instance][(algorithm, variant)]`` and ``igd_plus[...]`` per seed (exact box,
    three objectives); ``exact[instance]`` says whether the reference front is exact;
    ``approximate[instance]`` = (eps, factor) for a non-exact one, eps None for supported points
    (see :func:`reports.scoring.hv_true_factor`). One row per instance, algorithm and operator set (its
    tuned and default variants, reports.variants)."""
    approximate = approximate or {}
    keys = [(row, a, o) for row in rows for a in algorithms for o in operator_sets]

    def samples(values, row, algorithm, operators):
        by = values.get(row.instance, {})
        return tuple(by.get((algorithm, variant_names.variant(operators, kind)), []) for kind in variant_names.KINDS)

    hv_tests = compare_all([samples(hv_percent, *k) for k in keys], larger_is_better=True)
    igd_tests = compare_all([samples(igd_plus, *k) for k in keys], larger_is_better=False)
    out = []
    for (row, algorithm, operators), hv_test, igd_test in zip(keys, hv_tests, igd_tests):
        eps, factor = approximate.get(row.instance, (None, None))
        hv_runs, igd_runs = samples(hv_percent, row, algorithm, operators), samples(igd_plus, row, algorithm, operators)
        out.append(
            TableIIRow(
                row,
                algorithm,
                bool(exact.get(row.instance, False)),
                {kind: summary(hv) for kind, hv in zip(variant_names.KINDS, hv_runs)},
                {kind: summary(igd) for kind, igd in zip(variant_names.KINDS, igd_runs)},
                hv_test,
                igd_test,
                eps,
                factor,
                operators,
            )
        )
    return out


def iqr_text(s: Summary, digits: int, unit: str = "", missing: str = "—") -> str:
    """``median [q25, q75]`` with ``digits`` decimals (the unit after the median), ``missing`` for
    an empty sample."""
    if not s.n:
        return missing
    return f"{s.median:.{digits}f}{unit} [{s.q25:.{digits}f}, {s.q75:.{digits}f}]"


def _p(value: float) -> str:
    return "—" if not np.isfinite(value) else (f"{value:.3f}" if value >= 0.001 else "<0.001")


TABLE_TWO_HEAD = [
    "Dataset",
    "Reference",
    "Algorithm",
    "Operators",
    "HV % tuned",
    "HV % default",
    "IGD+ tuned",
    "IGD+ default",
    "p (HV, Holm)",
    "p (IGD+, Holm)",
    "Better",
]


def _reference_kind(r: TableIIRow) -> str:
    """exact, or the kind of reference with its rho (the row's true HV % lies within [rho p, p])."""
    if r.exact_reference:
        return "exact"
    kind = f"(1+{r.reference_eps:g})-approximate" if r.reference_eps is not None else "supported"
    known = r.hv_true_factor is not None and np.isfinite(r.hv_true_factor)
    return f"{kind}, ρ {r.hv_true_factor:.3f}" if known else kind


def _hv_cell(r: TableIIRow, variant: str) -> str:
    """HV % (median [IQR]); where the reference is not exact and rho bounds its HV
    (:func:`reports.scoring.hv_true_factor`), also the interval of the true median."""
    s = r.hv_percent[variant]
    cell = iqr_text(s, 1, "%")
    if s.n and r.hv_true_factor is not None and np.isfinite(r.hv_true_factor):
        cell += f", true {r.hv_true_factor * s.median:.1f}–{s.median:.1f}%"
    return cell


def _table_two_cells(r: TableIIRow) -> list[str]:
    verdicts = {r.hv_test.verdict, r.igd_test.verdict} - {"none"}
    better = "/".join(sorted(verdicts)) if verdicts else "no difference"
    return [
        row_label(r.row),
        _reference_kind(r),
        ALGORITHM_LABELS[r.algorithm],
        r.operators,
        _hv_cell(r, "tuned"),
        _hv_cell(r, "default"),
        iqr_text(r.igd_plus["tuned"], 3),
        iqr_text(r.igd_plus["default"], 3),
        _p(r.hv_test.p_holm),
        _p(r.igd_test.p_holm),
        better,
    ]


def table_two_markdown(rows: list[TableIIRow]) -> str:
    lines = [md_row(TABLE_TWO_HEAD), md_row(["---"] * 4 + ["---:"] * 6 + ["---"])]
    lines += [md_row(_table_two_cells(r)) for r in rows]
    return "\n".join(lines) + "\n"


def table_two_latex(rows: list[TableIIRow]) -> str:
    head = [latex_text(" & ".join(TABLE_TWO_HEAD)) + r" \\"]
    body = [(r.row.group, " & ".join(latex_text(c) for c in _table_two_cells(r)) + r" \\") for r in rows]
    return "\n".join(latex_tabular("l l l l r r r r r r l", head, body)) + "\n"


def table_two_csv(rows: list[TableIIRow]) -> str:
    return csv_text(
        [
            "instance",
            "label",
            "exact_reference",
            "algorithm",
            "variant",
            "hv_percent_median",
            "hv_percent_q25",
            "hv_percent_q75",
            "igd_plus_median",
            "igd_plus_q25",
            "igd_plus_q75",
            "runs",
            "hv_p",
            "hv_p_holm",
            "igd_plus_p",
            "igd_plus_p_holm",
            "better",
            "reference_eps",
            "hv_true_factor",
        ],
        (_table_two_csv_row(r, kind) for r in rows for kind in variant_names.KINDS),
    )


def _table_two_csv_row(r: TableIIRow, kind: str) -> list:
    hv, igd = r.hv_percent[kind], r.igd_plus[kind]
    verdicts = {r.hv_test.verdict, r.igd_test.verdict} - {"none"}
    return [
        r.row.instance,
        r.row.label,
        int(r.exact_reference),
        r.algorithm,
        variant_names.variant(r.operators, kind),
        *map(csv_number, (hv.median, hv.q25, hv.q75, igd.median, igd.q25, igd.q75)),
        hv.n,
        *map(csv_number, (r.hv_test.p, r.hv_test.p_holm, r.igd_test.p, r.igd_test.p_holm)),
        "/".join(sorted(verdicts)) or "none",
        *("" if v is None else csv_number(v) for v in (r.reference_eps, r.hv_true_factor)),
    ]


# ---- formatting helpers (also the paper comparison's and the configurator table's) ----------------


def row_label(row: InstanceRow) -> str:
    """The row's label, marked † for a generated instance and ‡ for a reconstructed one."""
    return row.label + ("†" if row.generated else "‡" if row.reconstructed else "")


def latex_row_label(row: InstanceRow) -> str:
    """:func:`row_label` in LaTeX."""
    return row.label + (r"$^\dagger$" if row.generated else r"$^\ddagger$" if row.reconstructed else "")


def percent_text(value: float, unit: str = "%") -> str:
    """A percentage with two decimals, "—" when not finite."""
    return "—" if not np.isfinite(value) else f"{value:.2f}{unit}"


def md_row(cells) -> str:
    return "| " + " | ".join(cells) + " |"


def latex_text(text: str) -> str:
    """A cell's text in LaTeX: %, the em dash of a missing value, <, and rho."""
    return text.replace("%", r"\%").replace("—", "--").replace("<", "$<$").replace("ρ", r"$\rho$")


def latex_tabular(spec: str, head: list[str], body) -> list[str]:
    """The lines of a tabular with column ``spec``: ruled, the ``head`` lines, ruled, then the
    ``body``, (group, line) pairs in order with a rule between test cases, ruled."""
    out = [r"\begin{tabular}{" + spec.strip() + "}", r"\hline", *head, r"\hline"]
    previous = None
    for group, line in body:
        if previous is not None and group != previous:
            out.append(r"\hline")
        previous = group
        out.append(line)
    return out + [r"\hline", r"\end{tabular}"]


def csv_text(header: list[str], rows) -> str:
    """CSV text (``\\n`` line ends) of the header and the rows."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    writer.writerows(rows)
    return buffer.getvalue()


def csv_number(value) -> str:
    """Six significant digits; empty for None or a number that is not finite."""
    return "" if value is None or not np.isfinite(value) else f"{float(value):.6g}"


def _bold_best(text: str, value: float) -> str:
    return f"**{text}**" if np.isfinite(value) and abs(value - 100.0) < 1e-9 else text
