"""Engines by name: the one place where "up" and "fast" are turned into objects."""

from __future__ import annotations

from elvira_pddl.errors import UsageError
from elvira_pddl.planner.base import Engine
from elvira_pddl.planner.fast_engine import FastEngine
from elvira_pddl.planner.up_engine import UpEngine

_ENGINES: dict[str, type[FastEngine | UpEngine]] = {"fast": FastEngine, "up": UpEngine}
ENGINE_NAMES: tuple[str, ...] = tuple(_ENGINES)


def get_engine(name: str, search: str = "wastar") -> Engine:
    """The engine called ``name`` ("fast" or "up") running ``search``; ``UsageError`` for unknown names."""
    engine = _ENGINES.get(name)
    if engine is None:
        raise UsageError(f"unknown engine {name!r} (engines: {', '.join(ENGINE_NAMES)})")
    return engine(search=search)
