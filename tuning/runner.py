"""The one target-algorithm run: a configuration on an instance with a seed, under a fixed number of
evaluations, scored by the indicators of its final front. The tuner, the study and the command line
all call ``scored_run`` (``target`` is SMAC3's ``train(config, instance, seed) -> cost`` shape).

Indicators (SPEC §7's exact box, via ``solvers.indicators``, i.e. moocore/pymoo):
- ``hv``: hypervolume of the final front in the exact box (reference point 1.1);
- ``hv_ratio``: ``hv`` over the reference HV: the exact front's HV where the exact front is known,
  else the HV of the ideal point (1.1**3, a fixed upper bound);
- ``igd_plus``: IGD+ to a FIXED reference, made before any run: the exact front, else the
  reference-points file given (the tuner's: supported points plus any given fronts), in the same
  normalised space; None when neither is given (the evaluation stage: the report recomputes it).
  A run's costs therefore never depend on which other runs finished before it;
- ``count``: number of distinct non-dominated points of the final front;
- ``tuning_hv``, ``tuning_hv_ratio`` (when a tuning box is given, ``tuning.box``): HV in the
  tuning's box, fixed before the first trial, in Table I's two-objective space, and its ratio to
  the reference front's HV there. The tuner's HV objective is ``1 - tuning_hv_ratio``; without a
  tuning box (the evaluation stage) the two are absent and ``1-hv`` falls back to the exact box.

A seen-fronts folder, when given, receives the run's front in the instance's growing union: a
report of the best points found, never part of a cost.
"""

from __future__ import annotations

import functools
import os
import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from flyover.core.errors import InputError
from flyover.solvers.exact.front import read_front
from flyover.tuning.reference import SeenFronts, nondominated_points, read_points

if TYPE_CHECKING:  # for the annotations only: a run imports them when it starts
    from flyover.instances.model import Instance
    from flyover.solvers.indicators import Box

# Costs handed to SMAC3 (all minimised) and what a failed run costs: the worst value of each. IGD+
# is unbounded (weak fronts lie far outside the box), so its cost is the monotone igd/(1+igd) in
# [0, 1): a failed run can then cost exactly the worst value, 1, without a guessed cap.
COSTS = {"hv": "1-hv", "igd+": "igd+", "count": "-count"}
CRASH_COST = {"1-hv": 1.0, "igd+": 1.0, "-count": 0.0}


@dataclass(frozen=True)
class InstanceSetup:
    """What every run on one instance shares: the instance, its exact box and its reference."""

    instance: Instance
    exact_box: Box  # SPEC §7: ideal to the exact front's nadir, else to the payoff nadir
    exact_front: np.ndarray | None
    hv_reference: float
    payoff: Box | None = None  # the ideal and payoff nadir (the operators' box)


# ---- the runner ---------------------------------------------------------------------------------


def target(config: dict, instance: str, seed: int, **options) -> dict:
    """Run the RunConfig-shaped ``config`` on the instance file ``instance`` with ``seed``; return
    its indicators (see the module's docstring). ``options`` are :func:`scored_run`'s keywords
    (``evaluations`` required). The tuner's target: IGD+ is a cost, so a fixed reference
    (``exact_front`` or ``reference``) is required."""
    if options.get("exact_front") is None and options.get("reference") is None:
        raise InputError("no exact front is given, so IGD+ needs a fixed reference-points file", where=str(instance))
    return scored_run(config, instance, seed, **options)[0]


def scored_run(
    config: Mapping[str, Any],
    instance: str,
    seed: int,
    *,
    evaluations: int,
    exact_front: str | None = None,
    reference: str | None = None,
    seen_fronts: str | None = None,
    known_payoff=None,
    tuning_box=None,
):
    """The indicators together with the solver's RunResult. ``reference`` is a file of fixed
    reference points (``tuning.reference.write_points``), used for IGD+ when no exact front is.
    ``known_payoff``: the instance's (ideal, payoff nadir) when already computed (see ``instance_setup``).
    ``tuning_box``: a ``tuning.box.TuningBox`` (or its ``as_tuple``) scoring ``tuning_hv``."""
    from flyover.solvers.emo.run import RunConfig, solve
    from flyover.solvers.indicators import hypervolume, igd_plus

    try:
        run_config = RunConfig(**config)
    except TypeError as error:
        raise InputError(f"not a run configuration: {error}") from None
    run_config.validate()
    setup = instance_setup(str(instance), exact_front, known_payoff)
    reference_F, kind = setup.exact_front, "exact"
    if reference_F is None and reference is not None:
        reference_F, kind = _reference_points(reference, setup.instance.name), "fixed"
    elif reference_F is None:
        kind = "none"
    started = time.perf_counter()
    result = solve(
        setup.instance,
        run_config,
        evaluations,
        int(seed),
        exact_box=setup.exact_box,
        reference_front=setup.exact_front,
        payoff=setup.payoff,
    )
    F = nondominated_points(result.F)
    if seen_fronts is not None:
        SeenFronts(seen_fronts).merge(setup.instance.name, F)  # a report, never a cost
    hv = float(hypervolume(F, setup.exact_box)) if len(F) else 0.0
    igd = None
    if reference_F is not None:
        igd = float(igd_plus(F, reference_F, setup.exact_box)) if len(F) else float("inf")
    indicators: dict = {
        "hv": hv,
        "hv_ratio": hv / setup.hv_reference,
        "igd_plus": igd,
        "count": int(len(F)),
        "reference": kind,
        "seconds": time.perf_counter() - started,
    }
    if tuning_box is not None:
        from flyover.tuning.tuning_box import TuningBox

        if not isinstance(tuning_box, TuningBox):
            tuning_box = TuningBox.from_tuple(tuning_box)
        indicators["tuning_hv"] = tuning_box.hv(F)
        indicators["tuning_hv_ratio"] = (
            indicators["tuning_hv"] / tuning_box.reference_hv if tuning_box.reference_hv > 0 else 0.0
        )
    return indicators, result


def _reference_points(path: str, name: str) -> np.ndarray:
    points_name, points = read_points(path)
    if points_name != name:
        raise InputError(f"holds the reference points of {points_name}, not of {name}", where=path)
    return points


def costs(indicators: dict, objectives: tuple[str, ...]) -> dict[str, float]:
    """SMAC3's costs for the chosen indicators (``hv``, ``igd+``, ``count``); ``1-hv`` is scored in
    the tuning box where the run has one, else in the exact box."""
    value = {
        "1-hv": lambda: 1.0 - hv_ratio(indicators),
        "igd+": lambda: _bounded(indicators["igd_plus"]),
        "-count": lambda: -float(indicators["count"]),
    }
    return {COSTS[name]: value[COSTS[name]]() for name in objectives}


def hv_ratio(indicators: dict) -> float:
    """The HV ratio the tuning optimises: the tuning box's where scored, else the exact box's."""
    ratio = indicators.get("tuning_hv_ratio")
    return indicators["hv_ratio"] if ratio is None else ratio


def _bounded(igd: float | None) -> float:
    if igd is None:
        raise InputError("IGD+ is a cost but the run had no fixed reference")
    return 1.0 if not np.isfinite(igd) else igd / (1.0 + igd)


# ---- per-process cache of instance setups -------------------------------------------------------


def _file_identity(path: str | None) -> tuple:
    """(path, size, mtime in ns): the setup cache's key, so that a file rewritten in place (a new
    instance or front under the same name) is read again."""
    if path is None:
        return (None, None)
    try:
        stat = os.stat(path)
    except OSError:
        return (path, None)  # loading reports the missing file
    return (path, (stat.st_size, stat.st_mtime_ns))


def instance_setup(path: str, exact_front: str | None = None, known_payoff=None) -> InstanceSetup:
    """The setup of an instance file (and its exact front file), cached per process while neither
    file changes (size and modification time). ``known_payoff`` is the instance's (ideal, payoff
    nadir) of ``solvers.exact.dijkstra.reference_box`` when already computed (the study's
    reference stage stores it): on a 250x250 grid it costs far more than a run."""
    known = None if known_payoff is None else tuple(tuple(map(float, v)) for v in known_payoff)
    return _cached_setup(*_file_identity(path), *_file_identity(exact_front), known)


@functools.lru_cache(maxsize=16)
def _cached_setup(path: str, _path_stamp, exact_front: str | None, _front_stamp, known_payoff=None) -> InstanceSetup:
    from flyover.instances.matfile import load
    from flyover.solvers.indicators import Box, box_for, hypervolume, payoff_box

    try:
        instance = load(path)
    except InputError as error:
        raise error.at(path) from None
    payoff = payoff_box(instance) if known_payoff is None else Box(*known_payoff)
    points = None
    if exact_front is not None:
        front = read_front(exact_front, instance.name)
        if not front.exact:
            raise InputError("is not an exact (length, energy, risk) front", where=exact_front)
        points = front.points
    exact_box = box_for(instance, points, payoff=payoff)
    hv_reference = float(hypervolume(points, exact_box)) if points is not None else 1.1**3
    return InstanceSetup(instance, exact_box, points, hv_reference, payoff)


# ---- the SMAC3 target ---------------------------------------------------------------------------

KEY_SEPARATOR = "::"


@dataclass(frozen=True)
class TrialSettings:
    """Everything a SMAC3 trial needs besides (config, instance, seed); a frozen dataclass of strings
    and tuples, so that its repr (part of SMAC3's run metadata) is the same on every resume."""

    algorithm: str
    mode: str
    evaluations: int
    objectives: tuple[str, ...]
    exact_fronts: tuple[tuple[str, str], ...] = ()
    seen_fronts: str | None = None
    references: tuple[tuple[str, str], ...] = ()  # instance file -> fixed reference-points file
    boxes: tuple = ()  # instance file -> its (ideal, payoff nadir), when known beforehand
    tuning_boxes: tuple = ()  # instance file -> its tuning box (TuningBox.as_tuple), fixed before the first trial


def instance_key(path: str, seed: int) -> str:
    """SMAC3 'instance' naming one training instance and one tuning seed: the tuner races
    configurations over these pairs, so the seeds are ours, not SMAC3's."""
    return f"{path}{KEY_SEPARATOR}{seed}"


def split_key(key: str) -> tuple[str, int]:
    path, seed = key.rsplit(KEY_SEPARATOR, 1)
    return path, int(seed)


def smac_trial(config, instance: str, seed: int, settings: TrialSettings):
    """SMAC3's target: ``(costs, additional_info)``. SMAC3's own ``seed`` is ignored (the scenario is
    deterministic per key); an exception is left to SMAC3, which records the trial as crashed."""
    from flyover.tuning.space import to_run_values

    path, run_seed = split_key(instance)
    indicators = target(
        to_run_values(config, settings.algorithm, settings.mode),
        path,
        run_seed,
        evaluations=settings.evaluations,
        exact_front=dict(settings.exact_fronts).get(path),
        reference=dict(settings.references).get(path),
        seen_fronts=settings.seen_fronts,
        known_payoff=dict(settings.boxes).get(path),
        tuning_box=dict(settings.tuning_boxes).get(path),
    )
    return costs(indicators, settings.objectives), {"indicators": indicators, "pid": os.getpid()}


def smac_target(settings: TrialSettings):
    """``smac_trial`` bound to ``settings`` as SMAC3's ``train(config, instance, seed)``. A closure,
    not a ``functools.partial``: SMAC3 stores the repr of a partial's function (with its memory
    address) in the run's metadata, which would make every rerun look like a different run."""

    def train(config, instance: str, seed: int):
        return smac_trial(config, instance, seed, settings)

    return train
