"""Checking a plan on the full, unpruned ground problem, whatever method made it.

Every plan reported as solved is checked here: by the in-process simulator always, and by unified-planning's
validator when ``validate`` is on. The goal-less ground problem of a world is compiled once per world object
(a memo owned by this module).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import replace

import networkx as nx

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


#: the message of an outcome the planner gave no reason for
DEFAULT_MESSAGES = {
    PlanStatus.UNSOLVABLE: "the planner proved that no plan reaches the goal from the initial state",
    PlanStatus.TIMEOUT: "the planner found no plan within the time limit (--timeout)",
    PlanStatus.ERROR: "the planner failed without saying why",
}


def unreachable_reason(world: World, goal: Iterable[Atom]) -> str:
    """Why ``goal`` is out of the robot's reach, when a place it needs is not connected to the robot ('' if
    every place it needs is)."""
    reach = nx.node_connected_component(world.graph(), world.robot)
    for atom in goal:
        for x in atom[1:]:
            place = x if x in world.places else world.box_place(x) if x in world.boxes else None
            if place is not None and place not in reach:
                what = f"place {x}" if x == place else f"box {x} (at {place})"
                return f"({' '.join(atom)}): {what} is not connected to the robot's place {world.robot}"
    return ""


def failure_message(world: World, goal: tuple[Atom, ...], result: TaskPlan) -> str:
    """The message of a result that is not solved: the planner's, else a reason found in the world, else the
    status's default."""
    if result.message:
        return result.message
    reason = unreachable_reason(world, goal) if result.status is PlanStatus.UNSOLVABLE else ""
    default = DEFAULT_MESSAGES.get(result.status, "no plan")
    return f"{default}: {reason}" if reason else default


def finish(world: World, goal: tuple[Atom, ...], result: TaskPlan, validate: bool) -> TaskPlan:
    """Validate a solved result on the full problem and fill in its distance; failures become ERROR. Every
    result that is not solved leaves with a message."""
    if result.status is not PlanStatus.SOLVED:
        result.message = failure_message(world, goal, result)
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
