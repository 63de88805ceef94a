"""MAC-style automatic configuration with SMAC3: the indicators of ``tuning.runner`` as separate
objectives (ParEGO scalarisation), racing over (training instance, tuning seed) pairs, a budget of
target runs (and optionally wall-clock), 2 Dask workers, resume from the run folder.

The configurators are ``tuning.configurators``'s (their facades are built here): ``mac`` is
SMAC3's algorithm-configuration facade (random forest, EI); ``random`` is the baseline at the same
budget: SMAC3's random facade (configurations sampled from the same space) with the same
intensifier, target runs, pairs and incumbent rule. The
HV objective is scored in the tuning box of ``tuning.box``, fixed before the first trial. SMAC3's
seed is derived from what the tuning is (``tuning.seeds.smac_seed``) unless given.

The result is SMAC3's Pareto set of configurations; the configuration carried into the study is
picked from it by ``RULE`` (both in ``tuning.results``, re-exported here). ``objectives=("hv",)``
is the plain single-objective HV mode.
"""

from __future__ import annotations

import json
import math
import signal
import sys
import threading
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from flyover.core.errors import InputError
from flyover.core.guarded import children_deaf_to_interrupts, local_processes
from flyover.core.io import locked_folder, write_json
from flyover.solvers.emo.components import ORIGINAL, operator_set
from flyover.solvers.exact.front import read_front
from flyover.tuning.box import PILOT_RUNS, pilot_config, tuning_boxes
from flyover.tuning.configurators import DEFAULT_CONFIGURATOR, configurator
from flyover.tuning.reference import SeenFronts, read_points, supported_points, write_points
from flyover.tuning.results import (  # noqa: F401 (RULE, HV_ZERO_WARNING, pick, ConfigSummary: the public names)
    HV_ZERO_LIMIT,
    HV_ZERO_WARNING,
    RULE,
    TRAJECTORY,
    ConfigSummary,
    TuningResult,
    best_line,
    collect,
    hv_zero_warning,
    incumbent_point,
    pick,
)
from flyover.tuning.resume import JOURNAL, repair
from flyover.tuning.runner import COSTS, CRASH_COST, TrialSettings, instance_key, instance_setup, smac_target
from flyover.tuning.seeds import SMAC_SEED_RANGE, is_tuning_seed, pilot_seeds, smac_seed, tuning_seeds
from flyover.tuning.space import (  # noqa: F401 (CONFIGURATORS: the public name here too)
    CONFIGURATORS,
    PER,
    TASK_RANGES,
    check_algorithm,
    check_objectives,
    check_ranges,
    check_trial_budget,
    component_ranges,
    config_space,
)

SMAC_FOLDER = "smac"
SETTINGS_FILE = "settings.json"


class DamagedRunFolder(InputError):
    """A run folder whose own record of its tuning cannot be read: its trials cannot be trusted
    to be of these settings (the study's tune stage starts such a tuning again)."""


class OtherSettings(InputError):
    """A run folder whose settings file names another tuning: a user's folder given twice, or,
    for a folder named by its settings' key (the study's), an edited settings file."""


@dataclass(frozen=True)
class TuningSettings:
    """One tuning: what is tuned, on what, under which budget. ``run_dir`` holds SMAC3's run folder
    (resume reads it), the trial journal and the seen-fronts union unless ``seen_fronts`` is set.
    ``references`` are front files of the exact solvers (``flyover exact``, the reference stage):
    an exact tri-objective front is the IGD+ reference of its instance (and sets the box's nadir);
    any other front only adds its points to the instance's seen-front union.

    ``configurator``: ``mac`` or ``random`` (the baseline, at the same budget). ``smac_seed``: SMAC3's
    seed; None derives it from the algorithm, operator set, training instances (file names),
    configurator and ``tag`` (the caller's name for the study or profile), see
    ``resolved_smac_seed``. ``pilot_runs``: default-configuration runs per instance fixing its
    tuning box (``tuning.box``)."""

    algorithm: str
    instances: tuple[str, ...]
    evaluations: int
    run_dir: str
    trials: int = 100
    objectives: tuple[str, ...] = ("hv", "igd+", "count")
    seeds: tuple[int, ...] = tuple(tuning_seeds(5))
    mode: str = "three"
    ranges: dict = field(default_factory=lambda: dict(TASK_RANGES))
    per: str = "test_case"
    walltime: float | None = None
    references: tuple[str, ...] = ()
    seen_fronts: str | None = None
    smac_seed: int | None = None
    workers: int = 2
    dask_scheduler: str | None = None
    # (instance file, (ideal, payoff nadir)) already computed (the study's reference stage): no
    # process recomputes them; derived from the instances, so not part of the tuning's identity
    boxes: tuple = ()
    # (instance file, file of its supported points) already computed (the study's reference stage,
    # ``tuning.reference.write_points`` of ``supported_points``): the fixed IGD+ reference starts
    # from them instead of recomputing them; derived from the instances, so not part of the identity
    supported: tuple = ()
    # SMAC3's acquisition search: random configurations scored per ask and local-search starts.
    # SMAC3's defaults are 5000 and 10; these halve SMAC3's own time per trial (docs/tuning.md).
    challengers: int = 1000
    local_searches: int = 5
    operators: str = ORIGINAL  # paper: pop, CR, MP, mu; flyover: the components too (tuning.space)
    configurator: str = DEFAULT_CONFIGURATOR
    tag: str = ""
    pilot_runs: int = PILOT_RUNS
    # a file that keeps the tuning box for every tuning with the same pilot settings (the MAC and
    # the random tuning of one algorithm, operator set and training set score in one box, and its
    # pilot runs are made once); the box is always also kept in the run folder
    shared_box: str | None = None

    def identity(self) -> dict:
        """What must be unchanged for a rerun to continue the same tuning."""
        same = asdict(self)
        for name in ("run_dir", "workers", "dask_scheduler", "boxes", "supported", "tag", "shared_box"):
            same.pop(name)
        if operator_set(self.operators).original:
            same.pop("operators")  # a paper tuning's identity is what it was before operator sets existed
        same["smac_seed"] = self.resolved_smac_seed  # the tag only ever enters through the seed
        same["ranges"] = {k: list(v) for k, v in check_ranges(self.ranges).items()}
        same["parallel"] = self.parallel
        return json.loads(json.dumps(same))

    @property
    def resolved_smac_seed(self) -> int:
        """The SMAC3 seed used: ``smac_seed`` when given, else derived from what the tuning is."""
        if self.smac_seed is not None:
            return self.smac_seed
        names = [Path(p).stem for p in self.instances]
        return smac_seed(self.algorithm, self.operators, names, self.configurator, self.tag)

    @property
    def parallel(self) -> bool:
        return self.workers > 1 or self.dask_scheduler is not None


# ---- tune ---------------------------------------------------------------------------------------


def tune(
    settings: TuningSettings, out=None, progress: bool = True, dask_client=None, verbose: bool = False
) -> TuningResult:
    """Run (or continue) the tuning of ``settings``; write TUNED.json to ``out`` when given."""
    check_settings(settings)
    exact_fronts, seen_points = _references(settings)
    boxes = dict(settings.boxes)
    names = [instance_setup(path, exact_fronts.get(path), boxes.get(path)).instance.name for path in settings.instances]
    space = config_space(
        settings.algorithm,
        settings.ranges,
        settings.mode,
        seed=settings.resolved_smac_seed,
        operators=settings.operators,
    )
    with locked_folder(settings.run_dir):  # two tunings in one folder would mix their trials
        restored = _check_same_tuning(Path(settings.run_dir), settings)
        fixed = _fixed_references(settings, exact_fronts, seen_points)
        with _interrupts_noted() as interrupted:
            client, owned = _client(settings, dask_client)
            try:
                scored_in = _tuning_boxes(settings, exact_fronts, fixed, client)  # before the first trial
                facade = _facade(
                    settings, space, client, exact_fronts, fixed, progress, verbose, interrupted, scored_in
                )
                _told(facade, restored)
                _optimise(facade)
                if interrupted():
                    raise KeyboardInterrupt
                result = collect(facade, settings, names)
            finally:
                for resource in owned:
                    resource.close()
    if out is not None:
        write_json(out, result.to_json())
    return result


def _tuning_boxes(settings: TuningSettings, exact_fronts: dict, fixed: dict, client) -> dict:
    """{instance file: TuningBox}: made by the pilot runs before the first trial, or read back
    from the run folder (a resumed tuning scores in the same box)."""
    known = dict(settings.boxes)
    instances = {}
    for path in settings.instances:
        setup = instance_setup(path, exact_fronts.get(path), known.get(path))
        reference = setup.exact_front if setup.exact_front is not None else read_points(fixed[path])[1]
        instances[path] = (setup.instance.name, setup.exact_box.ideal, reference)
    return tuning_boxes(
        settings.run_dir,
        instances,
        config=pilot_config(settings.algorithm, settings.mode, settings.operators),
        seeds=pilot_seeds(settings.pilot_runs),
        evaluations=settings.evaluations,
        known_boxes=known,
        client=client,
        shared=settings.shared_box,
    )


def check_settings(settings: TuningSettings) -> None:
    if settings.configurator not in CONFIGURATORS:
        raise InputError(f"configurator must be one of {', '.join(CONFIGURATORS)}, not {settings.configurator!r}")
    if settings.smac_seed is not None and (
        isinstance(settings.smac_seed, bool)
        or not isinstance(settings.smac_seed, int)
        or not 0 <= settings.smac_seed < SMAC_SEED_RANGE
    ):
        raise InputError(f"smac_seed must be an integer in 0..{SMAC_SEED_RANGE - 1}, not {settings.smac_seed!r}")
    check_algorithm(settings.algorithm, settings.mode)
    check_ranges(settings.ranges)
    if operator_set(settings.operators).tuned_components:
        component_ranges(settings.ranges)
    check_objectives(settings.objectives)
    if settings.per not in PER:
        raise InputError(f"per must be one of {', '.join(PER)}, not {settings.per!r}")
    for name, value, low in (
        ("trials", settings.trials, 1),
        ("evaluations", settings.evaluations, 1),
        ("workers", settings.workers, 1),
        ("pilot_runs", settings.pilot_runs, 1),
    ):
        if isinstance(value, bool) or not isinstance(value, int) or value < low:
            raise InputError(f"{name} must be an integer >= {low}, not {value!r}")
    check_trial_budget(settings.evaluations, settings.ranges)
    if settings.walltime is not None and not (settings.walltime > 0 and math.isfinite(settings.walltime)):
        raise InputError(f"walltime must be a positive number of seconds, not {settings.walltime!r}")
    if not settings.instances:
        raise InputError("no training instances given")
    if len(set(settings.instances)) != len(settings.instances):
        raise InputError("a training instance is given twice")
    if settings.per == "instance" and len(settings.instances) != 1:
        raise InputError(f"per instance tuning takes one instance, not {len(settings.instances)}")
    if not settings.seeds or len(set(settings.seeds)) != len(settings.seeds):
        raise InputError("tuning seeds must be distinct and at least one")
    stray = [s for s in settings.seeds if not is_tuning_seed(s)]
    if stray:
        raise InputError(
            f"seed {stray[0]} is not a tuning seed (see tuning.seeds): it could be an evaluation seed of the study"
        )
    for path in settings.instances:
        if not Path(path).is_file():
            raise InputError("no such instance file", where=path)


def _references(settings: TuningSettings) -> tuple[dict[str, str], dict[str, list]]:
    """{instance file: its exact front file} and {instance file: [points of other fronts]}."""
    from flyover.instances.matfile import load

    by_name = {}
    for path in settings.instances:
        try:
            by_name[load(path).name] = path
        except InputError as error:
            raise error.at(path) from None
    exact: dict = {}
    seen: dict = {}
    for file in settings.references:
        front = read_front(file)
        if front.instance not in by_name:
            raise InputError(f"is the front of {front.instance}, which is not a training instance", where=file)
        if front.exact:
            exact[by_name[front.instance]] = str(file)
        else:
            seen.setdefault(by_name[front.instance], []).append(front.points)
    return exact, seen


REFERENCE_FOLDER = "reference"


def _fixed_references(settings: TuningSettings, exact_fronts: dict, seen_points: dict) -> dict[str, str]:
    """{instance file: its fixed reference-points file} for the instances without an exact front:
    exact supported points plus the given non-exact fronts, written before the first trial (the
    same points on every resume: they depend only on the instance and the given fronts). Every
    trial's IGD+ is scored against this file, never against the growing seen-front union, which
    only starts from the same points and is kept as a report. The supported points of
    ``settings.supported`` are read, not recomputed (16 Dijkstra runs and the state graph: a minute
    of CPU on a 250x250 grid, once per tuning before)."""
    fixed, store, given = {}, SeenFronts(_seen_fronts(settings)), dict(settings.supported)
    for path in settings.instances:
        if path in exact_fronts:
            continue
        setup = instance_setup(path, None, dict(settings.boxes).get(path))
        name = setup.instance.name
        if path in given:
            points_name, supported = read_points(given[path])
            if points_name != name:
                raise InputError(f"holds the supported points of {points_name}, not of {name}", where=given[path])
        else:
            supported = supported_points(setup.instance)
        points = np.vstack([supported, *seen_points.get(path, [])])
        fixed[path] = str(write_points(Path(settings.run_dir) / REFERENCE_FOLDER / f"{name}.json", name, points))
        store.merge(name, points)
    return fixed


def _check_same_tuning(run_dir: Path, settings: TuningSettings) -> tuple[dict, ...]:
    """A run folder belongs to one tuning: refuse to continue it with other settings. Returns the
    configurations of the trials restored from the journal (``resume.repair``)."""
    path = run_dir / SETTINGS_FILE
    if path.exists() or path.is_symlink():
        try:
            stored = json.loads(path.read_text())
        except (OSError, ValueError, RecursionError) as error:
            raise DamagedRunFolder(f"not a JSON file ({' '.join(str(error).split())})", str(path)) from None
        if not isinstance(stored, dict):
            raise DamagedRunFolder("not the settings of a tuning (a JSON object)", str(path))
        if stored != settings.identity():
            changed = sorted(
                k for k in set(stored) | set(settings.identity()) if stored.get(k) != settings.identity().get(k)
            )
            raise OtherSettings(
                f"holds a tuning with other settings ({', '.join(changed)} differ); "
                "use another run folder or the same settings",
                where=str(run_dir),
            )
    else:
        write_json(path, settings.identity())
    smac_folder = run_dir / SMAC_FOLDER / str(settings.resolved_smac_seed)
    report = repair(smac_folder, smac_folder / JOURNAL)
    if report.dropped_lines:
        lines = ", ".join(map(str, report.dropped_lines))
        print(
            f"{smac_folder / JOURNAL}: line {lines} not a finished trial: dropped (such a trial runs again)",
            file=sys.stderr,
        )
    return report.restored_configs


def _told(facade, restored: tuple[dict, ...]) -> None:
    """What SMAC3's tell does after adding a trial, done for the trials the repair restored to the
    run history (they finished after its last save): the intensifier's incumbents updated with
    their configurations, in the order they finished, as in an uninterrupted tuning."""
    from ConfigSpace import Configuration

    space = facade.scenario.configspace
    for values in restored:
        facade.intensifier.update_incumbents(Configuration(space, values=values))


def _client(settings: TuningSettings, dask_client):
    """The Dask client SMAC3 hands trials to, and what this call must close afterwards."""
    if dask_client is not None or not settings.parallel:
        return dask_client, []
    import logging

    from distributed import Client, LocalCluster

    if settings.dask_scheduler:
        try:
            client = Client(settings.dask_scheduler, timeout="30s")
            client.wait_for_workers(1, timeout=120)
        except (OSError, TimeoutError, ValueError) as error:
            raise InputError(f"cannot use the Dask scheduler {settings.dask_scheduler}: {error}") from None
        return client, [client]
    with children_deaf_to_interrupts():  # a Ctrl-C meanwhile waits for the cluster, then stops it
        cluster = LocalCluster(
            n_workers=max(1, local_processes(settings.workers, settings.trials)),
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=":0",
            silence_logs=logging.CRITICAL,
        )
    client = Client(cluster)
    return client, [client, cluster]


@contextmanager
def _interrupts_noted():
    """Yield a function telling whether Ctrl-C was pressed; the interrupt still raises at once,
    and is raised again where the loop checks, should something in between swallow it."""
    seen = []
    if threading.current_thread() is not threading.main_thread():
        yield lambda: False
        return

    def note(signum, frame):
        seen.append(signum)
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGINT, note)
    try:
        yield lambda: bool(seen)
    finally:
        signal.signal(signal.SIGINT, previous)


def _facade(
    settings: TuningSettings,
    space,
    client,
    exact_fronts: dict,
    fixed: dict,
    progress: bool,
    verbose: bool,
    interrupted=lambda: False,
    boxes: dict | None = None,
):
    from smac import Scenario
    from smac.multi_objective.parego import ParEGO

    from flyover.tuning import smac_parts

    objectives = [COSTS[name] for name in settings.objectives]
    keys = [instance_key(path, seed) for path in settings.instances for seed in settings.seeds]
    scenario = Scenario(
        space,
        name=SMAC_FOLDER,
        output_directory=Path(settings.run_dir),
        deterministic=True,
        objectives=objectives if len(objectives) > 1 else objectives[0],
        crash_cost=[CRASH_COST[o] for o in objectives] if len(objectives) > 1 else CRASH_COST[objectives[0]],
        walltime_limit=settings.walltime if settings.walltime is not None else np.inf,
        n_trials=settings.trials,
        instances=keys,
        seed=settings.resolved_smac_seed,
        n_workers=1,
    )
    trial = smac_target(
        TrialSettings(
            settings.algorithm,
            settings.mode,
            settings.evaluations,
            tuple(settings.objectives),
            tuple(sorted(exact_fronts.items())),
            str(_seen_fronts(settings)),
            tuple(sorted(fixed.items())),
            tuple(settings.boxes),
            tuple((path, box.as_tuple()) for path, box in sorted((boxes or {}).items())),
        )
    )
    callbacks = [
        smac_parts.Journal(scenario.output_directory / JOURNAL),
        smac_parts.Trajectory(scenario.output_directory / TRAJECTORY, lambda smbo: incumbent_point(smbo, settings)),
        smac_parts.StopWhenInterrupted(interrupted),
    ]
    if progress:
        callbacks.append(
            smac_parts.Progress(settings.trials, scenario.walltime_limit, lambda smbo: best_line(smbo, settings))
        )
    # the same intensifier (racing over the pairs, at most all of them per configuration, the
    # Pareto set of at most 10) and the same multi-objective handling for both configurators
    common = dict(
        intensifier=smac_parts.Facade.get_intensifier(scenario, max_config_calls=len(keys)),
        multi_objective_algorithm=ParEGO(scenario) if len(objectives) > 1 else None,
        logging_level=20 if verbose else 40,
        callbacks=callbacks,
        overwrite=False,
        dask_client=client,
    )
    return configurator(settings.configurator).build(settings, scenario, trial, common)


# -- the configurators' facades (tuning.configurators names them) -------------------------------


def mac_facade(settings: TuningSettings, scenario, trial, common: dict):
    """SMAC3's algorithm-configuration facade, its challengers tried in the acquisition's order."""
    from flyover.tuning import smac_parts

    return smac_parts.Facade(
        scenario,
        trial,
        acquisition_maximizer=smac_parts.SearchInOrder(
            scenario.configspace,
            challengers=settings.challengers,
            local_search_iterations=settings.local_searches,
            seed=scenario.seed,
        ),
        **common,
    )


def random_facade(settings: TuningSettings, scenario, trial, common: dict):
    """The baseline: configurations drawn at random, with the intensifier and budget of the others."""
    from smac.acquisition.maximizer import RandomSearch

    from flyover.tuning import smac_parts

    return smac_parts.RandomConfigurator(
        scenario,
        trial,
        acquisition_maximizer=RandomSearch(scenario.configspace, challengers=settings.challengers, seed=scenario.seed),
        **common,
    )


def _seen_fronts(settings: TuningSettings) -> Path:
    return Path(settings.seen_fronts) if settings.seen_fronts else Path(settings.run_dir) / "seen-fronts"


def _optimise(facade) -> None:
    """SMAC3 stops when the very first trial crashes; a crash is a recorded, failed trial here, so
    the loop is simply continued (the run history already holds the crashed trial)."""
    import warnings

    from smac.runner import FirstRunCrashedException

    with warnings.catch_warnings():  # SMAC3's local search logs np.mean of an empty list
        for message in ("Mean of empty slice", "invalid value encountered in scalar divide"):
            warnings.filterwarnings("ignore", message=message, category=RuntimeWarning)
        while True:
            try:
                facade.optimize()
                return
            except FirstRunCrashedException:
                continue
