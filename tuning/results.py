"""What a tuning yields: the summaries of SMAC3's configurations, the incumbent ``RULE`` picks
from its Pareto set, and the result written as TUNED.json. Read from SMAC3's run history after
(or during) :func:`flyover.tuning.tuner.tune`; nothing here drives SMAC3.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flyover.errors import InputError
from flyover.tuning.runner import split_key
from flyover.tuning.space import to_run_values

RULE = (
    "incumbent = the configuration of SMAC3's Pareto set with the highest mean HV ratio over "
    "its trials; ties broken by the lowest mean IGD+, then by the most trials; when the mean HV "
    "is 0 for every configuration of the set (no run reached the exact box), the lowest mean "
    "IGD+ first, then the most trials"
)
HV_ZERO_WARNING = (
    "every trial had HV 0 in the exact box (no final front reached it): the HV objective "
    "told configurations apart nowhere; the incumbent was picked by IGD+. Raise the "
    "evaluations per run"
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
    hv_all_zero: bool = False  # every successful trial had HV 0 in the exact box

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
        }


# ---- reading the run history ---------------------------------------------------------------------


def _trial_indicators(runhistory):
    """{config_id: [indicators of its successful trials]} and the failed trials."""
    from smac.runhistory import StatusType

    by_config, failed = {}, []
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
    means = {name: float(np.mean([t[name] for t in trials])) for name in ("hv", "hv_ratio", "count")}
    igd = [t["igd_plus"] for t in trials]
    means["igd_plus"] = None if any(v is None for v in igd) else float(np.mean(igd))
    return means


def _summary(runhistory, config, by_config, settings) -> ConfigSummary | None:
    trials = by_config.get(runhistory.get_config_id(config), [])
    if not trials:
        return None
    return ConfigSummary(
        to_run_values(config, settings.algorithm, settings.mode), _mean_indicators(trials), len(trials)
    )


def pick(pareto: list[ConfigSummary]) -> ConfigSummary:
    """``RULE``: highest mean HV ratio, then lowest mean IGD+, then most trials; IGD+ first when
    the HV ratio is 0 for the whole set (small budgets: every front lies outside the exact box)."""
    if all(s.indicators["hv_ratio"] == 0 for s in pareto):
        return min(pareto, key=lambda s: (_igd(s), -s.trials))
    return min(pareto, key=lambda s: (-s.indicators["hv_ratio"], _igd(s), -s.trials))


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
        hv_all_zero=all(t["hv"] == 0 for trials in by_config.values() for t in trials),
        smac={
            "version": _smac_version(),
            "facade": "AlgorithmConfigurationFacade",
            "multi_objective": "ParEGO" if len(settings.objectives) > 1 else None,
            "configurations": len(set(by_config) | {f["config_id"] for f in failed}),
            "ask_seconds": optimizer.ask_seconds,
            "tell_seconds": optimizer.tell_seconds,
            "target_seconds_total": float(np.sum(target_seconds)),
            "workers": settings.workers if settings.dask_scheduler is None else "scheduler",
        },
    )


def best_line(smbo, settings) -> str:
    by_config, _ = _trial_indicators(smbo.runhistory)
    pareto = [
        s
        for s in (_summary(smbo.runhistory, c, by_config, settings) for c in smbo.intensifier.get_incumbents())
        if s is not None
    ]
    if not pareto:
        return "none yet"
    best = pick(pareto).indicators
    return f"HV {100 * best['hv_ratio']:.1f}% IGD+ {best['igd_plus']:.4f} ({len(pareto)} on the front)"


def _smac_version() -> str:
    import smac

    return smac.version
