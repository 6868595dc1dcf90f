"""Planner engines behind one narrow interface: ``Engine.solve(problem, timeout) -> PlanResult``."""

from elvira_pddl.planner.base import Engine, PlanResult, PlanStatus

__all__ = ["Engine", "PlanResult", "PlanStatus"]
