"""`flyover publish DIR`: the up-to-date report copied whole into a folder to commit, headed by the
commit, the command and the measured wall time; refused (one line, nothing written) without a
report, with an out-of-date one, or without the record of a finished study."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest

from flyover.core.errors import InputError
from flyover.pipeline import layout, progress, publish
from flyover.pipeline.params import load

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def project(tmp_path, monkeypatch):
    if shutil.which("git") is None:
        pytest.skip("git is not installed")
    root = tmp_path / "flyover"
    root.mkdir()
    for name in ("params.yaml", "dvc.yaml"):
        shutil.copy2(ROOT / name, root / name)
    (root / "params.yaml").write_text((root / "params.yaml").read_text().replace("profile: quick", "profile: tiny"))
    git = ["git", "-c", "user.email=test@flyover", "-c", "user.name=test"]
    subprocess.run(git + ["init", "-q"], cwd=root, check=True)
    subprocess.run(git + ["add", "-A"], cwd=root, check=True)
    subprocess.run(git + ["commit", "-q", "-m", "copy"], cwd=root, check=True)
    monkeypatch.chdir(root)
    monkeypatch.setattr(publish, "out_of_date_stages", lambda root: [])
    return root


def _report(root: Path) -> None:
    (root / layout.FIGURES).mkdir(parents=True)
    (root / layout.README).write_text("# report\n\n![fronts](out/figures/fronts_a.png)\n")
    (root / layout.REPORT_OUT / "table1.csv").write_text("instance,variant\n")
    (root / layout.REPORT_OUT / "table1.tex").write_text("\\begin{tabular}\n")
    (root / layout.FIGURES / "fronts_a.png").write_bytes(b"png")
    (root / layout.FIGURES / "fronts_a.pdf").write_bytes(b"pdf")


def _finished(root: Path, started=1000.0, finished=1000.0 + 5400, done=True) -> None:
    params = load(root / "params.yaml")
    state = {
        "study": progress.fingerprint(params),
        "started": started,
        "finished": done,
        "finished_at": finished,
        "stages": {"tune@nsga2": {"total": 1, "done": 1, "seconds": 3000.0}, "report": {"seconds": 600.0}},
        "load": {"samples": 4, "sum": 10.0, "max": 4.0, "at": finished},
    }
    (root / layout.DATA).mkdir(exist_ok=True)
    (root / layout.PROGRESS).write_text(json.dumps(state))


def test_the_published_folder_holds_the_report_tables_png_figures_and_a_header(project):
    _report(project)
    _finished(project)
    header = publish.published_header(project)
    target = publish.publish(project, project / "docs/results/tiny", header)
    page = (target / "README.md").read_text()
    commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=project, capture_output=True, text=True).stdout.strip()
    assert page.startswith("# Published study: profile `tiny`") and page.endswith(
        "# report\n\n![fronts](out/figures/fronts_a.png)\n"
    )
    assert f"(operator sets: paper, flyover) from commit `{commit}` (no uncommitted change in the code)" in page
    assert "**1 h 30 min** measured (5400 s); the plan (`flyover plan`) said 1 h 00 min (3600 s)" in page
    assert "mean 2.5, max 4.0 (4 samples)" in page
    assert sorted(p.relative_to(target).as_posix() for p in target.rglob("*") if p.is_file()) == [
        publish.MARKER,
        "README.md",
        "out/figures/fronts_a.png",
        "out/table1.csv",
        "out/table1.tex",
        "params.yaml",
    ]


def test_publishing_again_replaces_only_what_it_wrote_and_refuses_what_the_user_added(project):
    _report(project)
    _finished(project)
    target = project / "docs/results/tiny"
    publish.publish(project, target, publish.published_header(project))
    assert "out/table1.csv" in (target / publish.MARKER).read_text().splitlines()
    (project / "results/out/table1.csv").unlink()  # no longer in the report: removed with the rest
    (target / "README.md").write_text("edited by hand")  # its own file: replaced
    publish.publish(project, target, publish.published_header(project))
    assert not (target / "out" / "table1.csv").exists() and (target / "README.md").read_text() != "edited by hand"
    for added in ("thesis.tex", "out/notes.md"):
        (target / added).write_text("mine")
        code, err = _publish_into(target)
        assert code == 2 and len(err.splitlines()) == 1 and f"holds {added}, which `flyover publish` did not" in err
        assert (target / added).read_text() == "mine"
        (target / added).unlink()
    assert _publish_into(target)[0] == 0
    assert target.stat().st_mode & 0o777 == 0o777 & ~publish._umask()  # not private, as the files in it
    assert [p.name for p in target.parent.iterdir()] == ["tiny"]  # no temporary folder left behind


def test_a_changed_source_file_is_named_in_the_header(project):
    _report(project)
    _finished(project)
    (project / "dvc.yaml").write_text((project / "dvc.yaml").read_text() + "\n# edited\n")
    (project / "params.yaml").write_text((project / "params.yaml").read_text() + "\n# a run's own edit\n")
    assert "with uncommitted changes in dvc.yaml; published" in publish.published_header(project)


def test_without_a_report_publishing_is_refused(project):
    _finished(project)
    with pytest.raises(InputError, match="no report yet"):
        publish.published_header(project)


def test_an_out_of_date_report_is_refused(project, monkeypatch):
    _report(project)
    _finished(project)
    monkeypatch.setattr(publish, "out_of_date_stages", lambda root: ["evaluate@nsga2", "report"])
    with pytest.raises(InputError, match=r"out of date \(evaluate@nsga2, report\)"):
        publish.published_header(project)


def test_an_unfinished_or_other_study_is_refused(project):
    _report(project)
    _finished(project, finished=None, done=False)
    with pytest.raises(InputError, match="unfinished study"):
        publish.published_header(project)


def test_the_command_refuses_the_project_folder_itself(project, capsys):
    from flyover.cli import main

    assert main(["publish", "."]) == 2
    assert "is the project folder" in capsys.readouterr().err


def test_a_study_recorded_without_its_end_time_ends_when_its_file_was_last_written(project):
    import os

    _report(project)
    _finished(project, started=1000.0, finished=None)
    state = json.loads((project / layout.PROGRESS).read_text())
    del state["finished_at"]
    (project / layout.PROGRESS).write_text(json.dumps(state))
    os.utime(project / layout.PROGRESS, (1000.0 + 600, 1000.0 + 600))
    assert "**10 min** measured (600 s)" in publish.published_header(project)


# -- the folder written stays the folder named (issue 24, defect 12) ------------------------


def _publish_into(folder) -> tuple[int, str]:
    import contextlib
    import io

    from flyover.cli import main

    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        code = main(["publish", str(folder)])
    return code, err.getvalue()


def test_a_folder_holding_other_files_is_refused_and_kept(project):
    _report(project)
    _finished(project)
    thesis = project.parent / "thesis"
    thesis.mkdir()
    (thesis / "thesis.tex").write_text("\\documentclass{book}")
    code, err = _publish_into(thesis)
    assert code == 2 and len(err.splitlines()) == 1 and "did not write" in err
    assert [p.name for p in thesis.iterdir()] == ["thesis.tex"]
    assert [p.name for p in thesis.parent.iterdir() if p.name.startswith(".thesis")] == []


@pytest.mark.parametrize("inside", ["reports", "reports/new", ".git", ".git/x", "flyover/pipeline/new", "tests"])
def test_a_folder_inside_the_code_or_git_is_refused(project, inside):
    _report(project)
    _finished(project)
    (project / "flyover" / "pipeline").mkdir(parents=True)
    before = sorted(p.as_posix() for p in project.rglob("*"))
    code, err = _publish_into(project / inside)
    assert code == 2 and len(err.splitlines()) == 1 and "inside the project's" in err
    assert sorted(p.as_posix() for p in project.rglob("*")) == before


def test_a_symbolic_link_to_a_folder_is_refused_and_its_target_kept(project):
    _report(project)
    _finished(project)
    other = project.parent / "other"
    other.mkdir()
    (other / "keep.txt").write_text("mine")
    link = project / "docs" / "results" / "tiny"
    link.parent.mkdir(parents=True)
    link.symlink_to(other)
    code, err = _publish_into(link)
    assert code == 2 and "symbolic link" in err and len(err.splitlines()) == 1
    assert link.is_symlink() and [p.name for p in other.iterdir()] == ["keep.txt"]


def test_a_folder_published_before_the_marker_may_be_replaced(project):
    _report(project)
    _finished(project)
    target = project / "docs" / "results" / "old"
    (target / "out" / "figures").mkdir(parents=True)
    (target / "README.md").write_text("# Published study: profile `tiny`\n")
    (target / "out" / "table1.csv").write_text("x\n")
    (target / "out" / "figures" / "a.png").write_bytes(b"png")
    assert _publish_into(target)[0] == 0
    assert (target / publish.MARKER).is_file() and not (target / "out" / "figures" / "a.png").exists()
    (target / "out" / "figures" / "thesis.tex").write_text("mine")  # not what publish writes
    (target / publish.MARKER).unlink()
    assert _publish_into(target)[0] == 2 and (target / "out" / "figures" / "thesis.tex").exists()


def test_a_folder_name_of_250_bytes_is_published(project):
    _report(project)
    _finished(project)
    target = project / "docs" / ("r" * 250)
    assert _publish_into(target) == (0, "")
    assert (target / "README.md").exists() and [p.name for p in target.parent.iterdir()] == [target.name]
