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
