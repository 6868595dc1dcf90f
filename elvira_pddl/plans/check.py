"""Checking a plan on the full, unpruned ground problem, whatever method made it.

Every plan reported as solved is checked here: by the in-process simulator always, and by unified-planning's
validator when ``validate`` is on.

The check runs on the ground problem restricted to the plan's *scope*: the places the plan, the goal and the
robot's start name, the boxes the plan or the goal name together with every box in the same stacks, and the
places those stacks stand at. This gives the same verdict as the whole ground problem, at a cost that grows with
the plan and not with the world: every precondition and goal atom of the plan is about objects of the scope (a
``move`` between two places of the scope needs their connection, which the restriction keeps; ``clear``,
``on`` and ``box-at`` of a named box depend only on the boxes of its stack, which are all kept), and the boxes
outside the scope are neither moved nor stacked on by the plan, so their facts cannot change a step's outcome.
"""

from __future__ import annotations

from collections.abc import Iterable

from elvira_pddl.atoms import ACTION_SIGNATURES, GOAL_SIGNATURES, Action, Atom
from elvira_pddl.domains.compile import Compiled, LevelState, compile_state, relevant_boxes
from elvira_pddl.domains.semantics import InvalidPlan, simulate
from elvira_pddl.graphs import node_connected_component
from elvira_pddl.planner.base import PlanStatus
from elvira_pddl.plans.records import TaskPlan
from elvira_pddl.world import World


def plan_distance(world: World, plan: Iterable[Action]) -> float:
    """Metres driven by a ground plan (sum of the lengths of its moves)."""
    g = world.graph()
    return sum(g.edges[s[1], s[2]]["length"] for s in plan if s[0] == "move")


def _arguments(items: Iterable[tuple[str, ...]], signatures: dict[str, tuple[str, ...]], kind: str) -> set[str]:
    return {x for item in items for x, k in zip(item[1:], signatures.get(item[0], ())) if k == kind}


def scope_problem(world: World, goal: Iterable[Atom], plan: list[Action]) -> Compiled:
    """The ground problem of ``goal`` restricted to the scope of ``plan`` (see the module docstring), with costs."""
    goal = tuple(goal)
    for step in plan:
        if step[0] not in ACTION_SIGNATURES or len(step) != len(ACTION_SIGNATURES[step[0]]) + 1:
            raise InvalidPlan(f"unknown action {step!r}")
    places = _arguments(plan, ACTION_SIGNATURES, "location") | _arguments(goal, GOAL_SIGNATURES, "location")
    boxes = _arguments(plan, ACTION_SIGNATURES, "box") | _arguments(goal, GOAL_SIGNATURES, "box")
    unknown = sorted((places - world.places.keys()) | (boxes - world.boxes.keys()))
    if unknown:
        raise InvalidPlan(f"unknown object {unknown[0]}")
    scope_boxes = relevant_boxes(world, [("named", *sorted(boxes))])
    places |= {world.robot} | {world.box_place(b) for b in scope_boxes}
    return compile_state(world, world.graph(), LevelState.ground(world), goal, places, scope_boxes)


def check_ground_plan(world: World, goal: Iterable[Atom], plan: list[Action], with_up: bool) -> None:
    """Check a world-id plan on the full ground problem (all places, all boxes; restricted to the plan's scope,
    which gives the same verdict); ``InvalidPlan`` if it fails."""
    scoped = scope_problem(world, goal, plan)
    steps = scoped.plan_names(plan)
    simulate(scoped.problem, steps)
    if with_up:
        from elvira_pddl.domains.validate import validate_with_up

        validate_with_up(scoped.problem, steps)


#: the message of an outcome the planner gave no reason for
DEFAULT_MESSAGES = {
    PlanStatus.UNSOLVABLE: "the planner proved that no plan reaches the goal from the initial state",
    PlanStatus.TIMEOUT: "the planner found no plan within the time limit (--timeout)",
    PlanStatus.ERROR: "the planner failed without saying why",
}


def unreachable_reason(world: World, goal: Iterable[Atom]) -> str:
    """Why ``goal`` is out of the robot's reach, when a place it needs is not connected to the robot ('' if
    every place it needs is)."""
    reach = node_connected_component(world.graph(), world.robot)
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
