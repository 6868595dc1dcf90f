"""The records every planning method produces: one per subproblem, one per level, one per task.

Flat planning and HPWA build the same records (``SubproblemRecord.of`` is the one place a subproblem's record
is made); the optimizer's fitness and the CLI's ``--json`` read them.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Any

from elvira_pddl.atoms import Action
from elvira_pddl.domains.problem import PlanningProblem
from elvira_pddl.planner.base import PlanResult, PlanStatus


class PlanMethod(enum.StrEnum):
    """How a task is planned: in one call on the ground level, or with HPWA over a hierarchy."""

    FLAT = "flat"
    HPWA = "hpwa"


class Refinement(enum.StrEnum):
    """How HPWA refines an abstract plan: chunk by chunk (``window``) or the whole task per level."""

    WINDOW = "window"
    WHOLE = "whole"


@dataclass(frozen=True)
class SubproblemRecord:
    """One planner call (or cache hit): problem size, the planner's time and effort, the outcome."""

    nodes: int
    boxes: int
    time_s: float
    expanded: int
    actions: int
    cached: bool
    widened: int
    status: str
    #: the in-process search's work units (``native.SearchResult``), 0 where another engine planned
    work: int = 0
    #: the plan's length (steps)
    steps: int = 0

    @classmethod
    def of(cls, problem: PlanningProblem, result: PlanResult, cached: bool, widened: int = 0) -> SubproblemRecord:
        """The record of solving ``problem`` with ``result`` (``cached``: taken from the subproblem cache)."""
        return cls(len(problem.locations), len(problem.boxes), result.planning_time_s,
                   int(result.stats.get("expanded", 0)), problem.ground_action_count(), cached, widened,
                   result.status.value, int(result.stats.get("work", 0)), len(result.plan))

    def to_dict(self) -> dict[str, Any]:
        return {"nodes": self.nodes, "boxes": self.boxes, "time_s": round(self.time_s, 6), "expanded": self.expanded,
                "actions": self.actions, "cached": self.cached, "widened": self.widened, "status": self.status,
                "work": self.work, "steps": self.steps}


@dataclass
class LevelRecord:
    """What the planner calls of one level did (flat planning has one level, with one call)."""

    level: int
    nodes: int
    boxes: int
    planning_time_s: float
    expanded: int
    plan_length: int
    status: str
    calls: int = 1
    cached: int = 0
    widened: int = 0
    subproblems: list[SubproblemRecord] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return {"level": self.level, "nodes": self.nodes, "boxes": self.boxes,
                "planning_time_s": self.planning_time_s, "expanded": self.expanded, "plan_length": self.plan_length,
                "status": self.status, "calls": self.calls, "cached": self.cached, "widened": self.widened,
                "subproblems": [s.to_dict() for s in self.subproblems]}


#: The keys of ``stats`` in the ``--json`` form, always all of them (None where a method or engine does not
#: measure one), in this order. See the README for what each holds.
STATS_KEYS = ("expanded", "generated", "evaluated", "calls", "cached", "planner_time_s", "search_time_s",
              "translate_time_s", "process_cpu_s", "cached_time_s", "cached_cpu_s", "plan_cost", "validated")


@dataclass
class TaskPlan:
    """The outcome of planning one task: status, ground plan in world ids, distance, time, per-level records.

    ``planning_time_s`` is wall time; ``cpu_time_s`` the CPU time of the same work (this thread plus the
    planner processes), or None when an engine could not measure it. ``cached_time_s`` and ``cached_cpu_s`` are
    what the subproblems taken from the cache took when they were first solved.
    """

    status: PlanStatus
    plan: list[Action] = field(default_factory=list)
    cost: float | None = None
    planning_time_s: float = 0.0
    stats: dict[str, float] = field(default_factory=dict)
    levels: list[LevelRecord] = field(default_factory=list)
    message: str = ""
    method: PlanMethod = PlanMethod.FLAT
    cpu_time_s: float | None = None
    cached_time_s: float = 0.0
    cached_cpu_s: float = 0.0

    @property
    def solved(self) -> bool:
        return self.status is PlanStatus.SOLVED

    @property
    def cpu_s(self) -> float:
        """``cpu_time_s``, or the wall time when an engine could not measure CPU time (as ``PlanResult.cpu_s``)."""
        return self.planning_time_s if self.cpu_time_s is None else self.cpu_time_s

    @property
    def calls(self) -> int:
        """Planner calls and cache hits, over every level."""
        return sum(r.calls for r in self.levels)

    @property
    def expanded(self) -> int:
        """States the planner expanded, over every level (cache hits count nothing)."""
        return sum(r.expanded for r in self.levels)

    def json_stats(self) -> dict[str, float | None]:
        """``stats`` with exactly the keys of ``STATS_KEYS``: calls, cache hits and expanded states counted from
        the level records where the method did not total them; None for what was not measured."""
        derived: dict[str, float] = {
            "calls": float(self.calls), "cached": float(sum(r.cached for r in self.levels)),
            "expanded": float(self.expanded), "planner_time_s": sum(r.planning_time_s for r in self.levels),
            "cached_time_s": self.cached_time_s, "cached_cpu_s": self.cached_cpu_s}
        result: dict[str, float | None] = {}
        for key in STATS_KEYS:
            value = self.stats.get(key, derived.get(key) if self.levels else None)
            result[key] = None if value is None else float(value)
        return result

    def to_json(self) -> dict[str, Any]:
        """The ``--json`` form of the CLI: the same keys whatever the method, engine and status."""
        return {
            "status": self.status.value,
            "plan": [list(step) for step in self.plan],
            "cost": None if self.cost is None else round(self.cost, 4),
            "planning_time_s": round(self.planning_time_s, 6),
            "cpu_time_s": None if self.cpu_time_s is None else round(self.cpu_time_s, 6),
            "stats": self.json_stats(),
            "method": self.method.value,
            "levels": [r.to_dict() for r in self.levels],
            "message": self.message,
        }
