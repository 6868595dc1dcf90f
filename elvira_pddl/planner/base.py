"""The engine interface and its result type.

The GA, HPWA and the CLI only ever see ``Engine.solve(problem, timeout) -> PlanResult``; which planner runs
behind it (unified-planning's one-shot planner, or the fast SAS+ engine) is a choice made once, by name.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Protocol

from elvira_pddl.domains.problem import Action, PlanningProblem


class PlanStatus(str, enum.Enum):
    """Outcome of a planner call."""

    SOLVED = "solved"
    UNSOLVABLE = "unsolvable"
    TIMEOUT = "timeout"
    ERROR = "error"


@dataclass
class PlanResult:
    """What an engine returns: status, plan (PDDL names), planner's own cost, wall time and statistics.

    ``stats`` holds at least ``expanded`` (states) and ``search_time_s`` when the planner reported them, and
    may hold ``translate_time_s``, ``generated``, ``evaluated`` and more.
    """

    status: PlanStatus
    plan: list[Action] = field(default_factory=list)
    planner_cost: int | None = None
    planning_time_s: float = 0.0
    stats: dict[str, float] = field(default_factory=dict)
    message: str = ""

    @property
    def solved(self) -> bool:
        return self.status is PlanStatus.SOLVED


class Engine(Protocol):
    """A classical planner for ``PlanningProblem``s of the boxnav domain."""

    name: str

    def solve(self, problem: PlanningProblem, timeout: float | None = None) -> PlanResult:
        """Plan for ``problem`` within ``timeout`` seconds (None: no limit); never raises for planner failures."""
        ...
