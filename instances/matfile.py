"""Read and write the dataset's MATLAB v5 layout (SPEC §1) with scipy.io.

scipy.io is imported when a file is read or written, not with the package: it takes a third of a
second, which every command's ``--help`` would pay."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from flyover.core.errors import InputError
from flyover.core.io import atomic_path
from flyover.instances.limits import MAX_FIELD_VALUES, MAX_FILE_LEVELS, non_finite_objective
from flyover.instances.model import Instance

REQUIRED = (
    "size_mat",
    "Start",
    "Goal",
    "StartAltitude",
    "Vector_obs",
    "Maxallowed_Altitude",
    "risk_mat",
    "rho",
    "NonUsedIDX",
)


def load(path) -> Instance:
    """Load a ``.mat`` test case; any problem is an :class:`InputError` naming the file."""
    path = Path(path)
    try:
        fields = _read_fields(path)
        return _instance_from_fields(path.stem, fields)
    except InputError as error:
        raise error.at(path) from None


def save(instance: Instance, path, follow_links: bool = True) -> Path:
    """Write ``instance`` in the dataset's layout, atomically (no half-written file);
    ``follow_links=False`` replaces a symbolic link at ``path`` rather than its target."""
    import scipy.io

    path = Path(path)
    fields = _fields_from_instance(instance)
    with atomic_path(path, follow_links) as tmp:
        scipy.io.savemat(tmp, fields, do_compression=False, oned_as="row")
    return path


# -- reading --------------------------------------------------------------------------------


def _read_fields(path: Path) -> dict:
    if not path.exists():
        raise InputError("no such file")
    if path.is_dir():
        raise InputError("is a directory, not a MAT file")
    try:
        with open(path, "rb") as file:
            fields = _parse(file)
    except OSError as error:  # opening it: permission denied, a vanished file
        raise InputError(f"cannot read: {error.strerror or error}") from None
    missing = [name for name in REQUIRED if name not in fields]
    if missing:
        raise InputError(f"missing field {', '.join(missing)}")
    return fields


def _parse(file) -> dict:
    import scipy.io

    try:
        declared = scipy.io.whosmat(file)  # the variables' headers only (streamed when compressed)
        file.seek(0)
        _check_declared(declared)
        return scipy.io.loadmat(file, variable_names=REQUIRED)
    except InputError:
        raise
    except MemoryError:
        raise InputError("cannot read: not enough memory for the arrays it declares") from None
    except Exception:  # scipy raises several types for a file that is not MATLAB v5, or is cut short
        if file.tell() > 128:  # past the 128-byte header: a MATLAB file that ends too early
            raise InputError("cannot read: the file is cut short or damaged") from None
        raise InputError("is not a MATLAB v5 MAT file") from None


def _check_declared(declared) -> None:
    """Refuse a file whose headers declare more than the limits (``instances.limits``) from the
    headers alone, before any array is built or a compressed payload is inflated."""
    for name, shape, _ in declared:
        if name not in REQUIRED:
            continue  # not read
        count = math.prod(int(d) for d in shape)
        if count > MAX_FIELD_VALUES:
            raise InputError(
                f"field {name} declares {'x'.join(str(d) for d in shape[:4])} values: more than the "
                f"{MAX_FIELD_VALUES:,} a field may hold"
            )
        if name == "rho" and count > MAX_FILE_LEVELS:
            raise InputError(f"field rho declares {count:,} levels: at most {MAX_FILE_LEVELS:,} are supported")


# MATLAB classes by numpy kind, for the message when a field is not a plain numeric array.
_NOT_NUMERIC = {
    "U": "text (char)",
    "S": "text (char)",
    "O": "a cell array",
    "V": "a struct",
    "c": "complex",
    "b": "logical",
    "M": "a date",
    "m": "a duration",
}
# Integers beyond this cannot be held exactly once read as float64: refused rather than rounded.
_LARGEST_WHOLE = 2**53


def _numbers(fields: dict, name: str) -> np.ndarray:
    """Field ``name`` as a float64 array, refused (one line) unless it is a full real numeric
    array: MATLAB char, cell, struct, logical, complex and sparse fields are not numbers."""
    import scipy.sparse

    value = fields[name]
    if scipy.sparse.issparse(value):
        raise InputError(f"field {name} is a sparse matrix, expected a full numeric array")
    value = np.asarray(value)
    if value.dtype.kind not in "iuf":
        kind = _NOT_NUMERIC.get(value.dtype.kind, f"of type {value.dtype}")
        raise InputError(f"field {name} is {kind}, expected a numeric array")
    return value.astype(np.float64)


def _integers(fields: dict, name: str, count: int | None = None) -> np.ndarray:
    values = _numbers(fields, name).ravel()
    if count is not None and values.size != count:
        raise InputError(f"field {name} has {values.size} entries, expected {count}")
    if not np.all(np.isfinite(values)) or np.any(values != np.round(values)):
        raise InputError(f"field {name} must hold whole numbers")
    if np.any(np.abs(values) > _LARGEST_WHOLE):
        raise InputError(f"field {name} holds a number too large to be a count or an index")
    return values.astype(np.int64)


def _instance_from_fields(name: str, fields: dict) -> Instance:
    size = _integers(fields, "size_mat")
    if size.size not in (1, 2) or np.any(size < 1):
        shown = str(size[:4].tolist()) + (f" ({size.size} entries)" if size.size > 4 else "")
        raise InputError(f"field size_mat must be [rows cols] with positive entries, got {shown}")
    rows, cols = (int(size[0]), int(size[-1]))
    n = rows * cols
    start, goal = _integers(fields, "Start", 2), _integers(fields, "Goal", 2)
    risk = _numbers(fields, "risk_mat")
    rho = _numbers(fields, "rho").ravel()
    if risk.ndim != 2 or risk.shape != (n, rho.size):
        raise InputError(
            f"field risk_mat has shape {risk.shape}, expected ({n}, {rho.size}) (cells x levels, levels from rho)"
        )
    unused_idx = _integers(fields, "NonUsedIDX")
    if np.any((unused_idx < 1) | (unused_idx > n)):
        raise InputError(f"field NonUsedIDX holds a cell outside 1..{n}")
    unused = np.zeros(n, dtype=bool)
    unused[unused_idx - 1] = True
    problem = non_finite_objective(rho, n)
    if problem:
        raise InputError(problem)
    return Instance(
        name=name,
        shape=(rows, cols),
        obstacle=_integers(fields, "Vector_obs", n) - 1,
        ceiling=_integers(fields, "Maxallowed_Altitude", n) - 1,
        risk=risk,
        rho=rho,
        start=tuple(start - 1),
        goal=tuple(goal - 1),
        start_level=int(_integers(fields, "StartAltitude", 1)[0]) - 1,
        unused=unused,
    )


# -- writing --------------------------------------------------------------------------------


def _small_uint(values) -> np.ndarray:
    values = np.asarray(values)
    top = int(values.max()) if values.size else 0
    dtype = np.uint8 if top < 2**8 else np.uint16 if top < 2**16 else np.uint32
    return values.astype(dtype)


def _cell_array(lists) -> np.ndarray:
    out = np.empty((1, len(lists)), dtype=object)
    for i, cells in enumerate(lists):
        out[0, i] = _small_uint(np.array(cells, dtype=np.int64).reshape(1, -1) if cells else np.zeros((1, 0)))
    return out


def _fields_from_instance(inst: Instance) -> dict:
    rows, cols = inst.shape
    n = inst.n_cells
    cell_ids = np.arange(n)
    row, col = inst.row_col(cell_ids)
    correct = [[nxt + 1 for _, nxt in inst.neighbours(c)] for c in range(n)]
    ring = [(-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1)]
    all_eight = [
        [int(inst.cell(r + dr, c + dc)) + 1 for dr, dc in ring if 0 <= r + dr < rows and 0 <= c + dc < cols]
        for r, c in zip(row, col)
    ]
    return {
        "size_mat": _small_uint([[rows, cols]]),
        "Start": _small_uint([[inst.start[0] + 1, inst.start[1] + 1]]),
        "Goal": _small_uint([[inst.goal[0] + 1, inst.goal[1] + 1]]),
        "StartAltitude": _small_uint([[inst.start_level + 1]]),
        "Vector_obs": _small_uint(inst.obstacle.reshape(1, -1) + 1),
        "Maxallowed_Altitude": _small_uint(inst.ceiling.reshape(1, -1) + 1),
        "risk_mat": np.asarray(inst.risk, dtype=np.float64),
        "rho": inst.rho.reshape(1, -1),
        "matrix_occp": _small_uint((cell_ids + 1).reshape((rows, cols), order="F")),
        "x_coord": _small_uint(row.reshape(1, -1) + 1),
        "y_coord": _small_uint(col.reshape(1, -1) + 1),
        "NonUsedIDX": _small_uint(np.flatnonzero(inst.unused).reshape(1, -1) + 1),
        "Correct_neighborh": _cell_array(correct),
        "neighbour_set": _cell_array(all_eight),
        "filename": np.array([f"{inst.name}.mat"]),
    }
