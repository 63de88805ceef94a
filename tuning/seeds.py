"""Seeds of the honest protocol: the seeds a tuning sees never appear in the study's evaluation runs.

Three streams live in disjoint ranges of numpy's 32-bit seed space: evaluation seeds count up from
0 (run i of a study uses seed i), tuning seeds count up from ``TUNING_BASE`` = 2**31, and the pilot
seeds of the tuning box (the default configuration's runs made before the first trial,
``tuning.box``) count up from ``PILOT_BASE`` = 2**31 + 2**30. As long as a study makes fewer than
2**30 runs of a kind per variant, no seed can be in two streams.

SMAC3's own seed (which configurations it samples, how its forest and ParEGO draw) is another
thing: :func:`smac_seed` derives it from what the tuning is, so two different tunings never share
it unless the caller gives one.
"""

from __future__ import annotations

import hashlib
import json

from flyover.core.errors import InputError

EVALUATION_BASE = 0
TUNING_BASE = 2**31
PILOT_BASE = 2**31 + 2**30
STREAM_SIZE = 2**30  # the smallest stream's size (tuning and pilot); evaluation holds 2**31
_SIZES = {"evaluation": 2**31, "tuning": 2**30, "pilot": 2**30}
_BASES = {"evaluation": EVALUATION_BASE, "tuning": TUNING_BASE, "pilot": PILOT_BASE}
SMAC_SEED_RANGE = 2**31  # SMAC3 hands its seed to numpy's legacy RandomState (below 2**32)


def _stream(what: str, n: int) -> list[int]:
    size = _SIZES[what]
    if not 0 <= n <= size:
        raise InputError(f"the number of {what} seeds must be in 0..{size}, not {n}")
    return list(range(_BASES[what], _BASES[what] + n))


def _within(what: str, seed: int) -> bool:
    return _BASES[what] <= seed < _BASES[what] + _SIZES[what]


def tuning_seeds(n: int) -> list[int]:
    """The first ``n`` seeds reserved for tuning runs."""
    return _stream("tuning", n)


def evaluation_seeds(k: int) -> list[int]:
    """The first ``k`` seeds reserved for the study's evaluation runs (never used while tuning)."""
    return _stream("evaluation", k)


def pilot_seeds(n: int) -> list[int]:
    """The first ``n`` seeds reserved for the pilot runs that fix a tuning box (never a tuning or
    an evaluation seed)."""
    return _stream("pilot", n)


def is_tuning_seed(seed: int) -> bool:
    return _within("tuning", seed)


def is_evaluation_seed(seed: int) -> bool:
    return _within("evaluation", seed)


def is_pilot_seed(seed: int) -> bool:
    return _within("pilot", seed)


def smac_seed(algorithm: str, operators: str, instances, configurator: str, tag: str = "") -> int:
    """SMAC3's seed of a tuning, derived from what the tuning is: the algorithm, the operator set,
    the training instances (their names, in any order), the configurator and the caller's ``tag``
    (e.g. the study's profile). A SHA-256 of those fields, so different tunings get unrelated seeds
    on every machine; in [0, 2**31)."""
    text = json.dumps(
        {
            "algorithm": algorithm,
            "operators": operators,
            "instances": sorted(str(i) for i in instances),
            "configurator": configurator,
            "tag": tag,
        },
        sort_keys=True,
    )
    return int.from_bytes(hashlib.sha256(text.encode()).digest()[:8], "big") % SMAC_SEED_RANGE
