"""Figures are written atomically: complete PNG and PDF files, or none."""

import matplotlib.pyplot as plt
import pytest

from flyover.reports.figures import save


def test_save_writes_both_formats_and_no_temporary(tmp_path):
    fig, ax = plt.subplots()
    ax.plot([0, 1], [1, 0])
    files = save(fig, tmp_path, "line")
    assert [f.name for f in files] == ["line.png", "line.pdf"]
    assert files[0].read_bytes()[:4] == b"\x89PNG" and files[1].read_bytes()[:4] == b"%PDF"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["line.pdf", "line.png"]


def test_a_failing_savefig_leaves_no_file(tmp_path, monkeypatch):
    fig, _ = plt.subplots()

    def broken(*args, **kwargs):
        raise RuntimeError("renderer failed")

    monkeypatch.setattr(fig, "savefig", broken)
    with pytest.raises(RuntimeError):
        save(fig, tmp_path, "broken")
    assert list(tmp_path.iterdir()) == []


def test_the_figures_draw_every_operator_sets_variants_side_by_side():
    import numpy as np
    import pandas as pd

    from flyover.reports.figures import PALETTE, convergence_figure, fronts_figure

    variants = ("tuned", "default", "flyover_tuned", "flyover_default")
    points = {("nsga2", v): np.array([[0.1 * i, 1 - 0.1 * i] for i in range(1, 4)]) + k for k, v in enumerate(variants)}
    fig = fronts_figure(["nsga2"], points, np.array([[0.0, 1.0], [1.0, 0.0]]), "fronts")
    drawn = {c.get_label() for c in fig.axes[0].collections}
    assert {"tuned", "default", "flyover, tuned", "flyover, default"} <= drawn
    plt.close(fig)
    rows = [
        {
            "test_case": "T1",
            "algorithm": "nsga2",
            "variant": v,
            "seed": s,
            "evaluations": e,
            "cpu_seconds": e * (1 + k) * 1e-3 + s * 1e-4,
            "hv": e / 100,
        }
        for k, v in enumerate(variants)
        for s in range(3)
        for e in (0, 50, 100)
    ]
    fig = convergence_figure(pd.DataFrame(rows), ["nsga2"], x="cpu_seconds")
    (ax,) = fig.axes
    assert ax.get_xlabel() == "CPU seconds of the run"
    colours = {
        tuple(np.round(line.get_color(), 3)) if not isinstance(line.get_color(), str) else line.get_color()
        for line in ax.lines
    }
    assert len(colours) >= len(variants) and set(PALETTE) >= set(variants)
    # the median CPU time of each grid point: a variant twice as slow ends twice as far right
    ends = sorted(max(line.get_xdata()) for line in ax.lines if len(line.get_xdata()))
    assert ends[-1] == pytest.approx(0.4 + 1e-4, rel=1e-6)
    plt.close(fig)
