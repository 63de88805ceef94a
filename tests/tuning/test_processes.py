"""Tunings seen from other processes: ``tuning.workers: 1`` repeats across interpreters with other hash
seeds (PYTHONHASHSEED), and a run folder serves one tuning at a time."""

import json
import os
import subprocess
import sys
from pathlib import Path

from flyover.instances.generator import generate
from flyover.instances.matfile import save
from flyover.tuning.resume import JOURNAL, read_journal

FLYOVER = str(Path(sys.executable).with_name("flyover"))


def test_one_worker_tuning_repeats_under_other_hash_seeds(tmp_path):
    instance = str(save(generate(10, 1, seed=11, levels=6), tmp_path / "train.mat"))
    params = tmp_path / "params.yaml"
    params.write_text("tuning:\n  ranges: {pop_size: [20, 100], cr: [0.5, 1.0], mp: [0, 1], mu: [0, 0.5]}\n")
    runs = {}
    for hash_seed in ("1", "2"):
        out = tmp_path / f"tuned-{hash_seed}.json"
        argv = [
            FLYOVER,
            "tune",
            "--algorithm",
            "nsga2",
            "--instances",
            instance,
            "--trials",
            "6",
            "--evaluations",
            "100",
            "--seeds",
            "1",
            "--workers",
            "1",
            "--params",
            str(params),
            "--smac-seed",
            "0",
            "--out",
            str(out),
            "--quiet",
        ]
        runs[hash_seed] = (
            out,
            subprocess.Popen(argv, env=dict(os.environ, PYTHONHASHSEED=hash_seed), stderr=subprocess.PIPE, text=True),
        )
    sequences = []
    for out, process in runs.values():
        _, err = process.communicate(timeout=300)
        assert process.returncode == 0, err
        journal = read_journal(out.with_suffix(".run") / "smac" / "0" / JOURNAL)
        sequences.append([(entry["config"], entry["seed"], entry["cost"]) for entry in journal])
        sequences[-1].append(json.loads(out.read_text())["incumbent"])
    assert len(sequences[0]) == 7 and sequences[0] == sequences[1]


def test_a_run_folder_in_use_is_refused_and_left_alone(tmp_path, capsys):
    """Two tunings on one run folder: the second stops at once, naming the first one's PID, and
    removes nothing of the folder the first one is filling."""
    from flyover.cli import main
    from flyover.core.io import locked_folder

    instance = str(save(generate(10, 1, seed=11, levels=6), tmp_path / "train.mat"))
    run_dir = tmp_path / "tuned.run"
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys, time\nfrom flyover.core.io import locked_folder\n"
            f"with locked_folder({str(run_dir)!r}):\n print('held', flush=True)\n time.sleep(60)",
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout.readline() == "held\n"
        (run_dir / "first.txt").write_text("the first tuning's")
        code = main(
            [
                "tune",
                "--algorithm",
                "nsga2",
                "--instances",
                instance,
                "--trials",
                "2",
                "--evaluations",
                "300",
                "--seeds",
                "1",
                "--workers",
                "1",
                "--out",
                str(tmp_path / "tuned.json"),
                "--quiet",
            ]
        )
        err = capsys.readouterr().err
        assert code == 2 and err.splitlines() == [
            f"flyover tune: error: {run_dir}: in use by PID {holder.pid} (another run works in this folder)"
        ]
        assert (run_dir / "first.txt").exists() and not (tmp_path / "tuned.json").exists()
    finally:
        holder.kill()
        holder.wait()
    with locked_folder(run_dir):  # a killed holder leaves no stale lock
        pass


def test_ctrl_c_during_a_two_worker_tuning_is_one_line(tmp_path):
    """Ctrl-C (SIGINT to the whole process group, as a terminal sends it) once trials run on two
    Dask workers: exit 130 and "interrupted", no worker's traceback, no lost interrupt."""
    import signal

    instance = str(save(generate(10, 1, seed=11, levels=6), tmp_path / "train.mat"))
    argv = [
        FLYOVER,
        "tune",
        "--algorithm",
        "nsga2",
        "--instances",
        instance,
        "--trials",
        "200",
        "--evaluations",
        "300",
        "--seeds",
        "2",
        "--workers",
        "2",
        "--out",
        str(tmp_path / "t.json"),
    ]
    process = subprocess.Popen(argv, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        first = process.stderr.readline()  # the first trial's progress line: the cluster is up
        assert first.startswith("flyover tune: 1/200 trials"), first
        os.killpg(process.pid, signal.SIGINT)
        _, rest = process.communicate(timeout=120)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
    lines = [line for line in rest.splitlines() if not line.startswith("flyover tune: ") or "interrupted" in line]
    assert process.returncode == 130 and lines == ["flyover tune: interrupted"], rest
