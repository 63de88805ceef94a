"""What the operators did in a run, counted where it happens.

The paper's operators count into the named fields (the front file's ``"counters"`` as before);
the flyover operators add their own counts to ``extra`` (absent from a paper run's file, where
they are all 0): among them ``relaxed_edges``, the state-graph edges their searches relaxed, the
work that function evaluations do not count."""

from __future__ import annotations

from dataclasses import dataclass, field, fields


@dataclass
class Counters:
    walks: int = 0  # random walks started (sampling)
    dead_end_walks: int = 0  # walks that got stuck before the goal and were walked again
    crossovers: int = 0  # children built by crossover (CR passed)
    crossover_shift_one: int = 0  # children whose cut moved right in one parent
    crossover_shift_both: int = 0  # children whose cut moved right in both parents
    crossover_failed: int = 0  # no join found: the child is a copy of its head parent
    mutated_offspring: int = 0
    mutated_genes: int = 0
    extra: dict = field(default_factory=dict)  # the flyover operators' counts, by name

    def add(self, name: str, count: int = 1) -> None:
        self.extra[name] = self.extra.get(name, 0) + int(count)

    def as_dict(self) -> dict:
        named = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "extra"}
        return dict(named, **dict(sorted(self.extra.items())))
