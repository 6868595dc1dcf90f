"""Values derived from an object, kept exactly as long as the object lives.

Each layer that derives something costly from a world (its flat hierarchy, its goal-less ground problem) owns a
``PerObjectMemo`` for it, instead of storing its products in the world: the world stays plain data, and the
memo's entry goes when the world does.
"""

from __future__ import annotations

import threading
import weakref
from collections.abc import Callable
from typing import Generic, TypeVar

K = TypeVar("K")
V = TypeVar("V")


class PerObjectMemo(Generic[K, V]):
    """``get(obj, make)`` returns ``make(obj)``, computed once per live object (objects are told apart by identity).

    >>> memo: PerObjectMemo[object, int] = PerObjectMemo()
    >>> class Thing: ...
    >>> t = Thing()
    >>> memo.get(t, lambda _: 42), memo.get(t, lambda _: 0)
    (42, 42)
    """

    def __init__(self) -> None:
        self._values: dict[int, tuple[weakref.ref[K], V]] = {}
        self._lock = threading.Lock()

    def get(self, obj: K, make: Callable[[K], V]) -> V:
        key = id(obj)
        hit = self._values.get(key)
        if hit is not None and hit[0]() is obj:
            return hit[1]
        value = make(obj)

        def forget(_ref: weakref.ref[K], key: int = key) -> None:
            with self._lock:
                entry = self._values.get(key)
                if entry is not None and entry[0] is _ref:
                    del self._values[key]

        with self._lock:
            self._values[key] = (weakref.ref(obj, forget), value)
        return value

    def clear(self) -> None:
        """Forget every value (benchmarks measuring first calls use this)."""
        with self._lock:
            self._values.clear()

    def __len__(self) -> int:
        return len(self._values)
