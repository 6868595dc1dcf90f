"""The engine interface and its result type.

The GA, HPWA and the CLI only ever see ``Engine.solve(problem, timeout) -> PlanResult``; which planner runs
behind it (the in-process search, Fast Downward's search binary, or unified-planning's one-shot planner) is a
choice made once, by name (``planner.registry``).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Protocol

from elvira_pddl.domains.problem import Action, Atom, PlanningProblem


class PlanStatus(str, enum.Enum):
    """Outcome of a planner call."""

    SOLVED = "solved"
    UNSOLVABLE = "unsolvable"
    TIMEOUT = "timeout"
    ERROR = "error"


class Fallback(str, enum.Enum):
    """Why an engine handed a problem to Fast Downward instead of solving it itself."""

    #: more ground actions than the engine's size threshold
    SIZE = "size"
    #: a search configuration the engine does not implement (e.g. "optimal", "lama-first", a search string)
    SEARCH = "search"
    #: the compiled search is not built on this machine
    UNAVAILABLE = "unavailable"


@dataclass
class PlanResult:
    """What an engine returns: status, plan (PDDL names), planner's own cost, wall and CPU time, statistics.

    ``cpu_time_s`` is the CPU time the call used, in this thread and in the planner's process (the engine's
    best measure; the wall time when it has none): it is what the optimizer scores, since unlike wall time it
    hardly changes with the load of the machine.

    ``stats`` holds at least ``expanded`` (states) and ``search_time_s`` when the planner reported them, and
    may hold ``translate_time_s``, ``generated``, ``evaluated``, ``process_cpu_s`` (the planner process's
    share of ``cpu_time_s``) and more.

    ``fallback`` says why an engine passed the problem on to Fast Downward (None: it solved it itself).
    """

    status: PlanStatus
    plan: list[Action] = field(default_factory=list)
    planner_cost: int | None = None
    planning_time_s: float = 0.0
    stats: dict[str, float] = field(default_factory=dict)
    message: str = ""
    cpu_time_s: float | None = None
    fallback: Fallback | None = None

    @property
    def cpu_s(self) -> float:
        """``cpu_time_s``, or the wall time when the engine did not measure CPU time."""
        return self.planning_time_s if self.cpu_time_s is None else self.cpu_time_s

    @property
    def solved(self) -> bool:
        return self.status is PlanStatus.SOLVED


class Engine(Protocol):
    """A classical planner for ``PlanningProblem``s of the boxnav domain."""

    name: str

    def solve(self, problem: PlanningProblem, timeout: float | None = None) -> PlanResult:
        """Plan for ``problem`` within ``timeout`` seconds (None: no limit); never raises for planner failures."""
        ...


def engine_for_task(engine: Engine, goal: tuple[Atom, ...]) -> Engine:
    """``engine`` as it should plan the problems of a task of ``goal``: an engine that adapts to the task (a
    method ``for_goal``, as search portfolios have: ``searches.PortfolioEngine``) adapted, any other as it is.
    Flat planning and HPWA ask once per task."""
    for_goal = getattr(engine, "for_goal", None)
    return engine if for_goal is None else for_goal(goal)
