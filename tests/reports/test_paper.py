"""The paper's Table I: the committed transcription against the paper's LaTeX, and the
side-by-side comparison on a small synthetic table whose answers are counted by hand."""

from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path

import numpy as np

from flyover.reports.paper import (
    PAPER_TABLE,
    compare,
    comparison_csv,
    comparison_latex,
    comparison_markdown,
    read_paper_table,
)
from flyover.reports.tables import InstanceRow, TableI
from tests.conftest import SHARED

PAPER_TEX = SHARED / "paper" / "golabi2021-bypassing-or-flying-above.tex"
ALGORITHMS = ("spea2", "nsga2", "nsga3")
COLUMNS = [(a, v) for v in ("tuned", "default") for a in ALGORITHMS]


def latex_table_one(tex: str) -> dict[str, list[float]]:
    """Rows ``T<t>-<v> & x\\% & ... \\\\`` of the table labelled Tab:table1."""
    end = tex.index(r"\label{Tab:table1}")
    begin = tex.rindex(r"\begin{tabular}", 0, end)
    rows = {}
    for label, cells in re.findall(r"^\s*(T\d-\d)\s*&(.*?)\\\\", tex[begin:end], re.M):
        rows[label] = [float(c.strip().replace(r"\%", "")) for c in cells.split("&")]
    return rows


# sha256 of the LaTeX Table I's rows as JSON ({"T1-1": [...], ...}): without the paper at hand (a
# fresh clone), the transcription is checked against the rows it was checked against with it
TABLE_ONE_SHA256 = "7aceae57411452bd1da468918bb57637331588e59ed69f2e78e1bc41e1f34239"


def rows_digest(rows: dict[str, list[float]]) -> str:
    return hashlib.sha256(json.dumps(rows).encode()).hexdigest()


def test_transcription_matches_the_papers_latex():
    table = read_paper_table()
    assert table.columns == COLUMNS
    assert rows_digest(dict(zip(table.labels, table.percent.tolist()))) == TABLE_ONE_SHA256
    if PAPER_TEX.exists():
        from_tex = latex_table_one(PAPER_TEX.read_text())
        assert len(from_tex) == 20 and table.labels == list(from_tex)
        np.testing.assert_array_equal(table.percent, np.array(list(from_tex.values())))
        assert rows_digest(from_tex) == TABLE_ONE_SHA256


def test_transcription_names_its_source_and_is_well_formed():
    text = PAPER_TABLE.read_text()
    assert "Source:" in text and "Table I" in text
    table = read_paper_table()
    assert table.percent.shape == (20, 6)
    assert table.labels == [f"T{t}-{v}" for t in range(1, 6) for v in range(1, 5)]
    assert np.all(np.isclose(table.percent.max(axis=1), 100.0))  # each row's best is 100 %


def synthetic(tmp_path: Path):
    """Three of our rows (one a generated look-alike, so not the paper's instance) and a paper
    table of three rows."""
    paper_file = tmp_path / "paper.csv"
    paper_file.write_text(
        "# Source: a test\nlabel," + ",".join(f"{a}_{v}" for a, v in COLUMNS) + "\n"
        "T1-1,100,90,100,80,95,70\n"
        "T2-3,100,100,100,100,100,100\n"
        "T3-2,99,100,98,97,96,100\n"
    )
    rows = [
        InstanceRow("TestCase1_1", "T1-1", "T1", False),
        InstanceRow("gen100_v3", "T2-3", "T2", True),
        InstanceRow("TestCase3_2_reconstructed", "T3-2", "T3", False, reconstructed=True),
    ]
    percent = np.array(
        [[90.0, 100.0, 80.0, 95.0, 85.0, np.nan], [1, 2, 3, 4, 5, 6], [100.0, 97.0, 99.0, 99.5, 60.0, 66.0]]
    )
    ours = TableI(rows, COLUMNS, percent, percent.copy(), np.full(percent.shape, 3))
    return compare(ours, read_paper_table(paper_file))


def test_comparison_counts_winners_and_tuned_against_default(tmp_path):
    c = synthetic(tmp_path)
    assert [r.label for r in c.rows] == ["T1-1", "T3-2"]  # the paper's instances only
    assert c.ours.winners["tuned"] == [("nsga2",), ("spea2",)]
    assert c.paper.winners["tuned"] == [("spea2", "nsga3"), ("nsga2",)]  # a tie shares the win
    assert c.ours.winners["default"] == [("spea2",), ("spea2",)]
    assert c.paper.winners["default"] == [("nsga2",), ("nsga3",)]
    # ours: T1-1 90>95 no, 100>85 yes, nsga3 default missing; T3-2 100>99.5, 97>60, 99>66
    assert (c.ours.tuned_beats_default, c.ours.pairs) == (4, 5)
    # paper: T1-1 100>80, 90>95 no, 100>70; T3-2 99>97, 100>96, 98>100 no
    assert (c.paper.tuned_beats_default, c.paper.pairs) == (4, 6)
    assert c.ours.spread == (60.0, 100.0) and c.paper.spread == (70.0, 100.0)
    assert c.winners_agree("tuned") == 0 and c.winners_agree("default") == 0


def test_comparison_formats_show_both_sides_and_the_marks(tmp_path):
    c = synthetic(tmp_path)
    md = comparison_markdown(c)
    assert "| T1-1 | 90.00 \\| 100.00 |" in md and "T3-2‡" in md and "—" in md
    assert "NSGA-II \\| SPEA-II/NSGA-III" in md
    assert "tuned beats default in 4 of 5" in md and "from 60.00 % to 100.00 %" in md
    tex = comparison_latex(c)
    assert r"T3-2$^\ddagger$" in tex and tex.count(r"\hline") == 4  # a rule between T1 and T3
    lines = comparison_csv(c).splitlines()
    assert len(lines) == 1 + 2 * 6
    assert lines[1].startswith("TestCase1_1,T1-1,0,0,spea2,tuned,90,100,0,1")


def test_comparison_reads_only_the_papers_columns_of_a_wider_table(tmp_path):
    """A flyover column that beats every paper column must not shift our side's percentages."""
    synthetic(tmp_path)  # writes the paper table
    rows = [InstanceRow("TestCase1_1", "T1-1", "T1", False)]
    medians = np.array([[0.45, 0.5, 0.4, 0.475, 0.425, 0.3, 5.0, 5.0, 5.0]])  # the last three: flyover
    columns = COLUMNS + [(a, "flyover_tuned") for a in ALGORITHMS]
    percent = 100 * medians / medians.max(axis=1, keepdims=True)
    ours = TableI(rows, columns, percent, medians, np.full(medians.shape, 3))
    shown = compare(ours, read_paper_table(tmp_path / "paper.csv"))
    assert shown.columns == COLUMNS
    np.testing.assert_allclose(shown.ours.percent[0], 100 * medians[0, :6] / 0.5)
