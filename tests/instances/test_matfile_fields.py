"""Fields the loader must refuse in one line, not wrap around or crash on: levels beyond int16,
MATLAB char, cell, struct, complex and sparse values, and a file it may not read."""

import numpy as np
import pytest
import scipy.io
import scipy.sparse

import flyover.instances.matfile as matfile
from flyover.cli import main
from flyover.instances import load, save
from tests.conftest import tiny_instance


@pytest.fixture(scope="module")
def fields(tmp_path_factory):
    path = save(tiny_instance(3, 4, 5, levels=6), tmp_path_factory.mktemp("fields") / "base.mat")
    return {k: v for k, v in scipy.io.loadmat(path).items() if not k.startswith("__")}


def write(tmp_path, fields, **changes):
    path = tmp_path / "edited.mat"
    scipy.io.savemat(path, {**fields, **changes}, oned_as="row")
    return path


def assert_refused(capsys, path, *fragments):
    for argv in (["instances", "info", str(path)], ["instances", "info", "--json", str(path)]):
        assert main(argv) == 2
        out, err = capsys.readouterr()
        assert out == "" and len(err.splitlines()) == 1, err
        assert str(path) in err
        for fragment in fragments:
            assert fragment in err, (fragment, err)


def struct(**values):
    array = np.empty((1, 1), dtype=[(k, object) for k in values])
    for key, value in values.items():
        array[0, 0][key] = value
    return array


@pytest.mark.parametrize(
    "field, wrapped, fragment",
    [
        ("Vector_obs", 65537, "obstacle level 65537 is outside 1..6"),  # would be level 1 after int16
        ("Maxallowed_Altitude", 65556, "ceiling level 65556 is outside 1..6"),  # would be 20
        ("Vector_obs", -65535, "outside 1..6"),
    ],
)
def test_levels_are_checked_before_they_are_stored_small(capsys, tmp_path, fields, field, wrapped, fragment):
    values = fields[field].astype(np.int64)
    values[0, 0] = wrapped
    assert_refused(capsys, write(tmp_path, fields, **{field: values.astype(np.float64)}), fragment)


@pytest.mark.parametrize(
    "field, value, fragment",
    [
        ("Start", "ab", "text (char)"),
        ("Start", np.array([[1, "x"]], dtype=object), "cell array"),
        ("Start", struct(row=1, col=1), "struct"),
        ("Start", np.array([[1 + 0j, 2 + 1j]]), "complex"),
        ("Goal", np.array([[np.array([[1]]), np.array([[5]])]], dtype=object), "cell array"),
        ("Vector_obs", "x" * 20, "text (char)"),
        ("risk_mat", "risky", "text (char)"),
        ("rho", np.array([[1 + 1j]]), "complex"),
    ],
)
def test_non_numeric_fields_are_refused(capsys, tmp_path, fields, field, value, fragment):
    assert_refused(capsys, write(tmp_path, fields, **{field: value}), f"field {field} is", fragment)


def test_a_sparse_risk_matrix_is_refused(capsys, tmp_path, fields):
    path = write(tmp_path, fields, risk_mat=scipy.sparse.csc_matrix(fields["risk_mat"]))
    assert_refused(capsys, path, "field risk_mat is a sparse matrix")


def test_a_file_without_read_permission_says_so(capsys, tmp_path, fields, monkeypatch):
    """Patched rather than chmod'ed, so that the test also runs as root (who reads any file)."""
    path = write(tmp_path, fields)

    def denied(file, *args, **kwargs):
        raise PermissionError(13, "Permission denied", str(file))

    monkeypatch.setattr(matfile, "open", denied, raising=False)
    assert_refused(capsys, path, "cannot read: Permission denied")


def test_a_plain_edit_still_loads_as_the_file_says(tmp_path, fields):
    values = fields["Maxallowed_Altitude"].astype(np.int64)
    values[0, 1] = 6
    inst = load(write(tmp_path, fields, Maxallowed_Altitude=values.astype(np.int32)))
    assert inst.ceiling[1] == 5 and inst.ceiling.dtype == np.int16
