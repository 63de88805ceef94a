"""The tuning box: per training instance, the box the tuning's HV objective is scored in, fixed
before the first trial and independently of the trials.

Why not the exact box: a tuning run's final front at the study's budgets lies far outside SPEC §7's
exact box (ideal to the exact front's nadir), so its exact-box HV is 0 for nearly every run of the
paper's operators and the HV objective tells no configurations apart. Table I's study box (ideal to
the worst of every run compared and the reference front) sees every run, but it depends on the
runs, so a trial's cost would depend on which other trials finished first.

The tuning box takes the study box's construction with a fixed set of runs in place of the runs
compared: the ideal (the exact single-objective optima, the ideal of the reference front) to the
worst value of each objective over the final fronts of a small pilot set of default-configuration
runs (on the pilot seeds of ``tuning.seeds``, disjoint from the tuning and evaluation seeds) and
the reference front (the exact front, else the tuning's fixed reference points). HV is scored
as Table I scores it: in the two-objective space (0.5 length~ + 0.5 energy~, risk~), reference
point 1.1, by moocore; the ratio is over the reference front's HV in the same box.

The boxes are written to ``RUN_DIR/tuning-box.json`` before the first trial and read back from
there on every resume, so a resumed tuning scores in the same box.
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

import numpy as np

from flyover.core.errors import InputError
from flyover.core.io import write_json
from flyover.tuning.tuning_box import TuningBox, make_box

BOX_FILE = "tuning-box.json"
PILOT_RUNS = 3  # default-configuration runs per instance that fix its box
PILOT_FROM = 0.25  # a pilot run's fronts from this share of its budget on span the box
SPACE = "2-D (0.5 length~ + 0.5 energy~, risk~), reference point 1.1 (Table I's space)"


def pilot_front(config: dict, instance: str, seed: int, evaluations: int, known_payoff=None) -> dict:
    """One pilot run: ``final``, its distinct non-dominated final points, and ``span``, the points
    of its non-dominated sets at the checkpoints from ``PILOT_FROM`` of the budget on and at the
    end (lists of rows: they cross to and from Dask workers)."""
    from flyover.solvers.emo.run import RunConfig, solve
    from flyover.tuning.reference import nondominated_points
    from flyover.tuning.runner import instance_setup

    setup = instance_setup(str(instance), None, known_payoff)
    result = solve(setup.instance, RunConfig(**config).validate(), evaluations, int(seed), exact_box=setup.exact_box)
    final = nondominated_points(result.F)
    later = [c.points for c in result.checkpoints if c.evaluations >= PILOT_FROM * evaluations]
    span = np.vstack([np.asarray(F, dtype=float).reshape(-1, 3) for F in later] + [final])
    return {"final": final.tolist(), "span": span.tolist()}


def pilot_config(algorithm: str, mode: str, operators: str) -> dict:
    """The default configuration of the algorithm and operator set, as RunConfig fields."""
    from dataclasses import asdict

    from flyover.solvers.emo.run import default_config

    return asdict(default_config(algorithm, mode, operators))


def tuning_boxes(
    run_dir,
    instances: dict,
    *,
    config: dict,
    seeds: list[int],
    evaluations: int,
    known_boxes: dict,
    client=None,
    shared=None,
) -> dict[str, TuningBox]:
    """{instance file: its TuningBox}, read from ``RUN_DIR/tuning-box.json`` when it holds the
    same pilot settings, else from the file ``shared`` when that does, else made by the pilot runs
    (on ``client``'s Dask workers when given); written to the run folder (and to ``shared``).
    ``instances``: {instance file: (instance name, ideal, (n, 3) reference front)}."""
    path = Path(run_dir) / BOX_FILE
    pilot = {"config": config, "seeds": list(seeds), "evaluations": int(evaluations), "from": PILOT_FROM}
    stored = _matching(_read(path), pilot, instances, path)
    if stored is not None:
        return _boxes(stored)
    made = _matching(_read(Path(shared)), pilot, instances, Path(shared)) if shared is not None else None
    if made is None:
        entries = _pilot_entries(instances, pilot, known_boxes, client)
        made = {"space": SPACE, "pilot": pilot, "instances": entries, "digest": _digest(entries)}
        if shared is not None:
            write_json(shared, made, follow_links=False)
    write_json(path, made, follow_links=False)
    stored = _read(path)  # the trials use the numbers as stored (the same on every resume)
    assert stored is not None, path
    return _boxes(stored)


def _matching(stored: dict | None, pilot: dict, instances: dict, path: Path) -> dict | None:
    """``stored`` when it is a box file of these pilot settings and instances, and not damaged
    (:func:`_damage`: named in one line), else None."""
    if stored is None or stored.get("pilot") != json.loads(json.dumps(pilot)):
        return None
    entries = stored.get("instances")
    if not isinstance(entries, dict) or set(entries) != set(instances):
        return None
    needed = {"instance", "ideal", "nadir", "reference_hv"}
    if any(not isinstance(entries[f], dict) or not needed <= set(entries[f]) for f in instances):
        return None
    if any(entries[f]["instance"] != instances[f][0] for f in instances):
        return None
    problem = _damage(stored, instances)
    if problem is not None:
        print(f"tuning: {path}: {problem} (damaged: made again)", file=sys.stderr, flush=True)
        return None
    return stored


def _digest(entries: dict) -> str:
    return hashlib.sha256(json.dumps(entries, sort_keys=True).encode()).hexdigest()


def _damage(stored: dict, instances: dict) -> str | None:
    """What is wrong with a box file's numbers, or None: its digest (written with it), then each
    box against what it must be: the instance's ideal, a finite nadir no better than it, and the
    reference front's HV in the box."""
    if "digest" in stored and stored["digest"] != _digest(stored["instances"]):
        return "its boxes do not match its digest"
    for file, (name, ideal, reference_F) in instances.items():
        entry = stored["instances"][file]
        try:
            box = TuningBox.from_tuple(_fields(entry))
        except (TypeError, ValueError):
            return f"the box of {name} is not numbers"
        if not np.allclose(box.ideal, np.asarray(ideal, dtype=float), rtol=1e-12, atol=0):
            return f"the box of {name} does not start at its ideal"
        if not (np.all(np.isfinite(box.nadir)) and np.all(np.asarray(box.nadir) >= np.asarray(box.ideal))):
            return f"the box of {name} has nadir {list(box.nadir)}, not a finite point no better than its ideal"
        reference_hv = box.hv(reference_F)
        if not np.isclose(box.reference_hv, reference_hv, rtol=1e-9, atol=0):
            return f"the box of {name} says reference HV {box.reference_hv}, its reference front gives {reference_hv}"
    return None


def _boxes(stored: dict) -> dict[str, TuningBox]:
    return {file: TuningBox.from_tuple(_fields(entry)) for file, entry in stored["instances"].items()}


def results_of(client, function, args: list) -> list:
    """``[function(*a) for a in args]`` computed on the Dask cluster of ``client``, in order. One
    result at a time: Ctrl-C during ``client.gather`` left its waiting tasks failed with nobody
    to see it, and asyncio printed a traceback of each as they were collected."""
    futures = [client.submit(function, *a, pure=False) for a in args]
    return [future.result() for future in futures]


def _pilot_entries(instances: dict, pilot: dict, known_boxes: dict, client) -> dict:
    """The pilot runs of every instance, and each instance's box entry made from them."""
    config, seeds, evaluations = pilot["config"], pilot["seeds"], pilot["evaluations"]
    jobs = [(file, seed) for file in instances for seed in seeds]
    args = [(config, file, seed, evaluations, known_boxes.get(file)) for file, seed in jobs]
    if client is not None:
        fronts = results_of(client, pilot_front, args)
    else:
        fronts = [pilot_front(*a) for a in args]
    entries = {}
    for file, (name, ideal, reference_F) in instances.items():
        runs = [run for (f, _), run in zip(jobs, fronts) if f == file]
        own = [np.array(run["span"], dtype=float).reshape(-1, 3) for run in runs]
        final = [np.array(run["final"], dtype=float).reshape(-1, 3) for run in runs]
        if not any(len(F) for F in own):
            raise InputError("no pilot run of the default configuration gave a front", where=file)
        box = make_box(ideal, own, reference_F)
        entries[file] = {
            "instance": name,
            "ideal": list(box.ideal),
            "nadir": list(box.nadir),
            "reference_hv": box.reference_hv,
            "pilot_points": int(sum(len(F) for F in own)),
            "pilot_final_hv": [box.hv(F) for F in final],
        }
    return entries


def _fields(entry: dict) -> tuple:
    return (entry["ideal"], entry["nadir"], entry["reference_hv"])


def _read(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def read_boxes(run_dir) -> dict | None:
    """The stored tuning-box file of a run folder (None when there is none)."""
    return _read(Path(run_dir) / BOX_FILE)
