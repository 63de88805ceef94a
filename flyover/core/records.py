"""The strict reader of JSON records: one object of a file, read field by field, every refusal one
line naming the file and the field (:class:`DamagedRecord`, an InputError). The study's records
(``flyover.pipeline.records``) and the tuner's file (``flyover.tuning.tuned``) read with it."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
from pathlib import Path
from types import UnionType
from typing import Any, NoReturn, TypeVar, Union, get_args, get_origin, get_type_hints, overload

from flyover.core.errors import InputError
from flyover.core.io import in_own_folder, link_said

_D = TypeVar("_D")  # a reader's default
_R = TypeVar("_R")  # a record read by its fields


class DamagedRecord(InputError):
    """A study record that is missing, not JSON, or not of its schema."""


def content_digest(record: dict) -> str:
    """SHA-256 of a record's fields but its ``digest`` (written with it: an edited number of a
    cache file is damage, not a value to use)."""
    body = {k: v for k, v in record.items() if k != "digest"}
    return hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest()


def read_record(path) -> dict:
    """The JSON object in ``path``; DamagedRecord when it is missing, unreadable or not an object.
    A symbolic link in the study's own folders is damage too, never read through: the record is
    made again, and its writer replaces the link without a second line."""
    if in_own_folder(path) and os.path.islink(path):
        link_said(path)
        raise DamagedRecord("a symbolic link (not followed: replaced, its target left alone)", str(path))
    try:
        data = json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise DamagedRecord("no such file (run the stage that writes it)", str(path)) from None
    except (OSError, ValueError, RecursionError) as error:
        raise DamagedRecord(f"not a JSON record ({' '.join(str(error).split())})", str(path)) from None
    if not isinstance(data, dict):
        raise DamagedRecord("not a JSON object", str(path))
    return data


class Fields:
    """Typed access to one JSON object of a record; every refusal names the field and the file."""

    def __init__(self, data, where, what: str = ""):
        self.where, self.what = str(where), what
        if not isinstance(data, dict):
            self.fail("must be an object")
        self.data = data

    def fail(self, problem: str, name: str | int | None = None) -> NoReturn:
        at = ".".join(str(p) for p in (self.what, name) if p is not None and p != "")
        raise DamagedRecord(f"{at}: {problem}" if at else problem, self.where)

    def get(self, name: str | int, default: Any = ...) -> Any:
        if name not in self.data:
            if default is ...:
                self.fail("missing", name)
            return default
        return self.data[name]

    # each reader returns its type, or the default's when the field is missing (None: optional)
    @overload
    def text(self, name: str) -> str: ...
    @overload
    def text(self, name: str, default: _D) -> str | _D: ...
    def text(self, name, default=...):
        value = self.get(name, default)
        if value is None and default is None:
            return None
        if not isinstance(value, str):
            self.fail(f"must be a string, got {value!r}", name)
        return value

    def flag(self, name: str, default: Any = ...) -> bool:
        value = self.get(name, default)
        if not isinstance(value, bool):
            self.fail(f"must be true or false, got {value!r}", name)
        return value

    @overload
    def integer(self, name: str) -> int: ...
    @overload
    def integer(self, name: str, default: _D) -> int | _D: ...
    def integer(self, name, default=...):
        value = self.get(name, default)
        if value is None and default is None:
            return None
        if isinstance(value, bool) or not isinstance(value, int):
            self.fail(f"must be an integer, got {value!r}", name)
        return value

    @overload
    def number(self, name: str | int) -> float: ...
    @overload
    def number(self, name: str | int, default: _D) -> float | _D: ...
    def number(self, name, default=...):
        value = self.get(name, default)
        if value is None and default is None:
            return None
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            self.fail(f"must be a finite number, got {value!r}", name)
        return value

    @overload
    def vector(self, name: str | int, length: int | None = None) -> tuple[float, ...]: ...
    @overload
    def vector(self, name: str | int, length: int | None, default: _D) -> tuple[float, ...] | _D: ...
    def vector(self, name, length=None, default=...):
        value = self.get(name, default)
        if value is None and default is None:
            return None
        if not isinstance(value, list) or (length is not None and len(value) != length):
            self.fail(f"must be a list of {length or 'some'} numbers, got {value!r}", name)
        inner = Fields(dict(enumerate(value)), self.where, f"{self.what}.{name}".lstrip("."))
        return tuple(inner.number(i) for i in range(len(value)))

    @overload
    def rows(self, name: str, width: int) -> tuple[tuple[float, ...], ...]: ...
    @overload
    def rows(self, name: str, width: int, default: _D) -> tuple[tuple[float, ...], ...] | _D: ...
    def rows(self, name, width, default=...):
        value = self.get(name, default)
        if value is None and default is None:
            return None
        if not isinstance(value, list):
            self.fail("must be a list", name)
        inner = Fields(dict(enumerate(value)), self.where, f"{self.what}.{name}".lstrip("."))
        return tuple(inner.vector(i, width) for i in range(len(value)))

    def strings(self, name: str, default: Any = ...) -> tuple[str, ...]:
        value = self.get(name, default)
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            self.fail(f"must be a list of strings, got {value!r}", name)
        return tuple(value)

    def mapping(self, name: str, default: Any = ...) -> dict:
        value = self.get(name, default)
        if not isinstance(value, dict):
            self.fail(f"must be an object, got {value!r}", name)
        return value

    def inner(self, name: str) -> Fields:
        return Fields(self.get(name), self.where, f"{self.what}.{name}".lstrip("."))


def read_fields(cls: type[_R], data, where, what: str = "", readers: dict | None = None) -> _R:
    """The dataclass ``cls`` read from the JSON object ``data`` field by field, each by its
    annotation: ``str``, ``int``, ``float``, ``bool``, ``tuple[str, ...]``, ``tuple[float, ...]``,
    any of them ``| None`` (missing or null: None), or a type named in ``readers`` (name ->
    ``reader(fields, name, default)``); a field missing from ``data`` takes its default, and one
    without a default must be there. Refusals as :class:`Fields` words them."""
    f = Fields(data, where, what)
    hints = get_type_hints(cls)
    values = {}
    for field in dataclasses.fields(cls):  # type: ignore[arg-type]  # (cls is a dataclass)
        kind, optional = _without_none(hints[field.name])
        default: Any = ...
        if field.default is not dataclasses.MISSING:
            default = field.default
        elif field.default_factory is not dataclasses.MISSING:
            default = field.default_factory()
        elif optional:
            default = None
        if field.name not in f.data and default is not ...:
            values[field.name] = default
            continue
        values[field.name] = _reader(f, kind, readers or {})(field.name, *(() if default is ... else (None,)))
    return cls(**values)


_READERS = {str: "text", int: "integer", float: "number", bool: "flag"}


def _without_none(kind) -> tuple[Any, bool]:
    """(the type, whether None is allowed) of an annotation ``X`` or ``X | None``."""
    args = get_args(kind)
    if get_origin(kind) in (Union, UnionType) and type(None) in args:
        (rest,) = (a for a in args if a is not type(None))  # one type or None
        return rest, True
    return kind, False


def _reader(f: Fields, kind, readers: dict):
    if kind in _READERS:
        return getattr(f, _READERS[kind])
    if get_origin(kind) is tuple and get_args(kind) == (str, ...):
        return f.strings
    if get_origin(kind) is tuple and get_args(kind) == (float, ...):
        return f.vector
    name = getattr(kind, "__name__", str(kind))
    if name in readers:
        return lambda field, *default: readers[name](f, field, *default)
    raise TypeError(f"no reader for a field of type {kind!r}")
