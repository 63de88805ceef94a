"""Values computed once per object, for the last few objects a process used."""

from __future__ import annotations

import weakref
from collections.abc import Callable
from typing import Generic, TypeVar

K = TypeVar("K")
V = TypeVar("V")


class PerObject(Generic[K, V]):
    """``make(key)`` computed once per key object for the last ``kept`` key objects. Keys are held
    weakly and matched by identity: an object collected and another made at its address is never
    taken for it. For values that are pure functions of an object too costly to hash."""

    def __init__(self, kept: int):
        self.kept = kept
        self._values: dict[int, tuple[weakref.ref, V]] = {}

    def get(self, key: K, make: Callable[[K], V]) -> V:
        hit = self._values.get(id(key))
        if hit is not None and hit[0]() is key:
            return hit[1]
        value = make(key)
        while len(self._values) >= self.kept:
            self._values.pop(next(iter(self._values)))
        self._values[id(key)] = (weakref.ref(key), value)
        return value

    def clear(self) -> None:
        self._values.clear()
