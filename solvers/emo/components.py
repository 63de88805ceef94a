"""The operator sets and their components, as a run's configuration names them.

``paper`` is the paper's set (walk, levels, shift); ``flyover`` is ours (seeded, reroute+altitude,
relink). A run may also set single components; its ``"config"`` records every component and
parameter used. The parameters exist only with their component (``bias`` with guided or seeded
initialisation, ``seed_share`` with seeded, ``segment`` and ``window`` with reroute, ``share``
with a two-kind mutation, ``mu`` with levels)."""

from __future__ import annotations

from dataclasses import dataclass

from flyover.core.errors import InputError

INITS = ("walk", "guided", "seeded")
MUTATIONS = ("levels", "reroute", "altitude", "reroute+altitude", "reroute+levels", "altitude+levels")
CROSSOVERS = ("shift", "relink")
COMPONENTS = {"init": INITS, "mutation": MUTATIONS, "crossover": CROSSOVERS}


@dataclass(frozen=True)
class OperatorSet:
    """One operator set of the study: its components, whether a tuning searches them too (else
    only pop_size, CR, MP and mu), the report's label, and its CPU per evaluation against the
    paper's set on an n x n grid, ``factor * (n / 50) ** exponent`` (the plan's estimate)."""

    name: str
    components: dict  # slot -> component (solvers.emo.components.COMPONENTS)
    tuned_components: bool
    label: str
    # the paper's set: its variants, files, cache keys and columns keep the names they had before
    # operator sets existed, so published numbers and finished runs stay valid
    original: bool = False
    cpu: tuple[float, float] = (1.0, 0.0)


PAPER, FLYOVER = "paper", "flyover"
REGISTRY = {
    PAPER: OperatorSet(
        PAPER, {"init": "walk", "mutation": "levels", "crossover": "shift"}, False, "Paper", original=True
    ),
    # CPU against a paper run: benchmarks/bench_run_cost.py, docs/emo.md ("One run's CPU")
    FLYOVER: OperatorSet(
        FLYOVER,
        {"init": "seeded", "mutation": "reroute+altitude", "crossover": "relink"},
        True,
        "Flyover",
        cpu=(1.73, 0.08),
    ),
}
OPERATOR_SETS = tuple(REGISTRY)
ORIGINAL = next(name for name, entry in REGISTRY.items() if entry.original)
SETS = {name: entry.components for name, entry in REGISTRY.items()}


def operator_set(name) -> OperatorSet:
    """The registry's entry ``name``; a one-line InputError for any other name."""
    if not isinstance(name, str) or name not in REGISTRY:
        raise InputError(f"unknown operator set {name!r} (choose from {', '.join(OPERATOR_SETS)})")
    return REGISTRY[name]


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
    chosen = dict(operator_set(operators).components)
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
