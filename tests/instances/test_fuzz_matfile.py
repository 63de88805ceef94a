"""Malformed test-case files, generated (hypothesis): every required field of a valid small file
is given a wrong type (char, cell, struct, complex, sparse, logical), another dtype, another
shape, a value out of range, or is removed. For every file, ``flyover instances info`` either
refuses it (exit 2, exactly one stderr line naming the file) or accepts it, and then the loaded
model holds exactly the numbers the file holds — never a traceback, never a changed value."""

import contextlib
import io
import tempfile
from pathlib import Path

import numpy as np
import scipy.io
import scipy.sparse
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from flyover.cli import main
from flyover.instances import load, save
from flyover.instances.generator import generate
from flyover.instances.matfile import REQUIRED

BASE = generate((5, 7), 1, 0, levels=6)  # columns 1 and 7 unused: NonUsedIDX is not empty
FOLDER = Path(tempfile.mkdtemp(prefix="fuzz-mat-"))
FIELDS = {k: v for k, v in scipy.io.loadmat(save(BASE, FOLDER / "base.mat")).items() if not k.startswith("__")}
DTYPES = ("int8", "uint8", "int16", "uint16", "int32", "uint32", "int64", "uint64", "float32", "float64")
# Values that break a count, an index or a level in some way, and ordinary ones.
ODD_NUMBERS = (
    0,
    1,
    2,
    -1,
    3,
    6,
    7,
    20,
    255,
    256,
    32767,
    32768,
    65535,
    65536,
    65537,
    65556,
    2**31,
    2**53 + 1,
    2**63,
    1e300,
    -65535,
    0.5,
    2.5,
    np.nan,
    np.inf,
    -np.inf,
)


def struct_of(value):
    array = np.empty((1, 1), dtype=[("value", object)])
    array[0, 0]["value"] = value
    return array


def retyped(value, kind: str):
    """``value`` as a MATLAB value of another class."""
    numbers = np.asarray(value, dtype=np.float64)
    return {
        "char": lambda: " ".join(str(v) for v in numbers.ravel()) or "x",
        "cell": lambda: np.array([[np.atleast_2d(v) for v in numbers.ravel()[:3]] or [np.zeros((1, 1))]], dtype=object),
        "struct": lambda: struct_of(numbers),
        "complex": lambda: numbers + 1j,
        "complex zero imaginary": lambda: numbers.astype(np.complex128),
        "sparse": lambda: scipy.sparse.csc_matrix(np.atleast_2d(numbers)),
        "logical": lambda: numbers != 0,
    }[kind]()


@st.composite
def edits(draw):
    """(field, description, new value or None for 'missing')."""
    name = draw(st.sampled_from(REQUIRED))
    value = np.asarray(FIELDS[name])
    how = draw(st.sampled_from(("type", "dtype", "shape", "range", "missing")))
    if how == "missing":
        return name, how, None
    if how == "type":
        kind = draw(
            st.sampled_from(("char", "cell", "struct", "complex", "complex zero imaginary", "sparse", "logical"))
        )
        return name, f"type {kind}", retyped(value, kind)
    if how == "dtype":
        dtype = draw(st.sampled_from(DTYPES))
        with np.errstate(all="ignore"):
            return name, f"dtype {dtype}", value.astype(dtype)
    if how == "shape":
        flat = value.ravel()
        shape = draw(st.sampled_from(("column", "3-d", "one less", "one more", "empty", "scalar")))
        scalar = flat[:1] if flat.size else np.ones(1)
        new = {
            "column": lambda: flat.reshape(-1, 1),
            "3-d": lambda: flat.reshape(1, 1, -1),
            "one less": lambda: flat[:-1].reshape(1, -1),
            "one more": lambda: np.append(flat, flat[:1]).reshape(1, -1),
            "empty": lambda: np.zeros((0, 0)),
            "scalar": lambda: scalar.reshape(1, 1),
        }[shape]()
        return name, f"shape {shape}", new
    number = draw(st.sampled_from(ODD_NUMBERS) | st.integers(-70000, 70000))
    changed = value.astype(np.float64).copy()
    if changed.size:
        changed.flat[draw(st.integers(0, changed.size - 1))] = number
    return name, f"value {number}", changed


def run_info(path: Path) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(["instances", "info", "--json", str(path)])
    return code, out.getvalue(), err.getvalue()


def numbers_of(fields, name) -> np.ndarray:
    return np.asarray(fields[name], dtype=np.float64).ravel()


def assert_model_is_the_file(inst, fields):
    """The accepted model, field by field, against the file's numbers (1-based in the file)."""
    rows, cols = inst.shape
    size = numbers_of(fields, "size_mat")
    assert (rows, cols) == (size[0], size[-1])
    assert np.array_equal(inst.obstacle + 1.0, numbers_of(fields, "Vector_obs"))
    assert np.array_equal(inst.ceiling + 1.0, numbers_of(fields, "Maxallowed_Altitude"))
    assert np.array_equal(inst.risk, np.asarray(fields["risk_mat"], dtype=np.float64))
    assert np.array_equal(inst.rho, numbers_of(fields, "rho"))
    assert np.array_equal(np.add(inst.start, 1.0), numbers_of(fields, "Start"))
    assert np.array_equal(np.add(inst.goal, 1.0), numbers_of(fields, "Goal"))
    assert inst.start_level + 1.0 == numbers_of(fields, "StartAltitude")[0]
    assert np.array_equal(np.flatnonzero(inst.unused) + 1.0, np.unique(numbers_of(fields, "NonUsedIDX")))


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(edits())
def test_a_malformed_test_case_is_refused_in_one_line_or_read_as_it_is(edit):
    name, how, value = edit
    fields = dict(FIELDS)
    if value is None:
        del fields[name]
    else:
        fields[name] = value
    path = FOLDER / "edited.mat"
    scipy.io.savemat(path, fields, oned_as="row")
    code, out, err = run_info(path)
    if code == 0:
        assert err == ""
        assert_model_is_the_file(load(path), scipy.io.loadmat(path))
        return
    assert code == 2, (how, err)
    lines = err.splitlines()
    assert out == "" and len(lines) == 1, (how, err)
    assert lines[0].startswith(f"flyover instances: error: {path}: "), (how, lines[0])
    assert "np." not in lines[0] and "Traceback" not in lines[0]


def test_the_base_file_is_valid():
    assert load(FOLDER / "base.mat").risk.tolist() == BASE.risk.tolist() and FIELDS["NonUsedIDX"].size == 10
