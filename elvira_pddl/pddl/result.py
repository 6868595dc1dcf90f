"""The outcome of planning one PDDL problem, with one record per planner call (the ``--json`` object)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from elvira_pddl.planner.base import PlanStatus

Step = tuple[str, ...]


@dataclass
class CallRecord:
    """One grounding and search: the hierarchy level (0 ground), widening step, size, outcome, times."""

    level: int
    widened: int
    objects: int
    actions: int
    status: str
    plan_length: int
    ground_s: float
    search_s: float
    expanded: int | None = None

    def to_dict(self) -> dict[str, Any]:
        return dict(self.__dict__)


@dataclass
class PddlPlan:
    """Status, plan (the problem's own action names and arguments), times, per-call records.

    ``planning_time_s`` is the wall time of reading nothing but planning (grounding and searches);
    ``cpu_time_s`` adds this process's CPU time to the search processes'.
    """

    status: PlanStatus
    plan: list[Step] = field(default_factory=list)
    method: str = "hpwa"
    planning_time_s: float = 0.0
    cpu_time_s: float = 0.0
    calls: list[CallRecord] = field(default_factory=list)
    message: str = ""
    stats: dict[str, float] = field(default_factory=dict)

    @property
    def solved(self) -> bool:
        return self.status is PlanStatus.SOLVED

    @property
    def cost(self) -> int | None:
        """The plan's cost: its length, since these domains have unit costs."""
        return len(self.plan) if self.solved else None

    def plan_text(self) -> str:
        """``(action arg ...)`` lines and a ``; cost = N (unit cost)`` line, as Fast Downward writes plans."""
        lines = [f"({' '.join(step)})" for step in self.plan]
        lines.append(f"; cost = {len(self.plan)} (unit cost)")
        return "\n".join(lines) + "\n"

    def to_json(self) -> dict[str, Any]:
        """The ``--json`` object (the keys of ``plan --json``)."""
        return {
            "status": self.status.value,
            "plan": [list(step) for step in self.plan],
            "cost": self.cost,
            "planning_time_s": round(self.planning_time_s, 6),
            "cpu_time_s": round(self.cpu_time_s, 6),
            "stats": self.stats,
            "method": self.method,
            "levels": [c.to_dict() for c in self.calls],
            "message": self.message,
        }
