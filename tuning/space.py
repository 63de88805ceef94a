"""Configuration spaces (ConfigSpace), one per algorithm: population size, CR, MP and mu.

The ranges come from ``params.yaml`` (``tuning.ranges``); the defaults are SPEC §6's, taken from
``solvers.emo.run.default_config``. SPEC's default mu, "1/(path length)", is a rule, not a number,
so mu is two hyperparameters: the categorical ``mu_rule`` in {"per_length", "fixed"} (default
"per_length") and the float ``mu``, active only when ``mu_rule == "fixed"``. A configuration with
``mu_rule = "per_length"`` is a ``RunConfig`` with ``mu=None``.

With ``operators="flyover"`` the space also holds the algorithm's design: the categorical
components ``init``, ``mutation`` and ``crossover`` (solvers.emo.components) and their parameters
as conditional hyperparameters, each active only when its component is chosen (``bias`` with a
guided or seeded initialisation, ``seed_share`` with seeded, ``segment`` and ``window`` with a
mutation that reroutes, ``share`` with a two-kind mutation, ``mu_rule`` with one that redraws
levels). Their ranges are the optional ``tuning.ranges`` entries of COMPONENT_RANGES (defaults
below); the space's defaults are the flyover set's. ``operators="paper"`` is the paper's space,
unchanged.
"""

from __future__ import annotations

import math

from flyover.core.errors import InputError
from flyover.solvers.emo.components import ORIGINAL, operator_set
from flyover.solvers.emo.table import MIN_POPULATION, THREE, algorithm, check_mode  # adding one there adds it here
from flyover.tuning.configurators import CONFIGURATORS as configurator_names
from flyover.tuning.configurators import DEFAULT_CONFIGURATOR

PARAMETERS = ("pop_size", "cr", "mp", "mu")
# What a tuning minimises: HV, IGD+ and the count together (MAC-style, ParEGO), or HV alone.
OBJECTIVE_SETS = (("hv", "igd+", "count"), ("hv",))
PER = ("test_case", "instance")  # one tuning per test case (its instances) or per instance
PER_LENGTH, FIXED = "per_length", "fixed"

# The command line's fallback when no params.yaml is given; the study reads its own ranges.
TASK_RANGES = {"pop_size": (20, 300), "cr": (0.5, 1.0), "mp": (0.0, 1.0), "mu": (0.0, 0.5)}
# Ranges of the flyover components' parameters, optional in params.yaml's tuning.ranges.
COMPONENT_RANGES = {
    "bias": (0.0, 4.0),
    "seed_share": (0.0, 0.5),
    "segment": (3, 30),
    "window": (0, 6),
    "share": (0.1, 0.9),
}
# Where a fixed mu starts when local search first switches the rule: about 1/(path length) of a
# shortest path on the 50x50 test cases (~50-80 cells).
FIXED_MU_START = 0.02


# ---- configurators -------------------------------------------------------------------------------

# the configurator table's names (re-exported: the check below is the params check's)
CONFIGURATORS = configurator_names


def check_configurators(configurators) -> tuple[str, ...]:
    """A study's configurators: a non-empty list of ``CONFIGURATORS``, each once, SMAC3's (mac)
    among them (the study's tuned variants are its); else InputError."""
    if isinstance(configurators, str) or not isinstance(configurators, (list, tuple)) or not configurators:
        raise InputError(f"configurators must be a list of {', '.join(CONFIGURATORS)}, not {configurators!r}")
    for name in configurators:
        if name not in CONFIGURATORS:
            raise InputError(f"configurators: {name!r} is not one of {', '.join(CONFIGURATORS)}")
    if len(set(configurators)) != len(configurators):
        raise InputError("configurators: one is listed twice")
    if DEFAULT_CONFIGURATOR not in configurators:
        raise InputError(
            f"configurators must include {DEFAULT_CONFIGURATOR} (the study's tuned variants; the others are baselines)"
        )
    return tuple(configurators)


# ---- objectives ---------------------------------------------------------------------------------


def check_objectives(objectives) -> tuple[str, ...]:
    """The tuning objectives as a tuple, one of ``OBJECTIVE_SETS`` in its order; else InputError."""
    if (
        isinstance(objectives, str)
        or not isinstance(objectives, (list, tuple))
        or tuple(objectives) not in OBJECTIVE_SETS
    ):
        choices = " or ".join("[" + ", ".join(names) + "]" for names in OBJECTIVE_SETS)
        raise InputError(f"objectives must be {choices}, not {_plain(objectives)}")
    return tuple(objectives)


def _plain(value) -> str:
    return "[" + ", ".join(map(str, value)) + "]" if isinstance(value, (list, tuple)) else repr(value)


# ---- ranges -------------------------------------------------------------------------------------


def check_ranges(ranges: dict) -> dict[str, tuple]:
    """The four ranges as (low, high) tuples; one-line InputError for anything malformed."""
    if not isinstance(ranges, dict):
        raise InputError(f"tuning ranges must map {', '.join(PARAMETERS)} to [low, high], not {ranges!r}")
    unknown = sorted(set(ranges) - set(PARAMETERS) - set(COMPONENT_RANGES))
    if unknown:
        raise InputError(
            f"unknown tuning range {unknown[0]!r} (expected {', '.join(PARAMETERS + tuple(COMPONENT_RANGES))})"
        )
    checked = {}
    for name in PARAMETERS:
        if name not in ranges:
            raise InputError(f"tuning range {name!r} is missing")
        bounds = ranges[name]
        if not isinstance(bounds, (list, tuple)) or len(bounds) != 2:
            raise InputError(f"tuning range {name} must be [low, high], not {bounds!r}")
        low, high = bounds
        if (
            not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in (low, high))
            or low >= high
        ):
            raise InputError(f"tuning range {name} must be two finite numbers low < high, not {bounds!r}")
        checked[name] = (low, high)
    if checked["pop_size"][0] < MIN_POPULATION or any(not float(v).is_integer() for v in checked["pop_size"]):
        raise InputError(f"tuning range pop_size must be integers >= {MIN_POPULATION}, not {list(checked['pop_size'])}")
    for name, (lo, hi) in (("cr", (0, 1)), ("mp", (0, 1)), ("mu", (0, 1))):
        if checked[name][0] < lo or checked[name][1] > hi:
            raise InputError(f"tuning range {name} must lie in [{lo}, {hi}], not {list(checked[name])}")
    return checked


def component_ranges(ranges: dict) -> dict[str, tuple]:
    """The flyover components' ranges: params.yaml's where given, else COMPONENT_RANGES; each
    within what solvers.emo.components accepts."""
    from flyover.solvers.emo.components import PARAMETERS as COMPONENT_PARAMETERS

    checked = {}
    for name, fallback in COMPONENT_RANGES.items():
        bounds = ranges.get(name, fallback)
        if (
            not isinstance(bounds, (list, tuple))
            or len(bounds) != 2
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in bounds)
            or bounds[0] >= bounds[1]
        ):
            raise InputError(f"tuning range {name} must be two finite numbers low < high, not {bounds!r}")
        _, _, kind, (low, high) = COMPONENT_PARAMETERS[name]
        if bounds[0] < low or bounds[1] > high or (kind is int and any(not float(v).is_integer() for v in bounds)):
            raise InputError(
                f"tuning range {name} must be {'integers' if kind is int else 'numbers'} "
                f"in [{low}, {high}], not {list(bounds)}"
            )
        checked[name] = (kind(bounds[0]), kind(bounds[1]))
    return checked


def check_trial_budget(evaluations, ranges: dict) -> None:
    """A trial's budget must cover the largest population of the space's pop_size range."""
    largest = check_ranges(ranges)["pop_size"][1]
    if evaluations < largest:
        raise InputError(
            f"evaluations ({evaluations}) must cover the largest population of the space ({largest}); "
            "raise the evaluations or lower the pop_size range"
        )


# ---- spaces -------------------------------------------------------------------------------------


def config_space(algorithm: str, ranges: dict, mode: str = "three", seed: int = 0, operators: str = ORIGINAL):
    """The ConfigurationSpace of ``algorithm`` over ``ranges``, defaulting to SPEC §6's values
    (an operator set whose components are tuned: the components too, defaulting to the set's).
    The space carries its operator set (``meta["operators"]``) for :func:`to_run_values`."""
    from ConfigSpace import Categorical, ConfigurationSpace, EqualsCondition, Float, Integer

    check_algorithm(algorithm, mode)
    entry = operator_set(operators)
    bounds = check_ranges(ranges)
    default = default_values(algorithm, mode)
    for name in ("pop_size", "cr", "mp"):
        _check_value(name, default[name], bounds[name], what="default")
    mu_rule = PER_LENGTH if default["mu"] is None else FIXED
    mu_start = FIXED_MU_START if default["mu"] is None else default["mu"]
    mu_start = min(max(mu_start, bounds["mu"][0]), bounds["mu"][1])
    name = f"{algorithm}-{mode}" if entry.original else f"{algorithm}-{mode}-{operators}"
    space = ConfigurationSpace(name=name, seed=seed, meta={"operators": operators})
    mu = Float("mu", bounds["mu"], default=mu_start)
    rule = Categorical("mu_rule", [PER_LENGTH, FIXED], default=mu_rule)
    space.add(
        [
            Integer(
                "pop_size", (int(bounds["pop_size"][0]), int(bounds["pop_size"][1])), default=int(default["pop_size"])
            ),
            Float("cr", bounds["cr"], default=float(default["cr"])),
            Float("mp", bounds["mp"], default=float(default["mp"])),
            rule,
            mu,
            EqualsCondition(mu, rule, FIXED),
        ]
    )
    if entry.tuned_components:
        _add_components(space, component_ranges(ranges), rule, entry.components)
    return space


def _add_components(space, ranges: dict, mu_rule, chosen: dict) -> None:
    """The categorical components and their conditional parameters (see the module's doc)."""
    from ConfigSpace import Categorical, Float, InCondition, Integer

    from flyover.solvers.emo.components import COMPONENTS
    from flyover.solvers.emo.components import PARAMETERS as COMPONENT_PARAMETERS

    slots = {slot: Categorical(slot, list(choices), default=chosen[slot]) for slot, choices in COMPONENTS.items()}
    space.add(list(slots.values()))
    for name, (default, (slot, owners), kind, _) in COMPONENT_PARAMETERS.items():
        low, high = ranges[name]
        start = min(max(default, low), high)
        hyperparameter = (
            Integer(name, (int(low), int(high)), default=int(start))
            if kind is int
            else Float(name, (float(low), float(high)), default=float(start))
        )
        space.add([hyperparameter, InCondition(hyperparameter, slots[slot], list(owners))])
    with_levels = [m for m in COMPONENTS["mutation"] if "levels" in m.split("+")]
    space.add(InCondition(mu_rule, slots["mutation"], with_levels))


def check_algorithm(name: str, mode: str = THREE) -> None:
    algorithm(name)
    check_mode(mode)


def default_values(algorithm: str, mode: str = "three") -> dict:
    """SPEC §6's default configuration as a RunConfig-shaped dict."""
    from flyover.solvers.emo.config import default_config

    return run_config_dict(default_config(algorithm, mode=mode))


def run_config_dict(run_config) -> dict:
    return {
        "algorithm": run_config.algorithm,
        "pop_size": int(run_config.pop_size),
        "cr": float(run_config.cr),
        "mp": float(run_config.mp),
        "mu": None if run_config.mu is None else float(run_config.mu),
        "mode": run_config.mode,
    }


# ---- conversions --------------------------------------------------------------------------------


def to_run_values(config, algorithm: str, mode: str = "three") -> dict:
    """A configuration of the space as RunConfig keyword arguments, with the space's operator set;
    a configuration with components runs them (its inactive parameters absent). A plain dict is
    a configuration of the paper's space unless it names its set (``"operators"``)."""
    from flyover.solvers.emo.components import PARAMETERS as COMPONENT_PARAMETERS

    values = dict(config)
    fixed = values.get("mu_rule", PER_LENGTH) == FIXED
    run = {
        "algorithm": algorithm,
        "pop_size": int(values["pop_size"]),
        "cr": float(values["cr"]),
        "mp": float(values["mp"]),
        "mu": float(values["mu"]) if fixed else None,
        "mode": mode,
    }
    operators = space_operators(config)
    if not operator_set(operators).original:
        run["operators"] = operators
    if "init" in values:
        run.update(init=values["init"], mutation=values["mutation"], crossover=values["crossover"])
        run.update(
            {
                name: COMPONENT_PARAMETERS[name][2](values[name])
                for name in COMPONENT_PARAMETERS
                if values.get(name) is not None
            }
        )
    return run


def space_operators(config) -> str:
    """The operator set of a configuration: its space's (``config_space``), or a dict's own."""
    space = getattr(config, "config_space", None)
    meta = getattr(space, "meta", None) or {}
    return meta.get("operators") or dict(config).get("operators", ORIGINAL)


def from_run_values(space, values: dict):
    """The space's Configuration for RunConfig-shaped ``values``; one-line InputError when any value
    lies outside the space (e.g. ``cr = 1.3``)."""
    from ConfigSpace import Configuration

    for name in ("pop_size", "cr", "mp"):
        if name not in values:
            raise InputError(f"configuration lacks {name}")
        _check_value(name, values[name], _bounds(space, name))
    items = {name: values[name] for name in ("pop_size", "cr", "mp")}
    levels_mutation = True
    if values.get("init") is not None and "init" in space:
        from flyover.solvers.emo.components import active_parameters

        components = {slot: values[slot] for slot in ("init", "mutation", "crossover")}
        items.update(components)
        items.update({name: values[name] for name in active_parameters(components)})
        levels_mutation = "levels" in components["mutation"].split("+")
    if not levels_mutation:
        pass
    elif values.get("mu") is None:
        items["mu_rule"] = PER_LENGTH
    else:
        _check_value("mu", values["mu"], _bounds(space, "mu"))
        items.update(mu_rule=FIXED, mu=float(values["mu"]))
    items["pop_size"] = int(items["pop_size"])
    try:
        return Configuration(space, values=items)
    except Exception as error:  # ConfigSpace's messages span lines: keep the first
        raise InputError(f"invalid configuration: {str(error).splitlines()[0]}") from None


def _bounds(space, name: str) -> tuple:
    hyperparameter = space[name]
    return hyperparameter.lower, hyperparameter.upper


def _check_value(name: str, value, bounds: tuple, what: str = "configuration") -> None:
    low, high = bounds
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InputError(f"{what} value {name} = {value!r} is not a number")
    if name == "pop_size" and not float(value).is_integer():
        raise InputError(f"{what} value pop_size = {value!r} is not an integer")
    if not low <= value <= high:
        raise InputError(f"{what} value {name} = {value!r} is outside [{low}, {high}]")
