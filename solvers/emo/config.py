"""A run's configuration: the algorithm, its population, rates and mode, and the operator set
with its components (:mod:`flyover.solvers.emo.components`), checked whole by ``validate``.

It imports no pymoo: the tuning space, the params check and the pipeline read configurations
without loading the algorithms (:mod:`flyover.solvers.emo.run` runs one)."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any, TypedDict, cast

import numpy as np

from flyover.core.errors import InputError
from flyover.core.records import Fields
from flyover.solvers.emo.components import COMPONENTS, PAPER, SETS, resolve
from flyover.solvers.emo.components import PARAMETERS as COMPONENT_PARAMETERS
from flyover.solvers.emo.table import MIN_POPULATION, THREE, check_mode
from flyover.solvers.emo.table import algorithm as table_entry


@dataclass(frozen=True)
class RunConfig:
    algorithm: str = "nsga2"
    pop_size: int = 100
    cr: float = 0.9
    mp: float = 1.0
    mu: float | None = None  # None: 1 / (number of cells of the path)
    mode: str = THREE
    # the operator set and its components (solvers.emo.components); None: the set's own
    operators: str = PAPER
    init: str | None = None
    mutation: str | None = None
    crossover: str | None = None
    bias: float | None = None
    seed_share: float | None = None
    segment: int | None = None
    window: int | None = None
    share: float | None = None

    def validate(self) -> RunConfig:
        table_entry(self.algorithm)
        check_mode(self.mode)
        whole = isinstance(self.pop_size, (int, np.integer)) and not isinstance(self.pop_size, bool)
        if not whole or self.pop_size < MIN_POPULATION:
            raise InputError(f"population size must be a whole number >= {MIN_POPULATION}, got {self.pop_size}")
        for name in ("cr", "mp") + (("mu",) if self.mu is not None else ()):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not 0.0 <= value <= 1.0:
                raise InputError(f"{name.upper() if name != 'mu' else 'mu'} must lie in [0, 1], got {value}")
        self.components()
        return self

    def components(self) -> tuple[dict, dict]:
        """The resolved components and their active parameters (see solvers.emo.components)."""
        return resolve(
            self.operators,
            {slot: getattr(self, slot) for slot in COMPONENTS},
            {name: getattr(self, name) for name in COMPONENT_PARAMETERS},
        )

    @property
    def is_paper(self) -> bool:
        chosen, values = self.components()
        return chosen == SETS[PAPER] and not values

    def to_json(self) -> RunConfigJSON:
        """Every parameter used; a run of the paper's operators writes the six fields it always
        wrote (so its files are unchanged), any other run also its set, components and their
        active parameters."""
        core = {name: getattr(self, name) for name in ("algorithm", "pop_size", "cr", "mp", "mu", "mode")}
        if self.is_paper:
            return RunConfigJSON(**core)  # type: ignore[typeddict-item]  # (the names are RunConfig's)
        chosen, values = self.components()
        return RunConfigJSON(**core, operators=self.operators, **chosen, **values)  # type: ignore[typeddict-item]


class RunConfigJSON(TypedDict, total=False):
    """A run's configuration as the files hold it (:meth:`RunConfig.to_json`; RunConfig's fields)."""

    algorithm: str
    pop_size: int
    cr: float
    mp: float
    mu: float | None
    mode: str
    operators: str
    init: str | None
    mutation: str | None
    crossover: str | None
    bias: float | None
    seed_share: float | None
    segment: int | None
    window: int | None
    share: float | None


FIELDS = tuple(f.name for f in fields(RunConfig))
assert set(RunConfigJSON.__annotations__) == set(FIELDS)  # one list of the fields


def default_config(algorithm: str, mode: str = THREE, operators: str = PAPER) -> RunConfig:
    """SPEC §6's configuration of ``algorithm``, from the algorithm table, with the operator set
    ``operators`` (its components' defaults)."""
    return RunConfig(algorithm, **table_entry(algorithm).defaults, mode=mode, operators=operators).validate()


def run_config(record: Fields, name: str, default: Any = ...) -> Any:
    """A run's configuration in a record (RunConfig's fields, by name; ``RunConfig.validate``
    checks the values when the run is made): ``default`` when missing, one line naming the field
    when it is no object or holds a name that is no field of a configuration."""
    value = record.get(name, default)
    if value is None and default is None:
        return None
    if not isinstance(value, dict):
        record.fail(f"must be an object, got {value!r}", name)
    unknown = sorted(set(value) - set(FIELDS))
    if unknown:
        record.fail(f"{unknown[0]!r} is not a field of a run's configuration", name)
    return cast(RunConfigJSON, value)
