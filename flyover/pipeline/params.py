"""params.yaml: the study's one parameter file, read and checked by every pipeline stage.

The file has shared sections (``instances``, ``reference``, ``tuning``, ``evaluation``, ``report``)
and ``profiles.<name>.<section>`` overrides; ``profile`` selects one. A stage reads the merged
section it needs. Any problem (unknown profile, key or algorithm, a budget that is not a positive
number) is an InputError naming params.yaml, raised before any work starts.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import overload

from flyover.core.errors import InputError
from flyover.core.paramsfile import SECTIONS, merged_sections, read_yaml  # noqa: F401 (SECTIONS: re-exported)
from flyover.instances.dataset import RECONSTRUCTED_SIZES
from flyover.instances.generator import PAPER_VERSIONS, check_generate
from flyover.solvers.emo.components import ORIGINAL, operator_set

# the algorithm table, as it is
from flyover.solvers.emo.table import PAPER_ALGORITHMS, TABLE, THREE, algorithm, check_evaluations, check_mode
from flyover.tuning.configurators import DEFAULT_CONFIGURATOR
from flyover.tuning.space import PARAMETERS as TUNED_PARAMETERS
from flyover.tuning.space import PER as TUNING_PER
from flyover.tuning.space import check_configurators, check_objectives, check_ranges, check_trial_budget

PER = TUNING_PER


# ---- the parsed parameters ----------------------------------------------------------------------


@dataclass(frozen=True)
class InstancesParams:
    public_dir: str
    seed: int
    public: tuple[str, ...]
    sizes: tuple[int, ...]
    versions: tuple[int, ...]
    except_public: bool
    reconstructed_sizes: tuple[int, ...] = ()  # T3-T5 rebuilt from the dataset's stream
    reconstructed_versions: tuple[int, ...] = ()


@dataclass(frozen=True)
class ReferenceParams:
    exact_max_cells: int
    time_limit: float
    supported_weights: int
    eps: float = 0.01  # elsewhere a (1 + eps)-approximate front, if it finishes within time_limit
    # ... on instances of at most this many cells (None: every one); beyond, the supported points
    approx_max_cells: int | None = None
    # a coarser (1 + coarse_eps)-approximate front where the eps one is not tried or does not
    # finish, within time_limit too (None: the supported points at once)
    coarse_eps: float | None = None
    n_jobs: int = 1  # instances computed at a time (processes); never changes a front
    # take the published reference of a paper instance (references/) when it is what these
    # settings compute (flyover.pipeline.references.matches); false: compute every one
    published: bool = True


@dataclass(frozen=True)
class TuningParams:
    trials: int
    evaluations: int
    per: str
    objectives: tuple[str, ...]
    seeds: int
    workers: int
    dask_scheduler: str | None
    ranges: dict
    configurators: tuple[str, ...] = (DEFAULT_CONFIGURATOR,)  # SMAC3's, and the baselines listed (tuning.configurators)


@dataclass(frozen=True)
class EvaluationParams:
    seeds: int
    evaluations: int
    n_jobs: int


@dataclass(frozen=True)
class ReportParams:
    path_instance: str | None
    correlation_instance: str | None


@dataclass(frozen=True)
class StudyParams:
    profile: str | None  # None: the file has no profiles
    algorithms: tuple[str, ...]
    mode: str
    instances: InstancesParams
    reference: ReferenceParams
    tuning: TuningParams
    evaluation: EvaluationParams
    report: ReportParams
    merged: dict  # the merged sections as read, for the report's "exact parameters used"
    only: tuple[str, ...] = ()  # a part of the study: test cases or instances (empty: all of them)
    operators: tuple[str, ...] = (ORIGINAL,)  # the operator sets each algorithm is tuned and evaluated with

    def as_dict(self) -> dict:
        return {
            "profile": self.profile,
            "algorithms": list(self.algorithms),
            "operators": list(self.operators),
            "mode": self.mode,
            "only": list(self.only) or "all",
            **self.merged,
        }


# ---- reading ------------------------------------------------------------------------------------


def load(path="params.yaml", profile: str | None = None) -> StudyParams:
    """Read and check ``path``; ``profile`` overrides the file's ``profile`` key."""
    raw = read_yaml(path)
    try:
        return parse(raw, profile)
    except InputError as error:
        raise error.at(path) from None


def parse(raw, profile: str | None = None) -> StudyParams:
    name, merged = merged_sections(raw, profile)
    _require(name is not None, "profiles: must map profile names to sections")
    algorithms = raw.get("algorithms", list(PAPER_ALGORITHMS))
    _require(isinstance(algorithms, list) and algorithms, "algorithms: must be a non-empty list")
    for listed in algorithms:
        _as_setting("algorithms", algorithm, listed)
    _require(len(set(algorithms)) == len(algorithms), "algorithms: listed twice")
    operators = _operators(raw.get("operators", [ORIGINAL]))
    mode = _as_setting("mode", check_mode, raw.get("mode", THREE))
    tuning, evaluation = _tuning(merged["tuning"]), _evaluation(merged["evaluation"])
    _check_budgets(algorithms, tuning, evaluation)
    return StudyParams(
        profile=name,
        algorithms=tuple(algorithms),
        mode=mode,
        operators=operators,
        instances=_instances(merged["instances"]),
        reference=_reference(merged["reference"]),
        tuning=tuning,
        evaluation=evaluation,
        report=_report(merged["report"]),
        merged=merged,
        only=parse_only(raw.get("only")),
    )


def parse_only(value) -> tuple[str, ...]:
    """``only``: ``all`` (or nothing) for the whole study, else test cases or instance names, as a
    list or one comma-separated string (``T1,T2``). Which names exist is checked against the
    profile's instances by :func:`selection`."""
    if value is None or value == "all" or value == []:
        return ()
    names = value.split(",") if isinstance(value, str) else value
    _require(
        isinstance(names, list) and all(isinstance(n, str) and n.strip() for n in names),
        f"only: must be all, or test cases or instance names (T1,T2 or [T1, TestCase2_1]), got {value!r}",
    )
    return tuple(dict.fromkeys(n.strip() for n in names))


def selection(entries, only: tuple[str, ...]) -> tuple[set[str], set[str]]:
    """(studied, kept): the names of the instances ``only`` asks for, each test case (``T1``),
    instance name or label (``T1-2``) matching, and of every instance of their test cases, which
    the tuning of a test case trains on (and the reference stage therefore computes). ``entries``
    are (name, group, label) triples; no ``only`` selects all. An unknown name is an InputError."""
    names = {name for name, _, _ in entries}
    if not only:
        return names, names
    studied, unknown = set(), []
    for token in only:
        hits = {name for name, group, label in entries if token in (name, group, label)}
        studied |= hits
        if not hits:
            unknown.append(token)
    if unknown:
        groups = sorted({group for _, group, _ in entries})
        raise InputError(
            f"only: no test case or instance {', '.join(unknown)} in this profile "
            f"(test cases: {', '.join(groups)}; or an instance name or label such as "
            f"{entries[0][0]} or {entries[0][2]})"
        )
    chosen = {group for name, group, _ in entries if name in studied}
    return studied, {name for name, group, _ in entries if group in chosen}


def _operators(operators) -> tuple[str, ...]:
    _require(isinstance(operators, list) and operators, "operators: must be a non-empty list")
    for name in operators:
        _as_setting("operators", operator_set, name)
    _require(len(set(operators)) == len(operators), "operators: listed twice")
    return tuple(operators)


def _check_budgets(algorithms, tuning: TuningParams, evaluation: EvaluationParams):
    """Every run must at least evaluate its initial population: a tuning trial may draw the
    largest population of the range, an evaluation run a tuned one or the default."""
    _as_setting("tuning.evaluations", check_trial_budget, tuning.evaluations, tuning.ranges)
    largest = max([int(tuning.ranges["pop_size"][1])] + [TABLE[a].pop_size for a in algorithms])
    _as_setting("evaluation.evaluations", check_evaluations, evaluation.evaluations, largest)


def _instances(section: dict) -> InstancesParams:
    _no_unknown(section, {"public_dir", "seed", "public", "generated", "except_public", "reconstructed"}, "instances.")
    generated = section.get("generated") or {}
    _require(isinstance(generated, dict), "instances.generated: must be {sizes: [...], versions: [...]}")
    _no_unknown(generated, {"sizes", "versions"}, "instances.generated.")
    public = section.get("public")
    public = [] if public is None else public  # an empty string or 0 is refused, not read as no file
    _require(
        isinstance(public, list) and all(isinstance(n, str) for n in public),
        "instances.public: must be a list of file names (without .mat)",
    )
    _plain_names(public, "instances.public")
    sizes = _int_list(generated.get("sizes") or [], "instances.generated.sizes", minimum=3)
    versions = _int_list(generated.get("versions") or [], "instances.generated.versions", minimum=1)
    _require(bool(sizes) == bool(versions), "instances.generated: sizes and versions must both be given (or neither)")
    rebuilt_sizes, rebuilt_versions = _reconstructed(section.get("reconstructed") or {})
    _require(public or sizes or rebuilt_sizes, "instances: no public files and no generated sizes: nothing to study")
    seed = _integer(section.get("seed", 0), "instances.seed", minimum=0)
    for size in sizes:  # the generator's own check, before the stage writes any instance
        for version in versions:
            _as_setting(f"instances.generated (size {size}, version {version})", check_generate, size, version, seed)
    return InstancesParams(
        public_dir=_text(section.get("public_dir", "../shared/instances/public"), "instances.public_dir"),
        seed=seed,
        public=tuple(public),
        sizes=tuple(sizes),
        versions=tuple(versions),
        except_public=_flag(section.get("except_public", False), "instances.except_public"),
        reconstructed_sizes=rebuilt_sizes,
        reconstructed_versions=rebuilt_versions,
    )


def _reconstructed(section) -> tuple[tuple[int, ...], tuple[int, ...]]:
    _require(isinstance(section, dict), "instances.reconstructed: must be {sizes: [...], versions: [...]}")
    _no_unknown(section, {"sizes", "versions"}, "instances.reconstructed.")
    sizes = _int_list(section.get("sizes") or [], "instances.reconstructed.sizes", minimum=1)
    versions = _int_list(section.get("versions") or [], "instances.reconstructed.versions", minimum=1)
    _require(
        bool(sizes) == bool(versions), "instances.reconstructed: sizes and versions must both be given (or neither)"
    )
    _require(
        set(sizes) <= set(RECONSTRUCTED_SIZES) and set(versions) <= set(PAPER_VERSIONS),
        f"instances.reconstructed: sizes must be among {list(RECONSTRUCTED_SIZES)} and versions "
        f"among {list(PAPER_VERSIONS)}",
    )
    return tuple(sizes), tuple(versions)


def _reference(section: dict) -> ReferenceParams:
    _no_unknown(
        section,
        {
            "exact_max_cells",
            "approx_max_cells",
            "time_limit",
            "supported_weights",
            "eps",
            "coarse_eps",
            "n_jobs",
            "published",
        },
        "reference.",
    )
    approx, coarse = section.get("approx_max_cells"), section.get("coarse_eps")
    return ReferenceParams(
        approx_max_cells=None if approx is None else _integer(approx, "reference.approx_max_cells", 0),
        coarse_eps=None if coarse is None else _number(coarse, "reference.coarse_eps"),
        n_jobs=_integer(section.get("n_jobs", 1), "reference.n_jobs", 1, MAX_PROCESSES),
        exact_max_cells=_integer(section.get("exact_max_cells", 2500), "reference.exact_max_cells", 0),
        time_limit=_number(section.get("time_limit", 120), "reference.time_limit"),
        supported_weights=_integer(section.get("supported_weights", 66), "reference.supported_weights", 1, MAX_WEIGHTS),
        eps=_number(section.get("eps", 0.01), "reference.eps"),
        published=_flag(section.get("published", True), "reference.published"),
    )


def _tuning(section: dict) -> TuningParams:
    _no_unknown(
        section,
        {"trials", "evaluations", "per", "objectives", "seeds", "workers", "dask_scheduler", "ranges", "configurators"},
        "tuning.",
    )
    scheduler = section.get("dask_scheduler")
    _require(
        scheduler is None or isinstance(scheduler, str),
        "tuning.dask_scheduler: must be an address like tcp://host:8786, or null",
    )
    if scheduler is not None:
        _scheduler_address(scheduler)
    per = section.get("per", "test_case")
    _require(isinstance(per, str) and per in PER, f"tuning.per: must be one of {', '.join(PER)}, got {per!r}")
    objectives = section.get("objectives", ["hv"])
    _require(isinstance(objectives, list), f"tuning.objectives: must be a list, got {objectives!r}")
    ranges = section.get("ranges") or {}
    _require(isinstance(ranges, dict), "tuning.ranges: must map parameter names to [low, high]")
    _no_unknown(ranges, set(TUNED_PARAMETERS), "tuning.ranges.")
    # the tuner's own checks, so that what it would refuse stops the study before any work
    objectives = _as_setting("tuning.objectives", check_objectives, objectives)
    _as_setting("tuning.ranges", check_ranges, ranges)
    configurators = _as_setting(
        "tuning.configurators", check_configurators, section.get("configurators", [DEFAULT_CONFIGURATOR])
    )
    return TuningParams(
        trials=_integer(section.get("trials"), "tuning.trials", 1, MAX_TRIALS),
        evaluations=_integer(section.get("evaluations"), "tuning.evaluations", 1, MAX_EVALUATIONS),
        per=per,
        objectives=objectives,
        seeds=_integer(section.get("seeds", 5), "tuning.seeds", 1, MAX_SEEDS),
        workers=_integer(section.get("workers", 1), "tuning.workers", 1, MAX_PROCESSES),
        dask_scheduler=scheduler,
        ranges={k: list(v) for k, v in ranges.items()},
        configurators=configurators,
    )


def _evaluation(section: dict) -> EvaluationParams:
    _no_unknown(section, {"seeds", "evaluations", "n_jobs"}, "evaluation.")
    return EvaluationParams(
        seeds=_integer(section.get("seeds"), "evaluation.seeds", 1, MAX_SEEDS),
        evaluations=_integer(section.get("evaluations"), "evaluation.evaluations", 1, MAX_EVALUATIONS),
        n_jobs=_integer(section.get("n_jobs", 1), "evaluation.n_jobs", 1, MAX_PROCESSES),
    )


def _report(section: dict) -> ReportParams:
    _no_unknown(section, {"path_instance", "correlation_instance"}, "report.")
    return ReportParams(
        path_instance=_text(section.get("path_instance"), "report.path_instance", optional=True),
        correlation_instance=_text(section.get("correlation_instance"), "report.correlation_instance", optional=True),
    )


# ---- checks -------------------------------------------------------------------------------------


NAME_BYTES = 200  # a name's room in the file names made of it (NAME.mat, NAME.json, their temporaries)


def _plain_names(names, setting: str) -> None:
    """Names that become file names (``data/instances/NAME.mat``, ``data/runs/ALG/NAME/``): plain
    names, so that no output lands outside its folder."""
    for name in names:
        size = len(name.encode("utf-8", "surrogateescape"))
        _require(
            0 < size <= NAME_BYTES and name not in (".", "..") and not any(c in name for c in "/\\\0"),
            f"{setting}: {name[:60]!r}{'...' if len(name) > 60 else ''} is not a plain file name "
            f"(1-{NAME_BYTES} bytes, no /, \\ or .., as the file's name without .mat)",
        )


_ADDRESS = re.compile(r"(?:(?:tcp|tls)://)?(?:[A-Za-z0-9](?:[A-Za-z0-9.-]{0,252})|\[[0-9A-Fa-f:.]+\]):[0-9]{1,5}")


def _scheduler_address(address: str) -> None:
    """``tuning.dask_scheduler``: a Dask scheduler's TCP or TLS address (``tcp://host:8786``,
    ``tls://host:8786`` or ``host:8786``); Dask sends pickled data both ways, so only a cluster
    one trusts belongs here (docs/pipeline.md)."""
    port = address.rsplit(":", 1)[-1]
    _require(
        len(address) <= 300 and _ADDRESS.fullmatch(address) is not None and 0 < int(port or 0) < 65536,
        f"tuning.dask_scheduler: {address[:60]!r} is not a scheduler address (tcp://host:8786, tls://host:8786 "
        "or host:8786)",
    )


def _as_setting(name: str, check, *values):
    """``check(*values)`` (a library's rule for the setting), its refusal named as the setting."""
    try:
        return check(*values)
    except InputError as error:
        raise InputError(f"{name}: {error.problem}") from None


def _require(condition, problem: str):
    if not condition:
        raise InputError(problem)


def _no_unknown(mapping, known: set, prefix: str):
    _require(isinstance(mapping, dict), f"{prefix.rstrip('.') or 'file'}: must be a mapping")
    for key in mapping:
        _require(key in known, f"unknown key {prefix}{key} (known: {', '.join(sorted(known))})")


# Upper bounds of the settings that size work or memory: far beyond any study (the paper's uses
# 10 seeds, 100 trials, 20,000 evaluations), close enough that a typo is caught before any work.
MAX_SEEDS = 1_000
MAX_TRIALS = 100_000
MAX_EVALUATIONS = 10_000_000
MAX_WEIGHTS = 10_000
MAX_PROCESSES = 256  # local processes; a stage starts at most as many as it has cores and work


def _integer(value, name: str, minimum: int = 1, maximum: int | None = None) -> int:
    _require(value is not None, f"{name}: missing")
    ok = isinstance(value, int) and not isinstance(value, bool) and value >= minimum
    _require(ok, f"{name}: must be an integer >= {minimum}, got {value!r}")
    if maximum is not None:
        _require(value <= maximum, f"{name}: must be at most {maximum:,}, got {value:,}")
    return int(value)


def _number(value, name: str) -> float:
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and value > 0
    _require(ok, f"{name}: must be a positive number, got {value!r}")
    return float(value)


@overload
def _text(value, name: str) -> str: ...
@overload
def _text(value, name: str, optional: bool) -> str | None: ...
def _text(value, name, optional=False):
    _require(
        isinstance(value, str) and value or (optional and value is None),
        f"{name}: must be a name{' or null' if optional else ''}, got {value!r}",
    )
    return value


def _flag(value, name: str) -> bool:
    _require(isinstance(value, bool), f"{name}: must be true or false, got {value!r}")
    return value


def _int_list(values, name: str, minimum: int) -> list[int]:
    _require(isinstance(values, list), f"{name}: must be a list")
    return [_integer(v, f"{name}[{i}]", minimum) for i, v in enumerate(values)]
