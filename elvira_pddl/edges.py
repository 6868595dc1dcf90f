"""Undirected edge keys and the JSON edge lists keyed by them (cost model, simulator truth)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

from elvira_pddl.errors import BadInput

EdgeKey = tuple[str, str]
T = TypeVar("T")


def edge_key(a: str, b: str) -> EdgeKey:
    """The undirected key of the edge between two places."""
    return (a, b) if a <= b else (b, a)


def read_edge_list(data: dict[str, Any], field: str, source: str,
                   read_value: Callable[[dict[str, Any], str], T]) -> dict[EdgeKey, T]:
    """``data[field]``, a list of ``{"a": .., "b": .., ...}``, as edge key -> ``read_value(entry, where)``."""
    entries = data.get(field, [])
    if not isinstance(entries, list):
        raise BadInput(f"{source}: {field!r} must be a list")
    result: dict[EdgeKey, T] = {}
    for i, entry in enumerate(entries):
        a, b = (entry.get("a"), entry.get("b")) if isinstance(entry, dict) else (None, None)
        if not (isinstance(a, str) and isinstance(b, str)):
            raise BadInput(f"{source}: {field}[{i}] needs string 'a' and 'b'")
        result[edge_key(a, b)] = read_value(entry, f"{field}[{i}]")
    return result
