"""The study's variants: an operator set (``solvers.emo.components.REGISTRY``) with a source of
its configuration, tuned by a configurator or the algorithm's default.

A variant's name, label, Table I block, plot column and file names are derived here and nowhere
else. The paper's set keeps the names it had before operator sets existed (``tuned``,
``default``; ``GROUP.json``), so its run files, cache keys and published columns stay valid;
another set's names are prefixed with its own (``flyover_tuned``, ``GROUP.flyover.json``).
A new configurator is one entry of ``SOURCES`` (its variants ``random``, ``flyover_random``).
"""

from __future__ import annotations

from dataclasses import dataclass

from flyover.solvers.emo.components import REGISTRY, OperatorSet, operator_set
from flyover.tuning.configurators import TABLE as CONFIGURATOR_TABLE


@dataclass(frozen=True)
class Source:
    """Where a variant's configuration comes from."""

    name: str  # as the tuning's files name it (the original configurator's name is left out)
    suffix: str  # the variant name's part
    label: str
    configurator: bool  # tuned by a configurator (else: the algorithm's default)
    original: bool = False  # SMAC3's: its tunings' files and keys predate configurators


# a source per configurator of tuning.configurators (SMAC3's first), and the algorithm's default
TUNED = [
    Source(entry.name, entry.suffix, entry.label, configurator=True, original=entry.original)
    for entry in sorted(CONFIGURATOR_TABLE.values(), key=lambda entry: not entry.original)
]
MAC = TUNED[0]  # SMAC3's: the study's tuned variants
DEFAULT = Source("default", "default", "default", configurator=False)
SOURCES = (MAC, DEFAULT, *TUNED[1:])
CONFIGURATORS = tuple(s.name for s in SOURCES if s.configurator)
KINDS = (MAC.suffix, DEFAULT.suffix)  # each set's tuned then default: Table II's pair
ORIGINAL_BLOCKS = {"tuned": "Algorithms + tuning", "default": "Algorithms (default)"}  # the paper's Table I


def source(name: str) -> Source:
    """The source called ``name`` (a configurator: mac, random; or default)."""
    for candidate in SOURCES:
        if candidate.name == name:
            return candidate
    raise ValueError(f"no configuration source is called {name!r}")


def sources(configurators=(MAC.name,)) -> tuple[Source, ...]:
    """The sources of a study tuned by ``configurators``: SMAC3's and the default first (the
    variants that predate configurators), then each other configurator in ``SOURCES`` order."""
    wanted = set(configurators) | {MAC.name, DEFAULT.name}
    return tuple(s for s in SOURCES if s.name in wanted)


@dataclass(frozen=True)
class Variant:
    operators: OperatorSet
    source: Source

    @property
    def name(self) -> str:
        return self.source.suffix if self.operators.original else f"{self.operators.name}_{self.source.suffix}"

    @property
    def tuned(self) -> bool:
        return self.source.configurator

    @property
    def label(self) -> str:
        return self.source.label if self.operators.original else f"{self.operators.name}, {self.source.label}"

    @property
    def block_label(self) -> str:
        """The heading of its block of columns in Table I."""
        if self.operators.original and self.source.suffix in ORIGINAL_BLOCKS:
            return ORIGINAL_BLOCKS[self.source.suffix]
        what = "Algorithms" if self.operators.original else f"{self.operators.label} operators"
        if not self.tuned:
            return f"{what} (default)"
        return f"{what} + tuning" + ("" if self.source.original else f" ({self.source.name} configurator)")

    def column(self, algorithm: str) -> str:
        """Its column in results/plots/convergence.csv, dvc.yaml's plots and metrics.json's Table I."""
        return f"{algorithm}_{self.name}"

    def run_file(self, seed: int) -> str:
        return f"{self.name}-s{seed}.json"

    def box_file(self, group: str, key: str) -> str:
        """The tuning box its configurators' tunings share (``GROUP-box-KEY.json``,
        ``GROUP-flyover-box-KEY.json``): the configurator is not part of its name."""
        parts = [group] if self.operators.original else [group, self.operators.name]
        return "-".join([*parts, "box", key]) + ".json"

    def tuning_parts(self, group: str) -> list[str]:
        """The name parts of its tuning's files: the training set, then the set and configurator
        unless they are the original ones."""
        parts = [group] if self.operators.original else [group, self.operators.name]
        return parts if self.source.original else [*parts, self.source.name]

    def tuned_file(self, group: str) -> str:
        """The tuning stage's output for one training set (``GROUP.json``, ``GROUP.flyover.json``)."""
        return ".".join(self.tuning_parts(group)) + ".json"

    def run_folder(self, group: str, key: str) -> str:
        """The tuning's run folder (``GROUP-KEY``, ``GROUP-flyover-KEY``)."""
        return "-".join([*self.tuning_parts(group), key])


def of(operators: str, kind: str) -> Variant:
    """The variant of the operator set ``operators`` whose name part is ``kind`` (tuned, default)."""
    return Variant(operator_set(operators), next(s for s in SOURCES if s.suffix == kind))


def tuned(operators: str) -> Variant:
    return Variant(operator_set(operators), MAC)


def default(operators: str) -> Variant:
    return Variant(operator_set(operators), DEFAULT)


def of_sets(operator_sets, configurators=(MAC.name,)) -> tuple[Variant, ...]:
    """Every variant of the operator sets tuned by ``configurators``: each set's tuned, default,
    then its other configurators' variants."""
    return tuple(Variant(operator_set(o), s) for o in operator_sets for s in sources(configurators))


def tuned_by(operator_sets, configurators=(MAC.name,)) -> tuple[Variant, ...]:
    """The variants a tuning makes: each operator set with each configurator."""
    return tuple(v for v in of_sets(operator_sets, configurators) if v.tuned)


def named(name: str) -> Variant:
    """The variant called ``name`` (of any registered operator set and source)."""
    for variant in of_sets(REGISTRY, CONFIGURATORS):
        if variant.name == name:
            return variant
    raise ValueError(f"no variant is called {name!r}")


def variant(operators: str, kind: str) -> str:
    """The variant name of ``kind`` (tuned or default) with the operator set ``operators``."""
    return of(operators, kind).name


def variants(operator_sets, configurators=(MAC.name,)) -> tuple[str, ...]:
    """Every variant name of the operator sets, each set's tuned then default (then the others)."""
    return tuple(v.name for v in of_sets(operator_sets, configurators))


def label(name: str) -> str:
    return named(name).label


LABELS = {v.name: v.label for v in of_sets(REGISTRY, CONFIGURATORS)}  # every variant name -> its label
