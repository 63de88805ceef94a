"""A flight path (SPEC §2) and its JSON form ``{"cells": [[row, col], ...], "levels": [...]}``, 1-based."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from flyover.core.errors import InputError
from flyover.instances.model import Instance


@dataclass(frozen=True, eq=False)
class FlightPath:
    """Cells (0-based ids) and the level (0-based) the drone holds on arriving at each."""

    cells: np.ndarray
    levels: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "cells", np.asarray(self.cells, dtype=np.int64))
        object.__setattr__(self, "levels", np.asarray(self.levels, dtype=np.int64))

    def __len__(self):
        return len(self.cells)

    def __eq__(self, other):
        return (
            isinstance(other, FlightPath)
            and np.array_equal(self.cells, other.cells)
            and np.array_equal(self.levels, other.levels)
        )

    def to_json(self, instance: Instance) -> dict:
        rows, cols = instance.row_col(self.cells)
        return {
            "cells": [[int(r) + 1, int(c) + 1] for r, c in zip(rows, cols)],
            "levels": [int(k) + 1 for k in self.levels],
        }


def flatten(paths) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Concatenate paths into (cells, levels, offsets) with path i at offsets[i]:offsets[i+1]."""
    lengths = np.fromiter((len(p) for p in paths), dtype=np.int64, count=len(paths))
    offsets = np.zeros(len(paths) + 1, dtype=np.int64)
    np.cumsum(lengths, out=offsets[1:])
    if not paths:
        return np.zeros(0, np.int64), np.zeros(0, np.int64), offsets
    return (np.concatenate([p.cells for p in paths]), np.concatenate([p.levels for p in paths]), offsets)


# -- JSON -----------------------------------------------------------------------------------

# 1-based numbers a path may hold: one less must still fit a 64-bit integer.
_INT_RANGE = (-(2**63) + 1, 2**63 - 1)


def _int_list(value, what: str) -> list[int]:
    if not isinstance(value, list) or not all(isinstance(v, int) and not isinstance(v, bool) for v in value):
        raise InputError(f"{what} must be a list of whole numbers")
    low, high = _INT_RANGE
    for v in value:
        if not low <= v <= high:
            raise InputError(f"{what} holds {v}, outside the 64-bit integer range")
    return value


def path_from_json(obj, instance: Instance, what: str = "path") -> tuple[FlightPath | None, list[str]]:
    """Parse one JSON path. Malformed JSON raises InputError; a well-formed path whose cells lie
    outside the grid is returned as (None, [violations])."""
    if not isinstance(obj, dict) or "cells" not in obj or "levels" not in obj:
        raise InputError(f'{what} must be an object with "cells" and "levels"')
    cells, levels = obj["cells"], obj["levels"]
    if not isinstance(cells, list) or not all(isinstance(rc, list) and len(rc) == 2 for rc in cells):
        raise InputError(f'{what}: "cells" must be a list of [row, col] pairs')
    flat = _int_list([v for rc in cells for v in rc], f'{what}: "cells"')
    levels = _int_list(levels, f'{what}: "levels"')
    rows_cols = np.array(flat, dtype=np.int64).reshape(-1, 2) - 1
    rows, cols = instance.shape
    outside = [
        f"cell {t} ({r + 1}, {c + 1}) is outside the {rows}x{cols} grid"
        for t, (r, c) in enumerate(rows_cols)
        if not (0 <= r < rows and 0 <= c < cols)
    ]
    if outside:
        return None, outside
    return FlightPath(instance.cell(rows_cols[:, 0], rows_cols[:, 1]), np.array(levels, dtype=np.int64) - 1), []


def read_paths(file, instance: Instance) -> list[tuple[FlightPath | None, list[str]]]:
    """Read a path file: one path, or a front ``{"solutions": [path, ...], ...}``."""
    file = Path(file)
    try:
        obj = json.loads(file.read_text())
    except FileNotFoundError:
        raise InputError("no such file", str(file)) from None
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(f"cannot read: {error}", str(file)) from None
    except json.JSONDecodeError as error:
        raise InputError(f"not valid JSON ({error.msg} at line {error.lineno})", str(file)) from None
    except RecursionError:
        raise InputError("not a JSON file (nested too deeply)", str(file)) from None
    try:
        if isinstance(obj, dict) and "solutions" in obj:
            if not isinstance(obj["solutions"], list):
                raise InputError('"solutions" must be a list of paths')
            return [path_from_json(p, instance, f"solution {i}") for i, p in enumerate(obj["solutions"])]
        return [path_from_json(obj, instance)]
    except InputError as error:
        raise error.at(file) from None
