"""The SMAC3 pieces of the tuner: the facade, a resume-safe optimiser and the callbacks.
Imported only by ``tuning.tuner.tune`` (SMAC3 is slow to import)."""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from smac import AlgorithmConfigurationFacade, RandomFacade, Scenario
from smac.acquisition.maximizer import LocalAndSortedRandomSearch, LocalSearch
from smac.callback import Callback
from smac.main.smbo import SMBO
from smac.runhistory import StatusType

from flyover.core.errors import InputError
from flyover.core.io import atomic_path, open_to_append
from flyover.tuning.resume import append_journal, journal_entry

# ---- optimiser and facade -----------------------------------------------------------------------


class ResumingSMBO(SMBO):
    """SMAC3's loop, with a one-line error instead of SMAC3's interactive prompt when the folder
    holds a different run, and the time spent in SMAC3 itself (ask + tell) measured."""

    def __init__(self, *args, **kwargs):
        self.ask_seconds = self.tell_seconds = 0.0
        super().__init__(*args, **kwargs)

    def _initialize_state(self) -> None:
        folder = self._scenario.output_directory
        if not self._overwrite and self.exists(folder):
            if not (folder / "scenario.json").exists():
                self._scenario.save()  # cut short by a kill; tuning settings were checked already
            try:
                same = Scenario.load(folder) == self._scenario
            except Exception:
                same = False
            if not same:
                raise InputError(
                    "holds a tuning run with other settings (SMAC3 scenario differs); "
                    "use another run folder or remove it",
                    where=str(folder),
                )
        super()._initialize_state()

    def optimize(self, *, data_to_scatter=None):
        # SMAC3 asks for (and runs) a trial before it checks the budget: a tuning resumed once its
        # last trials had finished (restored from the journal) would run one more than its target
        if self.remaining_trials <= 0:
            self._finished = True
        return super().optimize(data_to_scatter=data_to_scatter)

    def save(self) -> None:
        """SMAC3's three files of the run (optimisation state, run history, intensifier), each
        written beside itself and put in place whole: SMAC3 writes them in place, so a full disk
        left an empty ``runhistory.json`` that no resume could read."""
        folder = self._scenario.output_directory
        if folder is None:
            return
        state = {
            "used_walltime": self.used_walltime,
            "used_target_function_walltime": self.used_target_function_walltime,
            "used_target_function_cputime": self.used_target_function_cputime,
            "last_update": time.time(),
            "finished": self._finished,
        }
        writers = {
            "optimization.json": lambda path: path.write_text(json.dumps(state, indent=2)),
            "runhistory.json": self._runhistory.save,
            "intensifier.json": self._intensifier.save,
        }
        for name, write in writers.items():
            try:
                with atomic_path(folder / name, follow_links=False) as tmp:
                    write(tmp)
            except OSError as error:
                raise InputError(f"cannot write: {error.strerror or error}", where=str(folder / name)) from None

    def ask(self):
        started = time.perf_counter()
        try:
            return super().ask()
        finally:
            self.ask_seconds += time.perf_counter() - started

    def tell(self, info, value, save: bool = True) -> None:
        started = time.perf_counter()
        try:
            super().tell(info, value, save=save)
        finally:
            self.tell_seconds += time.perf_counter() - started


def _resuming_optimizer(facade) -> SMBO:
    """A facade's SMAC3 loop as a ``ResumingSMBO``, over the facade's own parts."""
    return ResumingSMBO(
        scenario=facade._scenario,
        runner=facade._runner,
        runhistory=facade._runhistory,
        intensifier=facade._intensifier,
        overwrite=facade._overwrite,
    )


class Facade(AlgorithmConfigurationFacade):
    """SMAC3's algorithm-configuration facade (random forest, racing intensifier over instances)
    running on ``ResumingSMBO``."""

    def _get_optimizer(self) -> SMBO:
        return _resuming_optimizer(self)


class RandomConfigurator(RandomFacade):
    """SMAC3's random facade (every new configuration sampled at random from the space, the
    default configuration first) running on ``ResumingSMBO``: the baseline configurator. The tuner
    hands it the intensifier and multi-objective handling of ``Facade``."""

    def _get_optimizer(self) -> SMBO:
        return _resuming_optimizer(self)


class OrderedLocalSearch(LocalSearch):
    """SMAC3's local search with its start points in a fixed order. SMAC3 removes duplicate start
    points through a set of Configurations, which hash by their text, so the order of the local
    searches (and the random numbers each one draws) followed PYTHONHASHSEED: a one-worker tuning
    picked other configurations in every process. Kept here: the order of first occurrence among
    the run history's configurations, then the additional start points."""

    def _get_init_points_from_previous_configs(self, previous_configs, n_points, additional_start_points):
        points = super()._get_init_points_from_previous_configs(previous_configs, n_points, additional_start_points)
        known = list(previous_configs) + [config for _, config in additional_start_points or ()]
        return sorted(points, key=known.index)


class SearchInOrder(LocalAndSortedRandomSearch):
    """SMAC3's acquisition maximiser (random and local search) with the ordered local search."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._local_search.__class__ = OrderedLocalSearch  # same state, one method changed


# ---- callbacks ----------------------------------------------------------------------------------


class Journal(Callback):
    """Appends every finished trial to the journal before SMAC3 saves its run history."""

    def __init__(self, path: Path):
        super().__init__()
        self.path = path

    def on_tell_end(self, smbo, info, value):
        append_journal(self.path, journal_entry(dict(info.config), info.instance, info.seed, value))
        return None


class Trajectory(Callback):
    """After every finished trial, appends the incumbent the tuning's rule picks at that moment
    (``point(smbo)``: a dict, or None before any configuration is scored) with the number of
    finished target runs: the tuning curve. Runs after ``Journal``; a line per trial, so the
    file of a resumed tuning simply continues."""

    def __init__(self, path: Path, point):
        super().__init__()
        self.path, self.point = path, point

    def on_tell_end(self, smbo, info, value):
        import json

        point = self.point(smbo)
        if point is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            with open_to_append(self.path) as lines:
                lines.write(json.dumps(point) + "\n")
        return None


class StopWhenInterrupted(Callback):
    """Ends the loop at the next iteration once Ctrl-C was seen: a KeyboardInterrupt raised while
    the interpreter runs a garbage-collection callback (distributed registers one) is swallowed
    there, and the tuning would otherwise go on to its end as if nothing had been pressed."""

    def __init__(self, interrupted):
        super().__init__()
        self.interrupted = interrupted

    def on_iteration_start(self, smbo) -> None:
        if self.interrupted():
            raise KeyboardInterrupt


class Progress(Callback):
    """One status line per finished trial on stderr: trials done, best so far, time left."""

    def __init__(self, n_trials: int, walltime: float, best, stream=None):
        super().__init__()
        self.n_trials, self.walltime, self.best = n_trials, walltime, best
        self.stream = stream or sys.stderr
        self.started = time.time()
        self.finished_at_start = None

    def on_tell_end(self, smbo, info, value):
        history = smbo.runhistory
        if self.finished_at_start is None:
            self.finished_at_start = history.finished - 1
        done = history.finished
        failed = sum(1 for v in history.values() if v.status not in (StatusType.SUCCESS, StatusType.RUNNING))
        elapsed = time.time() - self.started
        rate = elapsed / max(done - self.finished_at_start, 1)
        left = min(rate * max(self.n_trials - done, 0), max(smbo.remaining_walltime, 0.0))
        line = (
            f"flyover tune: {done}/{self.n_trials} trials ({failed} failed) | best {self.best(smbo)} | "
            f"{_clock(smbo.used_walltime)} elapsed, ~{_clock(left)} left"
        )
        end = "\r" if self.stream.isatty() and done < self.n_trials else "\n"
        print(line, end=end, file=self.stream, flush=True)
        return None


def _clock(seconds: float) -> str:
    seconds = int(round(seconds))
    return (
        f"{seconds // 3600}h{seconds // 60 % 60:02d}m{seconds % 60:02d}s"
        if seconds >= 3600
        else f"{seconds // 60}m{seconds % 60:02d}s"
    )
