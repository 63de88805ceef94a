"""The strict record reader (flyover/core/records.py): a dataclass read field by field from its
annotations, every refusal one line naming the file and the field."""

from __future__ import annotations

from dataclasses import dataclass

import pytest

from flyover.core.records import DamagedRecord, read_fields


@dataclass(frozen=True)
class Sample:
    name: str
    count: int
    share: float
    kept: bool
    names: tuple[str, ...]
    point: tuple[float, ...]
    note: str | None
    limit: int | None = 7
    label: str = "x"


GOOD = {"name": "a", "count": 2, "share": 0.5, "kept": True, "names": ["p", "q"], "point": [1, 2.5], "note": None}


def test_every_field_is_read_by_its_annotation_and_a_missing_one_takes_its_default():
    read = read_fields(Sample, GOOD, "f.json")
    assert read == Sample("a", 2, 0.5, True, ("p", "q"), (1, 2.5), None, 7, "x")
    without_note = {k: v for k, v in GOOD.items() if k != "note"}
    assert read_fields(Sample, dict(without_note, limit=None, label="y"), "f.json") == Sample(
        "a", 2, 0.5, True, ("p", "q"), (1, 2.5), None, None, "y"
    )


@pytest.mark.parametrize(
    "change, problem",
    [
        ({"name": None}, "name: must be a string, got None"),
        ({"count": 2.5}, "count: must be an integer, got 2.5"),
        ({"count": True}, "count: must be an integer, got True"),
        ({"share": float("nan")}, "share: must be a finite number"),
        ({"kept": "yes"}, "kept: must be true or false"),
        ({"names": ["p", 3]}, "names: must be a list of strings"),
        ({"point": [1, "x"]}, "point.1: must be a finite number"),
        ({"limit": "7"}, "limit: must be an integer"),
    ],
)
def test_a_wrong_field_is_one_line_naming_the_file_and_the_field(change, problem):
    with pytest.raises(DamagedRecord, match=problem) as caught:
        read_fields(Sample, dict(GOOD, **change), "f.json", "entry")
    assert str(caught.value).startswith("f.json: entry.") and "\n" not in str(caught.value)


def test_a_missing_field_without_default_is_refused():
    with pytest.raises(DamagedRecord, match="count: missing"):
        read_fields(Sample, {k: v for k, v in GOOD.items() if k != "count"}, "f.json")


def test_a_field_of_a_type_named_in_readers_is_read_by_it_and_any_other_is_a_programming_error():
    @dataclass(frozen=True)
    class Odd:
        inner: dict

    def read_inner(f, name, *default):
        return dict(f.mapping(name, *default), read=True)

    assert read_fields(Odd, {"inner": {"a": 1}}, "f.json", readers={"dict": read_inner}).inner == {"a": 1, "read": True}
    with pytest.raises(TypeError, match="no reader"):
        read_fields(Odd, {"inner": {}}, "f.json")
