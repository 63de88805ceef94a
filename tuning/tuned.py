"""The tuner's file of one tuning (TUNED.json), as the study reads it: the incumbent and what the
tuning did. :class:`flyover.tuning.results.TuningResult` writes it; this module reads it, strictly
(``flyover.core.records``), and loads nothing of SMAC3 or pymoo, so the study's records read it
cheaply."""

from __future__ import annotations

from dataclasses import dataclass

from flyover.core.records import Fields, read_fields, read_record
from flyover.solvers.emo.config import RunConfigJSON, run_config
from flyover.tuning.configurators import DEFAULT_CONFIGURATOR


@dataclass(frozen=True)
class TunedConfiguration:
    """The tuner's file of one tuning (tuning.results.TuningResult.to_json), as the study reads it.
    A file written before configurators existed reads as SMAC3's (mac) with the rest unknown."""

    incumbent: RunConfigJSON  # RunConfig fields and, with components, the components
    trials: int | None = None
    hv_all_zero: bool = False
    seconds: float | None = None
    configurator: str = DEFAULT_CONFIGURATOR
    smac_seed: int | None = None
    hv_zero_share: float | None = None  # successful trials with HV 0 in the tuning box
    exact_hv_zero_share: float | None = None  # the same in the exact box
    configurations: int | None = None  # distinct configurations evaluated
    trials_per_configuration: TrialsPerConfiguration | None = None
    trajectory: tuple[TrajectoryPoint, ...] = ()  # one per finished trial: the tuning curve

    @classmethod
    def read(cls, path) -> TunedConfiguration:
        f = Fields(read_record(path), path)
        per = f.get("trials_per_configuration", None)
        if per is not None:
            per = TrialsPerConfiguration.from_json(per, path, "trials_per_configuration")
        points = f.get("trajectory", None) or []
        if not isinstance(points, list):
            f.fail("must be a list", "trajectory")
        return cls(
            run_config(f, "incumbent"),
            f.integer("trials", None),
            f.flag("hv_all_zero", False),
            f.number("seconds", None),
            f.text("configurator", DEFAULT_CONFIGURATOR),
            f.integer("smac_seed", None),
            f.number("hv_zero_share", None),
            f.number("exact_hv_zero_share", None),
            f.integer("configurations", None),
            per,
            tuple(TrajectoryPoint.from_json(p, path, f"trajectory.{i}") for i, p in enumerate(points)),
        )


@dataclass(frozen=True)
class TrialsPerConfiguration:
    """How many trials a tuning gave each configuration it evaluated (SMAC3's intensifier
    repeats the promising ones): least, median, most, mean, and trials -> configurations."""

    min: int
    median: float
    max: int
    mean: float
    histogram: dict[str, int]

    @classmethod
    def from_json(cls, data, where, what: str = "") -> TrialsPerConfiguration:
        f = Fields(data, where, what)
        histogram = f.mapping("histogram", {})
        bars = Fields(histogram, where, f"{what}.histogram")
        return cls(
            f.integer("min"),
            f.number("median"),
            f.integer("max"),
            f.number("mean"),
            {trials: bars.integer(trials) for trials in histogram},
        )


@dataclass(frozen=True)
class TrajectoryPoint:
    """One point of a tuning curve: after ``trials`` target runs, the incumbent's mean training
    indicators (HV as a share of the tuning box's reference, IGD+, point count)."""

    trials: int
    hv_ratio: float
    igd_plus: float
    count: float
    config_trials: int

    @classmethod
    def from_json(cls, data, where, what: str = "") -> TrajectoryPoint:
        return read_fields(cls, data, where, what)
