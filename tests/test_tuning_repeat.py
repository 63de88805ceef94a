"""``tuning.workers: 1`` repeats across processes: the same tuning in two interpreters with other
hash seeds (PYTHONHASHSEED) runs the same trials in the same order. One process could not show it."""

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
        argv = [FLYOVER, "tune", "--algorithm", "nsga2", "--instances", instance, "--trials", "6",
                "--evaluations", "100", "--seeds", "1", "--workers", "1", "--params", str(params),
                "--out", str(out), "--quiet"]
        runs[hash_seed] = (out, subprocess.Popen(argv, env=dict(os.environ, PYTHONHASHSEED=hash_seed),
                                                 stderr=subprocess.PIPE, text=True))
    sequences = []
    for out, process in runs.values():
        _, err = process.communicate(timeout=300)
        assert process.returncode == 0, err
        journal = read_journal(out.with_suffix(".run") / "smac" / "0" / JOURNAL)
        sequences.append([(entry["config"], entry["seed"], entry["cost"]) for entry in journal])
        sequences[-1].append(json.loads(out.read_text())["incumbent"])
    assert len(sequences[0]) == 7 and sequences[0] == sequences[1]
