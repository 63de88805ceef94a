"""Seeds of the honest protocol: the seeds a tuning sees never appear in the study's evaluation runs.

The two streams live in disjoint ranges of numpy's 32-bit seed space: evaluation seeds count up from
0 (run i of a study uses seed i), tuning seeds count up from ``TUNING_BASE`` = 2**31. As long as a
study makes fewer than 2**31 runs per variant, no seed can be in both.
"""

from __future__ import annotations

from flyover.errors import InputError

TUNING_BASE = 2**31
EVALUATION_BASE = 0
STREAM_SIZE = 2**31


def _stream(base: int, n: int, what: str) -> list[int]:
    if not 0 <= n <= STREAM_SIZE:
        raise InputError(f"the number of {what} seeds must be in 0..{STREAM_SIZE}, not {n}")
    return list(range(base, base + n))


def tuning_seeds(n: int) -> list[int]:
    """The first ``n`` seeds reserved for tuning runs."""
    return _stream(TUNING_BASE, n, "tuning")


def evaluation_seeds(k: int) -> list[int]:
    """The first ``k`` seeds reserved for the study's evaluation runs (never used while tuning)."""
    return _stream(EVALUATION_BASE, k, "evaluation")


def is_tuning_seed(seed: int) -> bool:
    return TUNING_BASE <= seed < TUNING_BASE + STREAM_SIZE


def is_evaluation_seed(seed: int) -> bool:
    return EVALUATION_BASE <= seed < EVALUATION_BASE + STREAM_SIZE
