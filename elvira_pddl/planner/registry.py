"""Engines by name: the one place where "inprocess", "fast" and "up" are turned into objects.

Each engine's module is imported when the engine is first asked for, so that a command that never plans with
unified-planning never imports it.
"""

from __future__ import annotations

import enum
from collections.abc import Callable

from elvira_pddl.errors import UsageError
from elvira_pddl.planner.base import Engine


def _inprocess(search: str) -> Engine:
    from elvira_pddl.planner.inprocess_engine import InProcessEngine

    return InProcessEngine(search=search)


def _fast(search: str) -> Engine:
    from elvira_pddl.planner.fast_engine import FastEngine

    return FastEngine(search=search)


def _up(search: str) -> Engine:
    from elvira_pddl.planner.up_forkserver import forkserver

    forkserver()  # started now: its import of unified-planning overlaps the loading of the problem
    from elvira_pddl.planner.up_engine import UpEngine

    return UpEngine(search=search)


class EngineName(enum.StrEnum):
    """The engines: the compiled in-process search, Fast Downward's search binary, unified-planning's planner."""

    INPROCESS = "inprocess"
    FAST = "fast"
    UP = "up"


_ENGINES: dict[str, Callable[[str], Engine]] = {EngineName.INPROCESS: _inprocess, EngineName.FAST: _fast,
                                                 EngineName.UP: _up}
ENGINE_NAMES: tuple[str, ...] = tuple(e.value for e in EngineName)
#: The engine commands plan with unless told otherwise.
DEFAULT_ENGINE = EngineName.INPROCESS


def get_engine(name: str = DEFAULT_ENGINE, search: str = "wastar") -> Engine:
    """The engine called ``name`` (one of ``ENGINE_NAMES``) running ``search``; ``UsageError`` for unknown
    engine or search names."""
    engine = _ENGINES.get(name)
    if engine is None:
        raise UsageError(f"unknown engine {name!r} (engines: {', '.join(ENGINE_NAMES)})")
    return engine(search)
