"""The study's records: what each stage writes for the next, as frozen dataclasses.

Each record has its own ``to_json`` and a strict reader; this module is the only code that
knows their JSON layout. A reader checks the schema, the types and that every number is
finite, and refuses a bad record with :class:`DamagedRecord` (an InputError), one line naming
the file. The records:

- :class:`InstanceEntry` in ``data/instances/index.json`` (:class:`InstanceIndex`);
- :class:`ReferenceEntry` in ``data/reference/index.json`` (:class:`ReferenceIndex`), and the
  reference stage's cache file of one instance (:class:`ReferenceResult`);
- :class:`TuningEntry` in ``data/tuning/ALGORITHM/index.json`` (:class:`TuningIndex`), and the
  tuner's configuration file it points to (:class:`TunedConfiguration`, read by
  ``flyover.tuning.tuned``, beside the tuner that writes it);
- :class:`RunRecord` in ``data/evaluation/ALGORITHM.json`` (:class:`EvaluationSummary`), and the
  run's own file in ``data/runs/`` (:class:`StoredRun`; its front through the front reader,
  ``solvers.exact.front.read_front``).
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from flyover.core.errors import InputError
from flyover.core.io import write_json
from flyover.core.records import DamagedRecord, Fields, content_digest, read_fields, read_record
from flyover.pipeline import layout
from flyover.solvers.emo.checkpoint import Checkpoint
from flyover.solvers.emo.config import RunConfigJSON, run_config
from flyover.tuning.configurators import DEFAULT_CONFIGURATOR
from flyover.tuning.tuned import TrajectoryPoint, TrialsPerConfiguration, TunedConfiguration

if TYPE_CHECKING:  # (the front module loads the objectives: a record reader needs only the name)
    from flyover.solvers.exact.front import FrontJSON

INSTANCE_INDEX = layout.index(layout.INSTANCES)
REFERENCE_INDEX = layout.index(layout.REFERENCE)


def _listed(values):
    return None if values is None else [list(v) if isinstance(v, tuple) else v for v in values]


# ---- instances ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class InstanceEntry:
    """One instance of the study: its file, Table I label, test case and where it came from."""

    name: str
    file: str
    label: str
    group: str  # the test case (T1 ... T5, or 12x12)
    source: str  # public, reconstructed or generated
    origin: str | None  # a public file's: copied from public_dir, or "rebuilt" from the dataset's stream
    size: int
    version: int | None
    seed: int | None
    studied: bool = True  # False: only a training instance of its test case's tuning (``only``)

    @property
    def rebuilt(self) -> bool:
        return self.origin == "rebuilt"

    def to_json(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def from_json(cls, data, where, what: str = "") -> InstanceEntry:
        return read_fields(cls, data, where, what)


@dataclass(frozen=True)
class InstanceIndex:
    instances: tuple[InstanceEntry, ...]
    skipped: tuple[str, ...] = ()
    only: tuple[str, ...] = ()  # empty: all
    seconds: float = 0.0

    @property
    def studied(self) -> list[InstanceEntry]:
        return [i for i in self.instances if i.studied]

    def to_json(self) -> dict:
        return {
            "instances": [i.to_json() for i in self.instances],
            "skipped": list(self.skipped),
            "only": list(self.only) or "all",
            "seconds": self.seconds,
        }

    def write(self, folder: Path = layout.INSTANCES) -> Path:
        return write_json(layout.index(folder), self.to_json())

    @classmethod
    def read(cls, path=INSTANCE_INDEX) -> InstanceIndex:
        f = Fields(read_record(path), path)
        entries = f.get("instances")
        if not isinstance(entries, list):
            f.fail("must be a list", "instances")
        only = f.get("only", "all")
        if only != "all" and not (isinstance(only, list) and all(isinstance(o, str) for o in only)):
            f.fail(f'must be "all" or a list of names, got {only!r}', "only")
        return cls(
            tuple(InstanceEntry.from_json(e, path, f"instances[{i}]") for i, e in enumerate(entries)),
            f.strings("skipped", []),
            () if only == "all" else tuple(only),
            f.number("seconds"),
        )


# ---- reference fronts ---------------------------------------------------------------------------


@dataclass(frozen=True)
class ReferenceEntry:
    """One instance's reference front: how it was made, SPEC §7's ideal and payoff-table nadir,
    and, without an exact front, the half-spaces that bound the true front's HV (``bound``) and
    the tuner's supported points."""

    exact: bool
    method: str
    eps: float | None  # a (1 + eps)-approximate front
    note: str
    points: int
    ideal: tuple[float, ...]
    payoff_nadir: tuple[float, ...]
    seconds: float
    bound: tuple[tuple[float, ...], ...] | None = None  # the weighted optima, rows [w_length, w_energy, w_risk, c]
    file: str | None = None  # the front file in data/reference/
    cached: bool = False
    supported: str | None = None  # the tuner's supported points (NAME.supported.json)
    published: str | None = None  # taken from this published reference (references/), not computed

    @property
    def kind(self) -> str:
        """exact, approximate ((1 + eps)-approximate) or supported (the supported points)."""
        return "exact" if self.exact else "approximate" if self.eps is not None else "supported"

    @property
    def box(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """(ideal, payoff nadir): every box starts from them."""
        return self.ideal, self.payoff_nadir

    @property
    def exact_front(self) -> str | None:
        """The front file when it is the exact front (IGD+ and the exact box's nadir), else None."""
        return self.file if self.exact else None

    def computed_json(self) -> dict:
        """The entry as the reference cache stores it (no file, not cached, no supported file)."""
        out = {
            "exact": self.exact,
            "method": self.method,
            "eps": self.eps,
            "note": self.note,
            "points": self.points,
            "ideal": list(self.ideal),
            "payoff_nadir": list(self.payoff_nadir),
            "seconds": self.seconds,
        }
        if self.bound is not None:
            out["weighted_optima"] = _listed(self.bound)
        if self.published is not None:
            out["published"] = self.published
        return out

    def to_json(self) -> dict:
        out = {"file": self.file, **self.computed_json(), "cached": self.cached}
        if self.supported is not None:
            out["supported"] = self.supported
        return out

    @classmethod
    def from_json(cls, data, where, what: str = "") -> ReferenceEntry:
        f = Fields(data, where, what)
        ideal = f.vector("ideal", 3)
        eps = f.number("eps", None)
        if eps is not None and eps <= 0:
            f.fail(f"must be positive, got {eps!r}", "eps")
        return cls(
            exact=f.flag("exact"),
            method=f.text("method"),
            eps=eps,
            note=f.text("note"),
            points=f.integer("points"),
            ideal=ideal,
            payoff_nadir=f.vector("payoff_nadir", 3),
            seconds=f.number("seconds"),
            bound=f.rows("weighted_optima", 4, None),  # rows [w_length, w_energy, w_risk, c]
            file=f.text("file", None),
            cached=f.flag("cached", False),
            supported=f.text("supported", None),
            published=f.text("published", None),
        )


@dataclass(frozen=True)
class ReferenceIndex:
    instances: dict[str, ReferenceEntry]  # by instance name
    seconds: float = 0.0

    def __getitem__(self, name: str) -> ReferenceEntry:
        try:
            return self.instances[name]
        except KeyError:
            raise DamagedRecord(f"no reference front of {name} (rerun the reference stage)", self.where) from None

    @property
    def where(self) -> str:
        return str(layout.index(layout.REFERENCE))

    def to_json(self) -> dict:
        return {"instances": {n: e.to_json() for n, e in self.instances.items()}, "seconds": self.seconds}

    def write(self, folder: Path = layout.REFERENCE) -> Path:
        return write_json(layout.index(folder), self.to_json())

    @classmethod
    def read(cls, path=REFERENCE_INDEX) -> ReferenceIndex:
        f = Fields(read_record(path), path)
        entries = f.mapping("instances")
        return cls(
            {n: ReferenceEntry.from_json(e, path, f"instances.{n}") for n, e in entries.items()}, f.number("seconds")
        )


@dataclass(frozen=True)
class ReferenceResult:
    """The reference stage's finished work on one instance (its cache file): the index entry, the
    front file's content and the tuner's supported points (None with an exact front)."""

    entry: ReferenceEntry
    front: FrontJSON
    supported: tuple[tuple[float, ...], ...] | None = None

    def to_json(self) -> dict:
        body = {"entry": self.entry.computed_json(), "front": self.front, "supported": _listed(self.supported)}
        return dict(body, digest=content_digest(body))

    def write(self, path) -> Path:
        return write_json(path, self.to_json(), indent=None, follow_links=False)

    @classmethod
    def read(cls, path) -> ReferenceResult:
        data = read_record(path)
        if "digest" in data and data["digest"] != content_digest(data):
            raise DamagedRecord("its content does not match its digest (edited or damaged)", str(path))
        return cls.from_json(data, path)

    @classmethod
    def from_json(cls, data, where, what: str = "") -> ReferenceResult:
        f = Fields(data, where, what)
        front = cast("FrontJSON", f.mapping("front"))
        if not isinstance(front.get("solutions"), list):
            f.fail('must hold a "solutions" list', "front")
        entry = ReferenceEntry.from_json(f.get("entry"), where, ".".join(p for p in (what, "entry") if p))
        return cls(entry, front, f.rows("supported", 3, None))

    @classmethod
    def verified(cls, path, instance) -> ReferenceResult:
        """The cache file read strictly and checked against what it claims (:meth:`check`)."""
        return cls.read(path).check(instance, path)

    def check(self, instance, path, what: str = "") -> ReferenceResult:
        """This record checked against what it claims: the instance's front, each solution's
        objectives recomputed from its path (:func:`check_objectives`), as many points as the
        entry says, none (nor a supported point) below the entry's ideal, the payoff nadir above
        it, an exact front's minima the ideal, and exact only from a method that can be."""
        from flyover.solvers.exact.front import INCOMPLETE_METHODS

        def at(name: str) -> str:
            return ".".join(p for p in (what, name) if p)

        result, entry, front, f = self, self.entry, self.front, Fields(self.front, path, at("front"))
        if f.text("instance") != instance.name:
            f.fail(f"is the front of {front['instance']!r}, not of {instance.name!r}", "instance")
        if front.get("exact", False) is not entry.exact:
            f.fail(f"says exact {front.get('exact')!r}, its entry {entry.exact!r}", "exact")
        points = check_objectives(front["solutions"], instance, path, at("front.solutions"), ideal=entry.ideal)
        if len(points) != entry.points:
            f.fail(f"holds {len(points)} solutions, its entry says {entry.points}", "solutions")
        ideal = np.asarray(entry.ideal, dtype=float)
        if np.any(np.asarray(entry.payoff_nadir) < ideal):
            Fields({}, path, at("entry")).fail("is below the ideal", "payoff_nadir")
        if result.supported is not None and np.any(np.asarray(result.supported).reshape(-1, 3) < ideal * (1 - 1e-9)):
            Fields({}, path, what).fail("a point lies below the ideal", "supported")
        if entry.exact and len(points) and not np.allclose(points.min(axis=0), ideal, rtol=1e-7, atol=1e-9):
            Fields({}, path, at("entry")).fail("is not the exact front's minima", "ideal")
        if entry.exact and (entry.method in INCOMPLETE_METHODS or entry.eps is not None):
            Fields({}, path, at("entry")).fail(
                f"says exact, but its method is {entry.method} (eps {entry.eps})", "exact"
            )
        if not entry.exact and entry.method not in INCOMPLETE_METHODS:
            problem = f"says not exact, but its method {entry.method} computes the exact front"
            Fields({}, path, at("entry")).fail(problem, "exact")
        return result


# ---- tunings ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TuningEntry:
    """One tuning of the tuning stage: its training set, its files, its incumbent and what the
    tuning did (configurator, SMAC3 seed, HV-0 share, distinct configurations)."""

    instances: tuple[str, ...]
    file: str
    run_dir: str
    cached: bool
    trials: int | None
    incumbent: RunConfigJSON | None
    hv_all_zero: bool
    tuning_seconds: float | None
    seconds: float
    configurator: str = DEFAULT_CONFIGURATOR
    smac_seed: int | None = None
    hv_zero_share: float | None = None
    configurations: int | None = None
    trials_per_configuration: float | None = None  # the mean

    def to_json(self) -> dict:
        return dict({f.name: getattr(self, f.name) for f in fields(self)}, instances=list(self.instances))

    @classmethod
    def from_json(cls, data, where, what: str = "") -> TuningEntry:
        return read_fields(cls, data, where, what, {"RunConfigJSON": run_config})


BySet = dict[str, dict[str, TuningEntry]]  # operator set -> training set -> its tuning


@dataclass(frozen=True)
class TuningIndex:
    """The tuning stage's index of one algorithm: operator set -> training set -> TuningEntry, for
    SMAC3's tunings (``operators``, the layout that predates configurators) and, in
    ``configurators``, configurator -> operator set -> training set for every other one."""

    algorithm: str
    per: str
    mode: str
    tuning: dict[str, object]  # params.yaml's tuning section as used (TuningParams' fields)
    operators: BySet  # SMAC3's tunings
    seconds: float = 0.0
    configurators: dict[str, BySet] = field(default_factory=dict)  # e.g. {"random": {"paper": {group: entry}}}

    def tunings(self, operators: str, configurator: str = DEFAULT_CONFIGURATOR) -> dict[str, TuningEntry]:
        """Training set -> TuningEntry of one operator set and configurator."""
        by_set = self.operators if configurator == DEFAULT_CONFIGURATOR else self.configurators.get(configurator, {})
        if operators not in by_set:
            raise DamagedRecord(
                f"no tuning of the {operators} operators by the {configurator} configurator "
                "(run the tuning stage first)",
                str(self.path(self.algorithm)),
            )
        return by_set[operators]

    def groups(self, operators: str, configurator: str = DEFAULT_CONFIGURATOR) -> dict[str, str]:
        """Instance name -> the training set whose tuning configures it, for one operator set."""
        return {
            name: group for group, entry in self.tunings(operators, configurator).items() for name in entry.instances
        }

    def entries(self):
        """Every tuning: (configurator, operator set, training set, TuningEntry)."""
        for configurator, by_set in {DEFAULT_CONFIGURATOR: self.operators, **self.configurators}.items():
            for operators, groups in by_set.items():
                for group, entry in groups.items():
                    yield configurator, operators, group, entry

    @staticmethod
    def path(algorithm: str) -> Path:
        return layout.index(layout.tuning_of(algorithm))

    def to_json(self) -> dict:
        def listed(by_set):
            return {o: {g: e.to_json() for g, e in by.items()} for o, by in by_set.items()}

        out = {
            "algorithm": self.algorithm,
            "per": self.per,
            "mode": self.mode,
            "tuning": self.tuning,
            "operators": listed(self.operators),
            "seconds": self.seconds,
        }
        if self.configurators:
            out["configurators"] = {c: listed(by_set) for c, by_set in self.configurators.items()}
        return out

    def write(self) -> Path:
        return write_json(self.path(self.algorithm), self.to_json())

    @classmethod
    def read(cls, algorithm: str) -> TuningIndex:
        path = cls.path(algorithm)
        f = Fields(read_record(path), path)

        def by_set(mapping, where):
            out = {}
            for name, groups in mapping.items():
                if not isinstance(groups, dict):
                    f.fail("must be an object", f"{where}.{name}")
                out[name] = {g: TuningEntry.from_json(e, path, f"{where}.{name}.{g}") for g, e in groups.items()}
            return out

        others = f.mapping("configurators", {})
        configurators = {}
        for name, mapping in others.items():
            if not isinstance(mapping, dict):
                f.fail("must be an object", f"configurators.{name}")
            configurators[name] = by_set(mapping, f"configurators.{name}")
        return cls(
            f.text("algorithm"),
            f.text("per"),
            f.text("mode"),
            f.mapping("tuning"),
            by_set(f.mapping("operators"), "operators"),
            f.number("seconds"),
            configurators,
        )


# ---- runs ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class RunRecord:
    """One run of the evaluation stage, as its summary lists it: finished (``ok``, its file
    written or cached) or ``failed`` (with the error)."""

    instance: str
    variant: str
    seed: int
    config: RunConfigJSON
    file: str
    key: str
    status: str = "ok"
    cached: bool | None = None  # an ok run's: found in data/runs/ with its key
    error: str | None = None  # a failed run's
    seconds: float = 0.0

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def to_json(self) -> dict:
        out = {
            "instance": self.instance,
            "variant": self.variant,
            "seed": self.seed,
            "config": self.config,
            "file": self.file,
            "key": self.key,
            "status": self.status,
        }
        out.update({"cached": self.cached} if self.ok else {"error": self.error})
        out["seconds"] = self.seconds
        return out

    @classmethod
    def from_json(cls, data, where, what: str = "") -> RunRecord:
        f = Fields(data, where, what)
        status = f.text("status")
        if status not in ("ok", "failed"):
            f.fail(f'must be "ok" or "failed", got {status!r}', "status")
        return cls(
            f.text("instance"),
            f.text("variant"),
            f.integer("seed"),
            run_config(f, "config"),
            f.text("file"),
            f.text("key"),
            status,
            f.flag("cached") if status == "ok" else None,
            f.text("error") if status == "failed" else None,
            f.number("seconds"),
        )


@dataclass(frozen=True)
class EvaluationSummary:
    """The evaluation stage's output of one algorithm: every run's record, in the plan's order."""

    algorithm: str
    evaluations: int
    seeds: int
    mode: str
    runs: tuple[RunRecord, ...]
    seconds: float = 0.0

    @property
    def failed(self) -> list[RunRecord]:
        return [r for r in self.runs if not r.ok]

    def to_json(self) -> dict:
        return {
            "algorithm": self.algorithm,
            "evaluations": self.evaluations,
            "seeds": self.seeds,
            "mode": self.mode,
            "runs": [r.to_json() for r in self.runs],
            "failed": len(self.failed),
            "run_seconds": sum(r.seconds for r in self.runs if r.ok),
            "seconds": self.seconds,
        }

    def write(self) -> Path:
        return write_json(layout.evaluation_of(self.algorithm), self.to_json())

    @classmethod
    def read(cls, algorithm: str) -> EvaluationSummary:
        path = layout.evaluation_of(algorithm)
        f = Fields(read_record(path), path)
        runs = f.get("runs")
        if not isinstance(runs, list):
            f.fail("must be a list", "runs")
        return cls(
            f.text("algorithm"),
            f.integer("evaluations"),
            f.integer("seeds"),
            f.text("mode"),
            tuple(RunRecord.from_json(r, path, f"runs[{i}]") for i, r in enumerate(runs)),
            f.number("seconds"),
        )


@dataclass(frozen=True, eq=False)
class StoredRun:
    """A finished run's file in data/runs/: the solver's front file (its points read by the front
    reader) plus the run's key, variant and indicators."""

    key: str
    variant: str
    evaluations: int
    seconds: float | None
    F: np.ndarray  # (n, 3) length, energy, risk
    solutions: list[dict[str, Any]]  # the front file's solutions (a path's fields and its objectives)
    checkpoints: tuple[Checkpoint, ...]
    config: RunConfigJSON
    cpu_curve: tuple[tuple[int, ...], tuple[float, ...]] = ((), ())  # (evaluations, CPU s) per generation, if recorded

    @staticmethod
    def key_of(path) -> str | None:
        """The stored run's content key, or None when there is no readable run file."""
        try:
            return read_record(path).get("key")
        except DamagedRecord:
            return None

    @staticmethod
    def seconds_of(path) -> float | None:
        """The stored run's seconds (without reading its front)."""
        return Fields(read_record(path), path).number("seconds", None)

    @classmethod
    def read(cls, path, instance: str | None = None) -> StoredRun:
        from flyover.solvers.exact.front import read_front

        front = read_front(path, instance)
        data = read_record(path)
        f = Fields(data, path)
        history = f.get("history", [])
        cpu = f.get("history_cpu_seconds", None) or []
        if not isinstance(history, list) or not isinstance(cpu, list):
            f.fail("must be lists", "history")
        done = tuple(Fields(g, path, "history").integer("evaluations") for g in history)
        return cls(
            f.text("key"),
            f.text("variant"),
            f.integer("evaluations"),
            f.number("seconds", None),
            front.points,
            data["solutions"],
            _checkpoints(f),
            run_config(f, "config", {}),
            (done, tuple(cpu)) if len(done) == len(cpu) else ((), ()),
        )

    @classmethod
    def verified(cls, path, instance, ideal=None) -> StoredRun:
        """The run file read strictly and checked against what it claims: a timed run, each
        solution's objectives recomputed from its path on ``instance`` (:func:`check_objectives`),
        and, with ``ideal`` (the reference stage's), no final or checkpoint point below it."""
        run = cls.read(path, instance.name)
        f = Fields({}, path)
        if run.seconds is None:
            f.fail("missing (a study run is timed)", "seconds")
        if run.evaluations < 1:
            f.fail(f"must be positive, got {run.evaluations!r}", "evaluations")
        check_objectives(run.solutions, instance, path, ideal=ideal)
        if ideal is not None:
            floor = np.asarray(ideal, dtype=float) * (1 - OBJECTIVES_RTOL) - 1e-12
            for i, checkpoint in enumerate(run.checkpoints):
                if np.any(checkpoint.points < floor):
                    f.fail("a point lies below the ideal", f"checkpoints[{i}]")
        return run


# Stored objectives agree with the evaluator's to this relative tolerance: the same step costs
# summed in another order (an exact solver's labels) differ in the last bits, an edit does not.
OBJECTIVES_RTOL = 1e-9


def check_objectives(solutions, instance, where, what: str = "solutions", ideal=None) -> np.ndarray:
    """The (n, 3) objectives of a front's ``solutions`` once each solution's path has been read on
    ``instance`` and its stored length, energy and risk recomputed by SPEC §3's evaluator
    (``solvers.objectives``); DamagedRecord naming the solution when a path is not one of the
    instance's or a stored value is not what its path costs. With ``ideal``, no point may lie
    below it."""
    from flyover.instances.paths import path_from_json
    from flyover.solvers.objectives import OBJECTIVES, Objectives, violations

    if not isinstance(solutions, list):
        raise DamagedRecord(f"{what}: must be a list", str(where))
    paths, stored = [], []
    for i, item in enumerate(solutions):
        at = f"{what}[{i}]"
        inner = Fields(item, where, at)
        values = tuple(inner.number(name) for name in OBJECTIVES)
        try:
            path, problems = path_from_json(item, instance, at)
        except InputError as error:
            raise DamagedRecord(error.problem, str(where)) from None
        problems = problems or ([] if path is None else violations(instance, path))  # SPEC §2, then costed
        if problems or path is None:
            raise DamagedRecord(f"{at}: {problems[0] if problems else 'no path'}", str(where))
        paths.append(path)
        stored.append(values)
    if not paths:
        return np.zeros((0, 3))
    values_of = np.array(stored, dtype=float)
    computed = Objectives(instance).evaluate(paths)
    wrong = ~np.isclose(values_of, computed, rtol=OBJECTIVES_RTOL, atol=1e-12)
    if wrong.any():
        i, j = np.argwhere(wrong)[0]
        raise DamagedRecord(
            f"{what}[{i}]: {OBJECTIVES[j]} {float(values_of[i, j])!r} is not its path's ({float(computed[i, j])!r})",
            str(where),
        )
    if ideal is not None:
        below = values_of < np.asarray(ideal, dtype=float) * (1 - OBJECTIVES_RTOL) - 1e-12
        if below.any():
            i, j = np.argwhere(below)[0]
            raise DamagedRecord(
                f"{what}[{i}]: {OBJECTIVES[j]} {float(values_of[i, j])!r} is below the ideal", str(where)
            )
    return values_of


def front_solutions(path, instance: str | None = None) -> list:
    """The solutions (paths and objectives) of a front file, checked by the front reader."""
    from flyover.solvers.exact.front import read_front

    read_front(path, instance)
    return read_record(path)["solutions"]


def _checkpoints(f: Fields) -> tuple[Checkpoint, ...]:
    checkpoints = f.get("checkpoints", [])
    if not isinstance(checkpoints, list):
        f.fail("must be a list", "checkpoints")
    out = []
    for i, c in enumerate(checkpoints):
        inner = Fields(c, f.where, f"checkpoints[{i}]")
        points = np.array(inner.rows("points", 3), dtype=float).reshape(-1, 3)
        out.append(Checkpoint(inner.integer("evaluations"), points))
    return tuple(out)


__all__ = [
    "DamagedRecord",
    "EvaluationSummary",
    "InstanceEntry",
    "InstanceIndex",
    "ReferenceEntry",
    "ReferenceIndex",
    "ReferenceResult",
    "RunRecord",
    "StoredRun",
    "TrajectoryPoint",
    "TrialsPerConfiguration",
    "TunedConfiguration",
    "TuningEntry",
    "TuningIndex",
    "check_objectives",
    "front_solutions",
    "read_record",
]
