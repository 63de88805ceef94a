"""End to end: `dvc repro` of the tiny profile in a fresh copy of the repository, every output
checked, then a rerun that does nothing, a resume that redoes only the missing run, and a Ctrl-C.

The copy holds the working tree's files that git tracks or would track (not the ignored ones:
data/, .venv, generated reports), in its own git repository; data/ starts empty. One test function,
so that pytest-xdist runs the pipeline once.
"""

from __future__ import annotations

import csv
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FIGURES = ("convergence", "convergence_cpu", "correlation", "path")


def _copy_repository(target: Path) -> Path:
    files = subprocess.run(
        ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
        cwd=ROOT,
        check=True,
        capture_output=True,
        text=True,
    ).stdout.split("\0")
    for name in filter(None, files):
        if name == "dvc.lock":  # a local run's lock: the copy starts from nothing
            continue
        source = ROOT / name
        if source.is_file():
            (target / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, target / name)
    git = ["git", "-c", "user.email=test@flyover", "-c", "user.name=test"]
    subprocess.run(git + ["init", "-q"], cwd=target, check=True)
    subprocess.run(git + ["add", "-A"], cwd=target, check=True)
    subprocess.run(git + ["commit", "-q", "-m", "copy"], cwd=target, check=True)
    return target


def _env() -> dict:
    return dict(os.environ, PATH=os.pathsep.join([str(Path(sys.executable).parent), os.environ["PATH"]]), PYTHONPATH="")


def _run(args, cwd, timeout=600) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", *args], cwd=cwd, env=_env(), capture_output=True, text=True, timeout=timeout
    )


def _select(repo: Path, profile: str, public_dir: str | None = None):
    text = (repo / "params.yaml").read_text().replace("profile: quick", f"profile: {profile}", 1)
    if public_dir is not None:
        text = text.replace("public_dir: ../shared/instances/public", f"public_dir: {public_dir}", 1)
    (repo / "params.yaml").write_text(text)


@pytest.fixture
def repo(tmp_path):
    if shutil.which("git") is None:
        pytest.skip("git is not installed")
    return _copy_repository(tmp_path / "flyover")


def test_bad_params_stop_the_study_before_any_work(repo):
    text = (repo / "params.yaml").read_text()
    (repo / "params.yaml").write_text(
        text.replace("trials: 2\n", "trials: -2\n", 1).replace("profile: quick", "profile: tiny", 1)
    )
    result = _run(["flyover", "study"], repo, timeout=120)
    assert result.returncode == 2
    assert result.stderr.strip().count("\n") == 0 and "tuning.trials" in result.stderr
    assert not (repo / "data").exists()
    stage = _run(["flyover.pipeline.stages.tune", "nsga2"], repo, timeout=120)
    assert stage.returncode == 2 and "tuning.trials" in stage.stderr


@pytest.mark.slow
def test_dvc_repro_of_the_tiny_profile_writes_every_output(repo):
    _select(repo, "tiny", public_dir=str(ROOT.parent / "shared" / "instances" / "public"))
    first = _run(["dvc", "repro"], repo)
    assert first.returncode == 0, first.stdout[-3000:] + first.stderr[-3000:]
    instances = json.loads((repo / "data/instances/index.json").read_text())["instances"]
    names = [i["name"] for i in instances]

    # honest protocol: no evaluation run used a seed that any tuning used
    tuned_files = sorted((repo / "data/tuning").glob("*/*.json"))
    tuning_seeds = {seed for f in tuned_files if f.name != "index.json" for seed in json.loads(f.read_text())["seeds"]}
    evaluation_seeds = {
        r["seed"] for f in (repo / "data/evaluation").glob("*.json") for r in json.loads(f.read_text())["runs"]
    }
    run_seeds = {json.loads(f.read_text())["seed"] for f in (repo / "data/runs").glob("*/*/*.json")}
    assert tuning_seeds and evaluation_seeds and not tuning_seeds & evaluation_seeds
    assert run_seeds == evaluation_seeds

    # both operator sets tuned: the paper's under the old names, the flyover set's components too
    for algorithm in ("spea2", "nsga2", "nsga3"):
        index = json.loads((repo / f"data/tuning/{algorithm}/index.json").read_text())
        assert sorted(index["operators"]) == ["flyover", "paper"]
        for group in index["operators"]["flyover"]:
            flyover = json.loads((repo / f"data/tuning/{algorithm}/{group}.flyover.json").read_text())
            assert flyover["incumbent"]["operators"] == "flyover" and "init" in flyover["incumbent"]
            assert (
                "operators" not in json.loads((repo / f"data/tuning/{algorithm}/{group}.json").read_text())["incumbent"]
            )
    variants = ("tuned", "default", "flyover_tuned", "flyover_default")
    for file in (repo / "data/runs").glob("*/*/*.json"):
        run = json.loads(file.read_text())
        assert run["variant"] in variants and file.name.startswith(f"{run['variant']}-s")
        assert run["config"].get("operators", "paper") == ("flyover" if "flyover" in run["variant"] else "paper")

    # Table I: one row per instance, each row's best is 100 %; the paper's six columns, then the
    # tuned flyover columns
    rows = list(csv.DictReader((repo / "results/out/table1.csv").open()))
    assert sorted({r["instance"] for r in rows}) == sorted(names)
    assert [r["variant"] for r in rows if r["instance"] == names[0]] == ["tuned"] * 3 + ["default"] * 3 + [
        "flyover_tuned"
    ] * 3
    for name in names:
        best = max(float(r["hv_percent_of_best"]) for r in rows if r["instance"] == name)
        assert best == pytest.approx(100.0)
    markdown = (repo / "results/out/table1.md").read_text().strip().splitlines()
    assert len(markdown) == 2 + len(names)
    assert r"\begin{tabular}" in (repo / "results/out/table1.tex").read_text()
    assert "ours" in (repo / "results/out/table1_paper.md").read_text()  # beside the paper's (no shared row here)

    # Table II: against an exact reference no variant exceeds 100 %
    rows = list(csv.DictReader((repo / "results/out/table2.csv").open()))
    assert rows and all(r["exact_reference"] == "1" for r in rows)
    assert {r["variant"] for r in rows} == set(variants) and len(rows) == 3 * 4 * len(names)
    for r in rows:
        assert 0 <= float(r["hv_percent_median"]) <= 100 + 1e-9
        assert float(r["hv_percent_q75"]) <= 100 + 1e-9 and float(r["igd_plus_median"]) >= 0

    # figures, metrics, plots, README
    figures = repo / "results/out/figures"
    for stem in [*FIGURES, *(f"fronts_{n}" for n in names)]:
        for fmt in ("png", "pdf"):
            assert (figures / f"{stem}.{fmt}").stat().st_size > 0, f"{stem}.{fmt}"
    metrics = json.loads((repo / "results/metrics.json").read_text())
    assert metrics["instances"] == len(names) and metrics["runs_failed"] == 0
    assert metrics["runs_ok"] == 3 * 4 * 2 * len(names)
    assert {"hv_percent_tuned", "flyover_hv_percent_tuned", "flyover_hv_percent_default"} <= set(
        metrics["table2"][instances[0]["label"]]["nsga2"]
    )
    plots = list(csv.DictReader((repo / "results/plots/convergence.csv").open()))
    assert list(plots[0])[:7] == [
        "evaluations",
        "spea2_tuned",
        "spea2_default",
        "spea2_random",
        "spea2_flyover_tuned",
        "spea2_flyover_default",
        "spea2_flyover_random",
    ]
    assert float(plots[-1]["nsga2_flyover_tuned_cpu"]) > 0
    readme = (repo / "results/README.md").read_text()
    assert "Table I" in readme and "Table II" in readme and "profile: tiny" in readme
    shown = _run(["dvc", "metrics", "show", "--json"], repo, timeout=120)
    assert shown.returncode == 0 and "runs_ok" in shown.stdout

    # nothing changed: nothing runs
    again = _run(["dvc", "repro"], repo)
    assert again.returncode == 0 and "Running stage" not in again.stdout, again.stdout
    status = _run(["dvc", "status"], repo, timeout=120)
    assert "up to date" in status.stdout

    # the up-to-date report published as a folder to commit: headed by commit and wall time, every
    # link of its README to a file inside it
    published = _run(["flyover.cli", "publish", "docs/results/tiny"], repo, timeout=120)
    assert published.returncode == 0, published.stderr
    page = (repo / "docs/results/tiny/README.md").read_text()
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=repo, capture_output=True, text=True).stdout.strip()
    assert f"commit `{head}` (no uncommitted change in the code)" in page and "measured" in page
    links = re.findall(r"\]\((out/[^)]+)\)", page)
    assert links and all((repo / "docs/results/tiny" / link).is_file() for link in links)
    assert (repo / "docs/results/tiny/out/table1.csv").read_text() == (repo / "results/out/table1.csv").read_text()

    # a lost run (as after an interruption) is redone alone; the finished ones are reused
    lost = sorted((repo / "data/runs/nsga2").glob("*/tuned-s*.json"))[0]
    lost.unlink()
    resumed = _run(["dvc", "repro"], repo)
    assert resumed.returncode == 0, resumed.stdout[-3000:] + resumed.stderr[-3000:]
    assert "evaluate@nsga2: 8 runs, 7 cached, 1 to run" in resumed.stdout
    assert "Running stage 'tune@nsga2'" not in resumed.stdout and lost.exists()

    # Ctrl-C, as a terminal sends it (SIGINT to the whole process group) in the middle of the
    # evaluation runs: the study stops at once, one line per process and no traceback, and DVC
    # is left unlocked
    params = repo / "params.yaml"
    params.write_text(params.read_text().replace("evaluations: 400\n", "evaluations: 200000\n", 1))
    study = subprocess.Popen(
        [sys.executable, "-m", "flyover.cli", "study"],
        cwd=repo,
        env=_env(),
        text=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )
    printed = []
    for line in study.stdout:
        printed.append(line)
        if "to run on" in line:
            break
    time.sleep(2)
    os.killpg(study.pid, signal.SIGINT)
    # a lost Ctrl-C would leave 200,000-evaluation runs going: stop them after a minute and fail
    watchdog = threading.Timer(60, os.killpg, (study.pid, signal.SIGKILL))
    watchdog.start()
    printed.append(study.stdout.read())
    watchdog.cancel()
    assert study.wait(timeout=60) == 130, "".join(printed)
    printed = "".join(printed)
    assert "evaluate: interrupted" in printed and "Traceback" not in printed, printed
    assert _run(["dvc", "status"], repo, timeout=120).returncode == 0
