"""One evolutionary run: budget in function evaluations, history and result (its configuration,
``RunConfig``, is :mod:`flyover.solvers.emo.config`'s).

``solve`` drives pymoo's algorithm generation by generation (``setup`` + ``next``) so that the
budget is exact: the last generation asks for only the evaluations that remain. After every
generation it records HV (and IGD+ when a reference front is given) of the population's
non-dominated set, measured on the paths' three objectives in the exact box, and at about 20
checkpoints it stores that set's objective vectors.
"""

from __future__ import annotations

import sys
import time
from dataclasses import asdict, dataclass, field, fields

import numpy as np
from pymoo.termination.max_eval import MaximumFunctionCallTermination
from tqdm import tqdm

from flyover.instances.model import Instance
from flyover.solvers.emo.algorithms import build_algorithm
from flyover.solvers.emo.checkpoint import Checkpoint
from flyover.solvers.emo.chromosome import chromosomes
from flyover.solvers.emo.config import RunConfig, default_config
from flyover.solvers.emo.counters import Counters
from flyover.solvers.emo.problem import ElementwisePathProblem, PathProblem
from flyover.solvers.emo.table import check_evaluations
from flyover.solvers.indicators import Box, hypervolume, igd_plus, nondominated, payoff_box, reference_points
from flyover.solvers.objectives import OBJECTIVES
from flyover.solvers.paths import FlightPath

__all__ = ["RunConfig", "RunResult", "default_config", "solve"]  # RunConfig: solvers.emo.config's

N_CHECKPOINTS = 20


# -- result ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class GenerationRecord:
    """One generation of the history: HV and IGD+ (None without a reference) in the exact box."""

    evaluations: int
    hv: float
    igd_plus: float | None


@dataclass
class RunCounters(Counters):
    """The operators' counters plus the generations (the initial population counts as one) and
    evaluations of the run."""

    generations: int = 0
    evaluations: int = 0


@dataclass
class RunResult:
    instance_name: str
    config: RunConfig
    seed: int
    evaluations: int  # function evaluations used
    box: Box
    paths: list[FlightPath]
    F: np.ndarray  # (n, 3) length, energy, risk of the final non-dominated set
    history: list[GenerationRecord] = field(default_factory=list)
    checkpoints: list[Checkpoint] = field(default_factory=list)
    counters: RunCounters = field(default_factory=RunCounters)
    seconds: float = 0.0
    cpu_seconds: float = 0.0  # process CPU time of the run (the searches inside operators included)
    history_cpu_seconds: list[float] = field(default_factory=list)  # CPU seconds after each generation

    def to_json(self, instance: Instance, timing: bool = True) -> dict:
        """The exact solvers' front file plus the run's record. ``timing=False`` writes
        ``"seconds": null`` so that the file depends on the seed only."""
        solutions = [
            dict(path.to_json(instance), **{name: float(v) for name, v in zip(OBJECTIVES, f)})
            for path, f in zip(self.paths, self.F)
        ]
        return {
            "instance": self.instance_name,
            "objectives": list(OBJECTIVES),
            "exact": False,
            "method": f"{self.config.algorithm} ({self.config.mode})",
            "seconds": round(self.seconds, 3) if timing else None,
            **({"cpu_seconds": round(self.cpu_seconds, 3)} if timing else {}),
            "solutions": solutions,
            "algorithm": self.config.algorithm,
            "config": self.config.to_json(),
            "seed": self.seed,
            "evaluations": self.evaluations,
            "box": self.box.to_json(),
            "history": [asdict(record) for record in self.history],
            **({"history_cpu_seconds": [round(t, 4) for t in self.history_cpu_seconds]} if timing else {}),
            "checkpoints": [checkpoint.to_json() for checkpoint in self.checkpoints],
            "counters": self.counters.as_dict(),
        }


# -- the run --------------------------------------------------------------------------------


def nondominated_front(xs) -> tuple[list, np.ndarray]:
    """Non-dominated chromosomes by their three objectives, one per objective vector, sorted
    lexicographically, and their objective vectors: the front a run records each generation."""
    F = np.array([x.objectives for x in xs])
    keep = np.flatnonzero(nondominated(F))
    keep = keep[np.lexsort(F[keep].T[::-1])]
    return [xs[i] for i in keep], F[keep]


class _Recorder:
    """The per-generation record: the population's non-dominated set scored in the box, and its
    points at about ``N_CHECKPOINTS`` evenly spaced evaluation counts and at the end."""

    def __init__(self, box: Box, reference_F, evaluations: int):
        self.box, self.reference_F = box, reference_F
        self.targets = [int(round(evaluations * k / N_CHECKPOINTS)) for k in range(1, N_CHECKPOINTS + 1)]
        self.history: list[GenerationRecord] = []
        self.cpu_seconds: list[float] = []  # process CPU seconds of the run after each generation
        self.cpu_started = time.process_time()
        self.checkpoints: list[Checkpoint] = []
        self.front: list = []
        self.F = np.zeros((0, 3))

    def record(self, population, n_evaluated: int) -> GenerationRecord:
        self.front, self.F = nondominated_front(chromosomes(population))
        igd = None if self.reference_F is None else igd_plus(self.F, self.reference_F, self.box)
        record = GenerationRecord(n_evaluated, hypervolume(self.F, self.box), igd)
        self.history.append(record)
        self.cpu_seconds.append(time.process_time() - self.cpu_started)
        if self.targets and n_evaluated >= self.targets[0]:
            self.checkpoints.append(Checkpoint(n_evaluated, self.F))
            while self.targets and n_evaluated >= self.targets[0]:
                self.targets.pop(0)
        return record

    def finish(self, n_evaluated: int):
        if not self.checkpoints or self.checkpoints[-1].evaluations != n_evaluated:
            self.checkpoints.append(Checkpoint(n_evaluated, self.F))


def check_budget(evaluations, config: RunConfig):
    check_evaluations(evaluations, config.pop_size)


def solve(
    instance: Instance,
    config: RunConfig,
    evaluations: int,
    seed: int,
    exact_box: Box | None = None,
    reference_front=None,
    progress: bool = False,
    elementwise: bool = False,
    payoff: Box | None = None,
) -> RunResult:
    """Run ``config`` on the instance for exactly ``evaluations`` function evaluations (fewer only
    if duplicate elimination can no longer produce new offspring).

    ``exact_box`` is the box of the indicators (default: :func:`box_for` of the instance, ideal and
    payoff nadir; pass ``box_for(instance, exact_front)`` for the exact front's nadir). ``reference_front``
    (an (n, 3) array or a Front) is only the set IGD+ is measured to. The weighted mode and the
    searching operators always normalise by the ideal and payoff nadir: ``payoff`` when given (the
    study's reference stage computed it once per instance), else :func:`payoff_box` of the instance.
    ``seconds`` counts the run only, not the boxes' exact optima. ``elementwise`` evaluates
    through pymoo's element-wise path, one individual per call (same results; for benchmarks)."""
    config.validate()
    check_budget(evaluations, config)
    reference_F = None if reference_front is None else reference_points(reference_front)
    operator_box = payoff_box(instance) if payoff is None else payoff  # never the reference front's nadir
    box = operator_box if exact_box is None else exact_box
    started, cpu_started = time.perf_counter(), time.process_time()
    problem = (ElementwisePathProblem if elementwise else PathProblem)(instance, config.mode, operator_box)
    algorithm = build_algorithm(config, problem.n_obj)
    algorithm.setup(problem, termination=MaximumFunctionCallTermination(evaluations), seed=int(seed), verbose=False)
    recorder = _Recorder(box, reference_F, evaluations)
    recorder.cpu_started = cpu_started
    generations = _generations(algorithm, problem, evaluations, recorder, config.algorithm, progress)
    counters = problem.counters
    counters_out = RunCounters(
        **{f.name: getattr(counters, f.name) for f in fields(Counters)},
        generations=generations,
        evaluations=problem.n_evaluated,
    )
    return RunResult(
        instance.name,
        config,
        int(seed),
        problem.n_evaluated,
        box,
        [x.path for x in recorder.front],
        recorder.F,
        recorder.history,
        recorder.checkpoints,
        counters_out,
        time.perf_counter() - started,
        time.process_time() - cpu_started,
        recorder.cpu_seconds,
    )


def _generations(algorithm, problem, evaluations: int, recorder: _Recorder, label: str, progress: bool) -> int:
    """pymoo's generations until the budget is used, each asking only for the evaluations that
    remain; returns how many ran."""
    default_offspring = algorithm.n_offsprings
    # no bar at all without progress: even a disabled tqdm makes a multiprocessing lock, which a
    # worker killed mid-run leaves to the resource tracker's "leaked semaphore" warning
    bar = tqdm(total=evaluations, desc=label, unit="eval", file=sys.stderr, leave=False) if progress else None
    generations = 0
    while problem.n_evaluated < evaluations:
        before = problem.n_evaluated
        algorithm.n_offsprings = min(default_offspring, evaluations - before)
        algorithm.next()
        if problem.n_evaluated == before:
            break  # no new offspring could be produced
        generations += 1
        record = recorder.record(algorithm.pop.get("X"), problem.n_evaluated)
        if bar is not None:
            bar.update(problem.n_evaluated - before)
            bar.set_postfix(hv=f"{record.hv:.4f}", refresh=False)
    if bar is not None:
        bar.close()
    recorder.finish(problem.n_evaluated)
    return generations
