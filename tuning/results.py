"""What a tuning yields: the summaries of SMAC3's configurations, the incumbent ``RULE`` picks
from its Pareto set, and the result written as TUNED.json (read by :mod:`flyover.tuning.tuned`).
Read from SMAC3's run history after (or during) :func:`flyover.tuning.tuner.tune`; nothing here
drives SMAC3.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from flyover.core.errors import InputError
from flyover.tuning.configurators import DEFAULT_CONFIGURATOR, configurator
from flyover.tuning.runner import hv_ratio, split_key
from flyover.tuning.space import to_run_values

RULE = (
    "incumbent = the configuration of SMAC3's Pareto set with the highest mean HV ratio (tuning "
    "box) over its trials; ties broken by the lowest mean IGD+, then by the most trials; when the "
    "mean HV is 0 for every configuration of the set, the lowest mean IGD+ first, then the most trials"
)
TRAJECTORY = "trajectory.jsonl"  # in SMAC3's run folder, next to the journal
HV_ZERO_LIMIT = 0.05  # a larger share of successful trials with HV 0 is warned about
HV_ZERO_WARNING = (
    "every trial had HV 0 in the tuning box (every final front lay beyond the worst point of the "
    "default configuration's pilot runs): the HV objective told configurations apart nowhere; the "
    "incumbent was picked by IGD+. Raise the pilot runs (--pilot-runs) or narrow the ranges "
    "(tuning.ranges) to configurations that run enough generations"
)


def hv_zero_warning(share: float | None) -> str | None:
    """The warning for a tuning whose successful trials had HV 0 (tuning box) in ``share`` of the
    cases, or None when that share is below ``HV_ZERO_LIMIT``."""
    if share is None or share < HV_ZERO_LIMIT:
        return None
    if share >= 1.0:
        return HV_ZERO_WARNING
    return (
        f"{100 * share:.0f} % of the successful trials had HV 0 in the tuning box (their final fronts "
        "lay beyond the worst point of the default configuration's pilot runs): the HV objective "
        "told those configurations apart nowhere. Raise the pilot runs (--pilot-runs) or narrow "
        "the ranges (tuning.ranges) to configurations that run enough generations"
    )


@dataclass
class ConfigSummary:
    config: dict
    indicators: dict
    trials: int

    def to_json(self) -> dict:
        return {"config": self.config, "indicators": self.indicators, "trials": self.trials}


@dataclass
class TuningResult:
    algorithm: str
    mode: str
    objectives: tuple[str, ...]
    default: dict
    default_indicators: dict | None
    incumbent: ConfigSummary
    pareto: list[ConfigSummary]
    trials: int
    failed: list[dict]
    instances: list[str]
    instance_files: list[str]
    seeds: list[int]
    seconds: float
    per: str
    evaluations: int
    smac: dict
    hv_all_zero: bool = False  # every successful trial had HV 0 (tuning box)
    configurator: str = DEFAULT_CONFIGURATOR
    smac_seed: int | None = None
    hv_zero_share: float | None = None  # share of successful trials with HV 0 in the tuning box
    exact_hv_zero_share: float | None = None  # the same in the exact box (Table II's)
    configurations: int = 0  # distinct configurations evaluated
    trials_per_configuration: dict | None = None
    trajectory: list | None = None  # the tuning curve: incumbent after each finished trial
    tuning_box: dict | None = None  # tuning.box's file: the boxes and their pilot runs

    @property
    def warning(self) -> str | None:
        """The HV-0 warning, where it is true."""
        return hv_zero_warning(self.hv_zero_share)

    def to_json(self) -> dict:
        return {
            "algorithm": self.algorithm,
            "mode": self.mode,
            "objectives": list(self.objectives),
            "default": self.default,
            "default_indicators": self.default_indicators,
            "incumbent": self.incumbent.config,
            "incumbent_indicators": self.incumbent.indicators,
            "pareto_configs": [summary.to_json() for summary in self.pareto],
            "rule": RULE,
            "trials": self.trials,
            "failed_trials": self.failed,
            "instances": self.instances,
            "instance_files": self.instance_files,
            "seeds": self.seeds,
            "per": self.per,
            "evaluations": self.evaluations,
            "seconds": self.seconds,
            "smac": self.smac,
            "hv_all_zero": self.hv_all_zero,
            "configurator": self.configurator,
            "smac_seed": self.smac_seed,
            "hv_zero_share": self.hv_zero_share,
            "exact_hv_zero_share": self.exact_hv_zero_share,
            "configurations": self.configurations,
            "trials_per_configuration": self.trials_per_configuration,
            "trajectory": self.trajectory,
            "tuning_box": self.tuning_box,
        }


# ---- reading the run history ---------------------------------------------------------------------


def _trial_indicators(runhistory):
    """{config_id: [indicators of its successful trials]} and the failed trials."""
    from smac.runhistory import StatusType

    by_config: dict = {}
    failed: list = []
    for key in runhistory:
        value = runhistory[key]
        if value.status == StatusType.RUNNING:
            continue
        if value.status == StatusType.SUCCESS:
            by_config.setdefault(key.config_id, []).append(value.additional_info["indicators"])
            continue
        path, seed = split_key(key.instance)
        failed.append(
            {
                "config_id": key.config_id,
                "instance": path,
                "seed": seed,
                "status": StatusType(value.status).name.lower(),
                "error": value.additional_info.get("error", ""),
            }
        )
    return by_config, failed


def _mean_indicators(trials: list[dict]) -> dict:
    means: dict[str, float | None] = {
        name: float(np.mean([t[name] for t in trials])) for name in ("hv", "hv_ratio", "count")
    }
    igd = [t["igd_plus"] for t in trials]
    means["igd_plus"] = None if any(v is None for v in igd) else float(np.mean(igd))
    for name in ("tuning_hv", "tuning_hv_ratio"):
        values: list = [t.get(name) for t in trials]
        if all(v is not None for v in values):
            means[name] = float(np.mean(values))
    return means


def _summary(runhistory, config, by_config, settings) -> ConfigSummary | None:
    trials = by_config.get(runhistory.get_config_id(config), [])
    if not trials:
        return None
    return ConfigSummary(
        to_run_values(config, settings.algorithm, settings.mode), _mean_indicators(trials), len(trials)
    )


def pick(pareto: list[ConfigSummary]) -> ConfigSummary:
    """``RULE``: highest mean HV ratio (the tuning box's where scored, else the exact box's), then
    lowest mean IGD+, then most trials; IGD+ first when the HV ratio is 0 for the whole set."""
    if all(hv_ratio(s.indicators) == 0 for s in pareto):
        return min(pareto, key=lambda s: (_igd(s), -s.trials))
    return min(pareto, key=lambda s: (-hv_ratio(s.indicators), _igd(s), -s.trials))


def _igd(summary: ConfigSummary) -> float:
    igd = summary.indicators["igd_plus"]
    return np.inf if igd is None or not np.isfinite(igd) else igd


def collect(facade, settings, names: list[str]) -> TuningResult:
    runhistory = facade.runhistory
    by_config, failed = _trial_indicators(runhistory)
    pareto = [
        s
        for s in (_summary(runhistory, c, by_config, settings) for c in facade.intensifier.get_incumbents())
        if s is not None
    ]
    finished = sum(len(trials) for trials in by_config.values()) + len(failed)
    if not pareto:
        first = failed[0]["error"] if failed else "no trial finished"
        raise InputError(f"no configuration could be scored after {finished} trials ({first})")
    default_config = facade.scenario.configspace.get_default_configuration()
    default = (
        _summary(runhistory, default_config, by_config, settings) if runhistory.has_config(default_config) else None
    )
    optimizer = facade.optimizer
    target_seconds = [runhistory[k].time for k in runhistory]
    successful = [t for trials in by_config.values() for t in trials]
    per_config = {}
    for config_id, trials in by_config.items():
        per_config[config_id] = len(trials)
    for entry in failed:
        per_config[entry["config_id"]] = per_config.get(entry["config_id"], 0) + 1
    counts = sorted(per_config.values())
    from flyover.tuning.box import read_boxes

    return TuningResult(
        algorithm=settings.algorithm,
        mode=settings.mode,
        objectives=tuple(settings.objectives),
        default=to_run_values(default_config, settings.algorithm, settings.mode),
        default_indicators=None if default is None else default.indicators | {"trials": default.trials},
        incumbent=pick(pareto),
        pareto=pareto,
        trials=finished,
        failed=failed,
        instances=names,
        instance_files=list(settings.instances),
        seeds=list(settings.seeds),
        seconds=float(optimizer.used_walltime),
        per=settings.per,
        evaluations=settings.evaluations,
        hv_all_zero=all(hv_ratio(t) == 0 for t in successful),
        configurator=settings.configurator,
        smac_seed=facade.scenario.seed,
        hv_zero_share=_share(successful, lambda t: hv_ratio(t) == 0),
        exact_hv_zero_share=_share(successful, lambda t: t["hv"] == 0),
        configurations=len(per_config),
        trials_per_configuration={
            "min": counts[0],
            "median": float(np.median(counts)),
            "max": counts[-1],
            "mean": float(np.mean(counts)),
            "histogram": {str(n): counts.count(n) for n in sorted(set(counts))},
        },
        trajectory=read_trajectory(facade.scenario.output_directory / TRAJECTORY),
        tuning_box=read_boxes(settings.run_dir),
        smac={
            "version": _smac_version(),
            "facade": configurator(settings.configurator).facade_name,
            "multi_objective": "ParEGO" if len(settings.objectives) > 1 else None,
            "configurations": len(set(by_config) | {f["config_id"] for f in failed}),
            "ask_seconds": optimizer.ask_seconds,
            "tell_seconds": optimizer.tell_seconds,
            "target_seconds_total": float(np.sum(target_seconds)),
            "workers": settings.workers if settings.dask_scheduler is None else "scheduler",
        },
    )


def _share(trials: list[dict], test) -> float | None:
    return None if not trials else sum(1 for t in trials if test(t)) / len(trials)


def read_trajectory(path) -> list[dict]:
    """The tuning curve as recorded by ``smac_parts.Trajectory`` (one point per finished trial).
    A line that is not such a point is dropped: silently the last one when it is cut short (what a
    kill during its append leaves), with one line naming the file for any other."""
    import sys

    from flyover.tuning.resume import json_lines

    try:
        points, bad = json_lines(path.read_text(), is_curve_point)
    except (OSError, UnicodeDecodeError):
        return []
    for number in bad:
        print(f"tuning: {path}: line {number} is not a point of the tuning curve (dropped)", file=sys.stderr)
    return points


def is_curve_point(point) -> bool:
    """Whether ``point`` is what ``incumbent_point`` writes: whole trial counts, finite indicators."""

    def number(value) -> bool:
        return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)

    def whole(value) -> bool:
        return isinstance(value, int) and not isinstance(value, bool) and value >= 0

    return (
        isinstance(point, dict)
        and whole(point.get("trials"))
        and whole(point.get("config_trials"))
        and all(number(point.get(name)) for name in ("hv_ratio", "igd_plus", "count"))
        and isinstance(point.get("config"), dict)
    )


def _pareto_now(smbo, settings) -> list[ConfigSummary]:
    by_config, _ = _trial_indicators(smbo.runhistory)
    return [
        s
        for s in (_summary(smbo.runhistory, c, by_config, settings) for c in smbo.intensifier.get_incumbents())
        if s is not None
    ]


def incumbent_point(smbo, settings) -> dict | None:
    """The point of the tuning curve after the trials finished so far: target runs used, and the
    incumbent ``RULE`` picks now with its mean training indicators (None before any is scored)."""
    pareto = _pareto_now(smbo, settings)
    if not pareto:
        return None
    best = pick(pareto)
    return {
        "trials": int(smbo.runhistory.finished),
        "hv_ratio": hv_ratio(best.indicators),
        "igd_plus": best.indicators["igd_plus"],
        "count": best.indicators["count"],
        "config_trials": best.trials,
        "config": best.config,
    }


def best_line(smbo, settings) -> str:
    pareto = _pareto_now(smbo, settings)
    if not pareto:
        return "none yet"
    best = pick(pareto).indicators
    return f"HV {100 * hv_ratio(best):.1f}% IGD+ {best['igd_plus']:.4f} ({len(pareto)} on the front)"


def _smac_version() -> str:
    import smac

    return smac.version
