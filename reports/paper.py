"""Our Table I beside the paper's: per cell ours | paper, per-row winners, tuned against default.

The paper's Table I (``data/paper_table1.csv``, transcribed from the paper's LaTeX source) gives,
per instance T1-1 .. T5-4, each variant's HV as a percentage of the best of the six; ours is the
same quantity on medians over seeds (``reports.tables.table_one``). Only the paper's instances
are compared — our rows whose label is in the paper's table, published or reconstructed (a
generated look-alike labelled T1-2 is not the paper's T1-2) — and only the paper's six columns.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from flyover.reports.tables import (
    ALGORITHM_LABELS,
    VARIANTS,
    InstanceRow,
    TableI,
    csv_number,
    csv_text,
    latex_row_label,
    latex_tabular,
    latex_text,
    md_row,
    percent_text,
    row_label,
)

PAPER_TABLE = Path(__file__).with_name("data") / "paper_table1.csv"
TIE = 1e-9  # percentages this close to a row's best share the win


@dataclass(frozen=True)
class PaperTable:
    labels: list[str]  # T1-1 ... T5-4
    columns: list[tuple[str, str]]  # (algorithm, variant), as in the file's header
    percent: np.ndarray  # (rows, columns)


def read_paper_table(path=PAPER_TABLE) -> PaperTable:
    """The transcription: ``#`` comment lines, then ``label,<algorithm>_<variant>,...``."""
    lines = [line for line in Path(path).read_text().splitlines() if line and not line.startswith("#")]
    reader = csv.reader(lines)
    header = next(reader)
    columns: list = [tuple(name.rsplit("_", 1)) for name in header[1:]]
    labels, values = [], []
    for row in reader:
        labels.append(row[0])
        values.append([float(x) for x in row[1:]])
    return PaperTable(labels, columns, np.array(values))


@dataclass(frozen=True)
class Side:
    """One side (ours or the paper's) of the comparison, on the shared rows and columns."""

    percent: np.ndarray  # (rows, columns)
    winners: dict[str, list[tuple[str, ...]]]  # variant -> per row, the best algorithms of that variant
    tuned_beats_default: int  # (row, algorithm) pairs where tuned > default
    pairs: int  # (row, algorithm) pairs compared

    @property
    def spread(self) -> tuple[float, float]:
        finite = self.percent[np.isfinite(self.percent)]
        return (float(finite.min()), float(finite.max())) if finite.size else (np.nan, np.nan)


@dataclass(frozen=True)
class Comparison:
    rows: list[InstanceRow]
    columns: list[tuple[str, str]]
    ours: Side
    paper: Side

    def winners_agree(self, variant: str) -> int:
        """Rows where one of our winners is one of the paper's (ties count as agreement)."""
        return sum(bool(set(a) & set(b)) for a, b in zip(self.ours.winners[variant], self.paper.winners[variant]))


def compare(ours: TableI, paper: PaperTable) -> Comparison:
    shared_columns = [c for c in paper.columns if c in ours.columns]
    index = {label: i for i, label in enumerate(paper.labels)}
    rows = [(i, row) for i, row in enumerate(ours.rows) if row.label in index and not row.generated]
    our_cols = [ours.columns.index(c) for c in shared_columns]
    paper_cols = [paper.columns.index(c) for c in shared_columns]
    ours_percent = (
        _of_best(ours.median_hv[np.ix_([i for i, _ in rows], our_cols)]) if rows else np.zeros((0, len(our_cols)))
    )
    paper_percent = (
        paper.percent[np.ix_([index[r.label] for _, r in rows], paper_cols)] if rows else np.zeros((0, len(paper_cols)))
    )
    return Comparison(
        [r for _, r in rows], shared_columns, _side(ours_percent, shared_columns), _side(paper_percent, shared_columns)
    )


def _of_best(medians: np.ndarray) -> np.ndarray:
    """Each row's medians as a percentage of its best over the paper's columns only (our Table I
    may hold more columns, e.g. another operator set, whose best would shift the percentages)."""
    finite = np.where(np.isfinite(medians), medians, -np.inf)
    best = np.max(finite, axis=1, keepdims=True) if medians.size else np.zeros((len(medians), 1))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(best > 0, 100.0 * medians / best, np.nan)


def _side(percent: np.ndarray, columns) -> Side:
    winners = {}
    for variant in VARIANTS:
        js = [j for j, (_, v) in enumerate(columns) if v == variant]
        winners[variant] = [_best([columns[j][0] for j in js], values[js]) for values in percent]
    beats, pairs = 0, 0
    for algorithm in dict.fromkeys(a for a, _ in columns):
        if (algorithm, "tuned") in columns and (algorithm, "default") in columns:
            tuned = percent[:, columns.index((algorithm, "tuned"))]
            default = percent[:, columns.index((algorithm, "default"))]
            both = np.isfinite(tuned) & np.isfinite(default)
            beats += int(np.sum(tuned[both] > default[both]))
            pairs += int(np.sum(both))
    return Side(percent, winners, beats, pairs)


def _best(algorithms: list[str], values: np.ndarray) -> tuple[str, ...]:
    if not np.any(np.isfinite(values)):
        return ()
    top = np.nanmax(values)
    return tuple(a for a, x in zip(algorithms, values) if np.isfinite(x) and x >= top - TIE)


# ---- formatting -----------------------------------------------------------------------------


def _percent(value: float) -> str:
    return percent_text(value, unit="")


def _names(winners: tuple[str, ...]) -> str:
    return "/".join(ALGORITHM_LABELS.get(a, a) for a in winners) or "—"


def _summary_lines(c: Comparison) -> list[str]:
    out = []
    for name, side in (("ours", c.ours), ("paper", c.paper)):
        low, high = side.spread
        out.append(
            f"{name}: tuned beats default in {side.tuned_beats_default} of {side.pairs} "
            f"(instance, algorithm) pairs; values from {_percent(low)} % to {_percent(high)} %"
        )
    for variant in VARIANTS:
        out.append(
            f"winner among the {variant} variants: the same as the paper's on "
            f"{c.winners_agree(variant)} of {len(c.rows)} instances"
        )
    return out


def comparison_markdown(c: Comparison) -> str:
    head = (
        ["Dataset"]
        + [f"{ALGORITHM_LABELS.get(a, a)} ({v})" for a, v in c.columns]
        + [f"best {v}: ours \\| paper" for v in VARIANTS]
    )
    lines = [md_row(head), "|" + "---|" + "---:|" * len(c.columns) + "---|" * len(VARIANTS)]
    for i, row in enumerate(c.rows):
        cells = [
            f"{_percent(c.ours.percent[i, j])} \\| {_percent(c.paper.percent[i, j])}" for j in range(len(c.columns))
        ]
        winners = [f"{_names(c.ours.winners[v][i])} \\| {_names(c.paper.winners[v][i])}" for v in VARIANTS]
        lines.append(md_row([row_label(row)] + cells + winners))
    return "\n".join(lines) + "\n\n" + "\n".join(f"- {line}" for line in _summary_lines(c)) + "\n"


def comparison_latex(c: Comparison) -> str:
    head = [
        "Dataset & "
        + " & ".join(f"{ALGORITHM_LABELS.get(a, a)} ({v})" for a, v in c.columns)
        + " & "
        + " & ".join(f"best {v}" for v in VARIANTS)
        + r" \\"
    ]
    body = []
    for i, row in enumerate(c.rows):
        cells = [f"{_percent(c.ours.percent[i, j])} | {_percent(c.paper.percent[i, j])}" for j in range(len(c.columns))]
        winners = [f"{_names(c.ours.winners[v][i])} | {_names(c.paper.winners[v][i])}" for v in VARIANTS]
        body.append((row.group, " & ".join([latex_row_label(row)] + [latex_text(x) for x in cells + winners]) + r" \\"))
    out = latex_tabular("l " + "r " * len(c.columns) + "l " * len(VARIANTS), head, body)
    out += ["% " + line.replace("%", r"\%") for line in _summary_lines(c)]
    return "\n".join(out) + "\n"


def comparison_csv(c: Comparison) -> str:
    return csv_text(
        [
            "instance",
            "label",
            "generated",
            "reconstructed",
            "algorithm",
            "variant",
            "ours_percent",
            "paper_percent",
            "ours_best_of_variant",
            "paper_best_of_variant",
        ],
        (
            [
                row.instance,
                row.label,
                int(row.generated),
                int(row.reconstructed),
                algorithm,
                variant,
                csv_number(c.ours.percent[i, j]),
                csv_number(c.paper.percent[i, j]),
                int(algorithm in c.ours.winners[variant][i]),
                int(algorithm in c.paper.winners[variant][i]),
            ]
            for i, row in enumerate(c.rows)
            for j, (algorithm, variant) in enumerate(c.columns)
        ),
    )


def paper_tables(ours: TableI, path=PAPER_TABLE) -> tuple[str, str, str]:
    """Markdown, LaTeX and CSV of our Table I beside the paper's."""
    c = compare(ours, read_paper_table(path))
    return comparison_markdown(c), comparison_latex(c), comparison_csv(c)
