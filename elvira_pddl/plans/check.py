"""Checking a plan on the full, unpruned ground problem, whatever method made it.

Every plan reported as solved is checked here: by the in-process simulator always, and by unified-planning's
validator when ``validate`` is on. The goal-less ground problem of a world is compiled once per world object
(a memo owned by this module).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import replace

from elvira_pddl.atoms import Action, Atom
from elvira_pddl.domains.compile import Compiled, compile_ground
from elvira_pddl.domains.semantics import InvalidPlan, simulate
from elvira_pddl.memo import PerObjectMemo
from elvira_pddl.planner.base import PlanStatus
from elvira_pddl.plans.records import TaskPlan
from elvira_pddl.world import World

_GROUND: PerObjectMemo[World, Compiled] = PerObjectMemo()


def plan_distance(world: World, plan: Iterable[Action]) -> float:
    """Metres driven by a ground plan (sum of the lengths of its moves)."""
    g = world.graph()
    return sum(g.edges[s[1], s[2]]["length"] for s in plan if s[0] == "move")


def check_ground_plan(world: World, goal: Iterable[Atom], plan: list[Action], with_up: bool) -> None:
    """Check a world-id plan on the full ground problem (all places, all boxes); ``InvalidPlan`` if it fails."""
    full = _GROUND.get(world, lambda w: compile_ground(w, ()))
    names = world.pddl_names()
    problem = replace(full.problem, goal=tuple((a[0], *(names[x] for x in a[1:])) for a in goal))
    steps = full.plan_names(plan)
    simulate(problem, steps)
    if with_up:
        from elvira_pddl.domains.validate import validate_with_up

        validate_with_up(problem, steps)


def finish(world: World, goal: tuple[Atom, ...], result: TaskPlan, validate: bool) -> TaskPlan:
    """Validate a solved result on the full problem and fill in its distance; failures become ERROR."""
    if result.status is not PlanStatus.SOLVED:
        return result
    try:
        check_ground_plan(world, goal, result.plan, with_up=validate)
    except InvalidPlan as exc:
        result.status = PlanStatus.ERROR
        result.message = f"plan failed validation on the full problem: {exc}"
        return result
    result.cost = plan_distance(world, result.plan)
    result.stats["validated"] = 1.0 if validate else 0.0
    return result
