"""The study's variants: each algorithm runs tuned and with its defaults, with each operator set.

The paper's operators keep the paper's names (``tuned``, ``default``: their run files, keys and
columns are what they were before operator sets existed); another set's variants are prefixed
with its name (``flyover_tuned``, ``flyover_default``). Imports nothing, so any layer above the
solvers may read it.
"""

from __future__ import annotations

PAPER = "paper"
KINDS = ("tuned", "default")
LABELS = {
    "tuned": "tuned",
    "default": "default",
    "flyover_tuned": "flyover, tuned",
    "flyover_default": "flyover, default",
}


def variant(operators: str, kind: str) -> str:
    """The variant name of ``kind`` (tuned or default) with the operator set ``operators``."""
    return kind if operators == PAPER else f"{operators}_{kind}"


def variants(operator_sets) -> tuple[str, ...]:
    """Every variant of the operator sets, each set's tuned then default."""
    return tuple(variant(o, kind) for o in operator_sets for kind in KINDS)


def operators_of(name: str) -> str:
    """The operator set a variant name belongs to."""
    return PAPER if name in KINDS else name.rsplit("_", 1)[0]


def kind_of(name: str) -> str:
    return name.rsplit("_", 1)[-1]


def label(name: str) -> str:
    return LABELS.get(name, name.replace("_", ", "))
