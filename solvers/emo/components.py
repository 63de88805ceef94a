"""The operator sets and their components, as a run's configuration names them.

``paper`` is the paper's set (walk, levels, shift); ``flyover`` is ours (seeded, reroute+altitude,
relink). A run may also set single components; its ``"config"`` records every component and
parameter used. The parameters exist only with their component (``bias`` with guided or seeded
initialisation, ``seed_share`` with seeded, ``segment`` and ``window`` with reroute, ``share``
with a two-kind mutation, ``mu`` with levels)."""

from __future__ import annotations

from flyover.errors import InputError

PAPER, FLYOVER = "paper", "flyover"
OPERATOR_SETS = (PAPER, FLYOVER)
INITS = ("walk", "guided", "seeded")
MUTATIONS = ("levels", "reroute", "altitude", "reroute+altitude", "reroute+levels", "altitude+levels")
CROSSOVERS = ("shift", "relink")
COMPONENTS = {"init": INITS, "mutation": MUTATIONS, "crossover": CROSSOVERS}

SETS = {
    PAPER: {"init": "walk", "mutation": "levels", "crossover": "shift"},
    FLYOVER: {"init": "seeded", "mutation": "reroute+altitude", "crossover": "relink"},
}
# component parameters: name -> (default, the components it belongs to, kind, allowed range)
PARAMETERS = {
    "bias": (1.0, ("init", ("guided", "seeded")), float, (0.0, 10.0)),
    "seed_share": (0.4, ("init", ("seeded",)), float, (0.0, 1.0)),
    "segment": (8, ("mutation", ("reroute", "reroute+altitude", "reroute+levels")), int, (2, 10_000)),
    "window": (2, ("mutation", ("reroute", "reroute+altitude", "reroute+levels")), int, (0, 10_000)),
    "share": (0.5, ("mutation", ("reroute+altitude", "reroute+levels", "altitude+levels")), float, (0.0, 1.0)),
}


def active_parameters(components: dict) -> list[str]:
    """The component parameters that exist for these components (``mu`` is the run's own)."""
    return [name for name, (_, (slot, owners), _, _) in PARAMETERS.items() if components[slot] in owners]


def uses_mu(components: dict) -> bool:
    return "levels" in components["mutation"].split("+")


def resolve(operators: str, components: dict, parameters: dict) -> tuple[dict, dict]:
    """The set's components overridden by ``components`` (None: the set's), and the active
    parameters with their defaults; one-line InputError for unknown names or a parameter given
    for a component not chosen."""
    if operators not in SETS:
        raise InputError(f"unknown operator set {operators!r} (choose from {', '.join(OPERATOR_SETS)})")
    chosen = dict(SETS[operators])
    for slot, value in components.items():
        if value is None:
            continue
        if value not in COMPONENTS[slot]:
            raise InputError(f"unknown {slot} {value!r} (choose from {', '.join(COMPONENTS[slot])})")
        chosen[slot] = value
    active = active_parameters(chosen)
    values = {}
    for name, value in parameters.items():
        if value is not None and name not in active:
            slot, owners = PARAMETERS[name][1]
            raise InputError(f"{name} applies only to {slot} {' or '.join(owners)}, not to {chosen[slot]}")
    for name in active:
        default, _, kind, (low, high) = PARAMETERS[name]
        value = parameters.get(name)
        value = default if value is None else value
        if (
            isinstance(value, bool)
            or not isinstance(value, (int, float))
            or (kind is int and value != int(value))
            or not low <= value <= high
        ):
            raise InputError(
                f"{name} must be {'a whole number' if kind is int else 'a number'} in [{low}, {high}], got {value}"
            )
        values[name] = kind(value)
    return chosen, values


def build_operators(chosen: dict, values: dict, cr: float, mp: float, mu):
    """(sampling, crossover, mutation) for resolved components."""
    from flyover.solvers.emo.operators import LevelMutation, RandomWalkSampling, ShiftCrossover
    from flyover.solvers.emo.search_operators import GuidedSampling, RelinkCrossover, SearchMutation, SeededSampling

    init = chosen["init"]
    sampling = (
        RandomWalkSampling()
        if init == "walk"
        else GuidedSampling(values["bias"])
        if init == "guided"
        else SeededSampling(values["seed_share"], values["bias"])
    )
    crossover = ShiftCrossover(cr) if chosen["crossover"] == "shift" else RelinkCrossover(cr)
    if chosen["mutation"] == "levels":
        mutation = LevelMutation(mp, mu)
    else:
        mutation = SearchMutation(
            mp,
            chosen["mutation"].split("+"),
            values.get("share", 1.0),
            values.get("segment", 2),
            values.get("window", 0),
            mu,
        )
    return sampling, crossover, mutation


def paper_algorithm(name: str, operators: str = PAPER, **params):
    """The pymoo algorithm ``name`` (nsga2, nsga3, spea2) with SPEC §6's defaults and the operator
    set ``operators``; ``params`` are any RunConfig fields (pop_size, cr, mp, mu, mode, init,
    mutation, crossover and the components' parameters). Pass it with a :class:`PathProblem` of
    the same mode to ``pymoo.optimize.minimize``."""
    from dataclasses import replace

    from flyover.solvers.emo.algorithms import build_algorithm
    from flyover.solvers.emo.run import default_config

    config = replace(default_config(name, params.get("mode", "three"), operators), **params).validate()
    return build_algorithm(config, 3 if config.mode == "three" else 2)
