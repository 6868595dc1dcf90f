"""The shared checks of accepted plans (``independent.check_problem_plan``, ``check_world_plan``,
``checked_planner``) accept valid plans and reject broken ones, on the full export and on the scope of a world too
big to ground whole, and a reported cost that is not the metres driven."""

from __future__ import annotations

import independent as ind
import numpy as np
import pytest
from test_engines import SOLVABLE

from elvira_pddl.campus import generate_campus
from elvira_pddl.generator import generate_world
from elvira_pddl.methods import plan_task
from elvira_pddl.planner.registry import get_engine
from elvira_pddl.taskgen import random_tasks

FAST = get_engine("fast")


def _broken(plan: list[tuple[str, ...]]) -> dict[str, list[tuple[str, ...]]]:
    """Variants of a valid plan that no validator may accept."""
    first = plan[0]
    return {
        "truncated": plan[:-1],
        "first step dropped": plan[1:],
        "unknown object": [(first[0], first[1], "nowhere")] + plan[1:],
        "wrong arity": [("pick-up", "b1")] + plan,
        "unknown action": [("fly", *first[1:])] + plan[1:],
    }


def test_a_problems_plan_is_accepted_and_its_broken_variants_are_not() -> None:
    problem = SOLVABLE["buried"]
    result = FAST.solve(problem, timeout=60)
    assert result.solved
    ind.check_problem_plan(problem, result.plan, tarski=True)
    for bad in _broken(result.plan).values():
        with pytest.raises(ind.PlanInvalid):
            ind.check_problem_plan(problem, bad)
        with pytest.raises(ind.PlanInvalid):
            ind.check_problem_plan(problem, bad, tarski=True)


@pytest.mark.parametrize("size", ["full", "scope"])
def test_a_worlds_plan_is_accepted_and_its_broken_variants_and_wrong_cost_are_not(size: str) -> None:
    world = generate_world(6, 11, n_boxes=6) if size == "full" else generate_campus(2, 2, 6, seed=8, n_boxes=24)
    places, connections = len(world.places), len(world.connections)
    grounded = ind._operator_estimate(places, connections, len(world.boxes))
    assert (grounded > ind.PYPERPLAN_MAX_OPERATORS) == (size == "scope")
    task = next(t for t in random_tasks(world, 4, np.random.default_rng(2)) if t.goal[0][0] != "robot-at")
    result = plan_task(world, task.goal, FAST, validate=False)
    assert result.solved and result.cost is not None
    ind.check_world_plan(world, task.goal, result.plan, cost=result.cost)
    for bad in _broken(result.plan).values():
        with pytest.raises(ind.PlanInvalid):
            ind.check_world_plan(world, task.goal, bad)
    with pytest.raises(ind.PlanInvalid, match="reported cost"):
        ind.check_world_plan(world, task.goal, result.plan, cost=result.cost + 1.0)
    with pytest.raises(ind.PlanInvalid):  # the plan of another goal
        ind.check_world_plan(world, (("robot-at", next(p for p in world.places if p != world.robot)),) + task.goal,
                             [])


def test_a_checked_planner_passes_valid_plans_on_and_stops_an_invalid_one(line_world) -> None:
    goal = (("robot-at", "p3"),)
    checked: list = []
    good = ind.checked_planner(lambda world, g: [("move", "p1", "p2"), ("move", "p2", "p3")], checked)
    assert good(line_world, goal) == [("move", "p1", "p2"), ("move", "p2", "p3")] and len(checked) == 1
    assert ind.checked_planner(lambda world, g: None, checked)(line_world, goal) is None and len(checked) == 1
    with pytest.raises(ind.PlanInvalid):
        ind.checked_planner(lambda world, g: [("move", "p1", "p3")])(line_world, goal)
