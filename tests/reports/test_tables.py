"""Table I and II from hand-made indicator values: percentages, medians, layout."""

import csv
import io

import numpy as np
import pytest

from flyover.reports.tables import (
    InstanceRow,
    table_one,
    table_one_csv,
    table_one_latex,
    table_one_markdown,
    table_two,
    table_two_csv,
    table_two_latex,
    table_two_markdown,
)

ALGORITHMS = ("spea2", "nsga2", "nsga3")
ROWS = [InstanceRow("TestCase1_1", "T1-1", "T1", False), InstanceRow("Gen2_4", "T2-4", "T2", True)]


def _hv():
    return {
        "TestCase1_1": {
            ("spea2", "tuned"): [0.5, 0.6, 0.4],
            ("nsga2", "tuned"): [0.25, 0.25],
            ("nsga3", "tuned"): [0.2],
            ("spea2", "default"): [0.1, 0.3],
            ("nsga2", "default"): [0.0],
            ("nsga3", "default"): [],
        },
        "Gen2_4": {
            (a, v): [0.8] if (a, v) == ("nsga3", "default") else [0.4] for a in ALGORITHMS for v in ("tuned", "default")
        },
    }


def test_table_one_is_each_median_as_percent_of_the_rows_best():
    table = table_one(ROWS, ALGORITHMS, _hv())
    assert table.columns[:3] == [(a, "tuned") for a in ALGORITHMS]
    first, second = table.percent
    assert first[:5] == pytest.approx([100.0, 50.0, 40.0, 40.0, 0.0])
    assert np.isnan(first[5]) and table.runs[0, 5] == 0
    assert second == pytest.approx([50.0] * 5 + [100.0])
    assert np.nanmax(table.percent, axis=1) == pytest.approx([100.0, 100.0])


def test_table_one_formats():
    table = table_one(ROWS, ALGORITHMS, _hv())
    md = table_one_markdown(table).splitlines()
    assert len(md) == 2 + len(ROWS) and "**100.00%**" in md[2] and md[3].startswith("| T2-4†")
    tex = table_one_latex(table)
    assert r"\multicolumn{3}{c}{Algorithms + tuning}" in tex and r"100.00\%" in tex
    assert tex.count(r"\hline") == 4  # top, under the header, between test cases, bottom
    rows = list(csv.DictReader(io.StringIO(table_one_csv(table))))
    assert len(rows) == 12 and rows[0]["hv_percent_of_best"] == "100"


def test_table_one_marks_reconstructed_rows_apart_from_generated_ones():
    rows = [ROWS[0], InstanceRow("Gen2_4", "T3-4", "T3", False, reconstructed=True)]
    table = table_one(rows, ALGORITHMS, _hv())
    assert table_one_markdown(table).splitlines()[3].startswith("| T3-4‡ |")
    assert r"T3-4$^\ddagger$ &" in table_one_latex(table) and r"\dagger" not in table_one_latex(table)
    csv_rows = csv.DictReader(io.StringIO(table_one_csv(table)))
    flags = [(r["label"], r["generated"], r["reconstructed"]) for r in csv_rows]
    assert set(flags) == {("T1-1", "0", "0"), ("T3-4", "0", "1")}


def test_table_one_row_with_no_hv_has_no_best():
    table = table_one(ROWS[:1], ALGORITHMS, {"TestCase1_1": {("spea2", "tuned"): [0.0]}})
    assert np.isnan(table.percent).all()


def test_table_two_summaries_tests_and_formats():
    rng = np.random.default_rng(1)
    hv = {
        "TestCase1_1": {
            ("nsga2", "tuned"): list(rng.uniform(90, 95, 10)),
            ("nsga2", "default"): list(rng.uniform(40, 50, 10)),
        }
    }
    igd = {"TestCase1_1": {("nsga2", "tuned"): [0.01] * 10, ("nsga2", "default"): [0.2] * 10}}
    (row,) = table_two(ROWS[:1], ("nsga2",), hv, igd, {"TestCase1_1": True})
    assert row.hv_percent["tuned"].median == pytest.approx(np.median(hv["TestCase1_1"][("nsga2", "tuned")]))
    assert row.hv_test.verdict == "tuned" and row.igd_test.verdict == "tuned"
    assert row.exact_reference
    md = table_two_markdown([row])
    assert "exact" in md and "| tuned |" in md
    assert r"\%" in table_two_latex([row])
    lines = list(csv.DictReader(io.StringIO(table_two_csv([row]))))
    assert [line["variant"] for line in lines] == ["tuned", "default"] and lines[0]["better"] == "tuned"


def test_table_one_adds_the_flyover_tuned_columns_after_the_papers_six():
    hv = _hv()
    hv["TestCase1_1"].update({(a, "flyover_tuned"): [1.0] for a in ALGORITHMS})
    table = table_one(ROWS[:1], ALGORITHMS, hv, ("tuned", "default", "flyover_tuned"))
    assert table.columns[6:] == [(a, "flyover_tuned") for a in ALGORITHMS]
    # the row's best is now a flyover column: the paper's columns are a share of it
    assert table.percent[0] == pytest.approx([50.0, 25.0, 20.0, 20.0, 0.0, np.nan, 100.0, 100.0, 100.0], nan_ok=True)
    tex = table_one_latex(table)
    assert r"\multicolumn{3}{c}{Flyover operators + tuning}" in tex and tex.count(r"\multicolumn") == 3
    assert "NSGA-II (flyover, tuned)" in table_one_markdown(table)


def test_table_two_has_a_row_per_operator_set_tested_within_the_set():
    rng = np.random.default_rng(2)
    hv = {
        "TestCase1_1": {
            ("nsga2", "tuned"): list(rng.uniform(0, 1, 10)),
            ("nsga2", "default"): list(rng.uniform(0, 1, 10)),
            ("nsga2", "flyover_tuned"): list(rng.uniform(98, 99, 10)),
            ("nsga2", "flyover_default"): list(rng.uniform(90, 91, 10)),
        }
    }
    igd = {"TestCase1_1": {column: [0.1] * 10 for column in hv["TestCase1_1"]}}
    paper, flyover = table_two(ROWS[:1], ("nsga2",), hv, igd, {"TestCase1_1": True}, operator_sets=("paper", "flyover"))
    assert (paper.operators, flyover.operators) == ("paper", "flyover")
    assert flyover.hv_percent["tuned"].median == pytest.approx(np.median(hv["TestCase1_1"][("nsga2", "flyover_tuned")]))
    assert flyover.hv_percent["default"].median == pytest.approx(
        np.median(hv["TestCase1_1"][("nsga2", "flyover_default")])
    )
    assert flyover.hv_test.verdict == "tuned" and paper.hv_test.verdict == "none"
    assert "| NSGA-II | flyover |" in table_two_markdown([paper, flyover])
    lines = list(csv.DictReader(io.StringIO(table_two_csv([paper, flyover]))))
    assert [line["variant"] for line in lines] == ["tuned", "default", "flyover_tuned", "flyover_default"]
