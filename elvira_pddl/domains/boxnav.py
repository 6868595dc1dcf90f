"""The box-stacking and navigation domain as a unified-planning model, and problems built on it.

Plain STRIPS with typing (no negative preconditions); with ``use_costs`` the domain adds ``:action-costs``:
``move`` costs the edge length in centimetres, manipulation costs ``MANIPULATION_COST``.
"""

from __future__ import annotations

from dataclasses import dataclass

import unified_planning.model as upm
from unified_planning.shortcuts import (
    BoolType,
    Fluent,
    InstantaneousAction,
    IntType,
    MinimizeActionCosts,
    Object,
    Problem,
    UserType,
)

from elvira_pddl.domains.problem import MANIPULATION_COST, PlanningProblem

DOMAIN_NAME = "boxnav"


@dataclass
class UpModel:
    """The unified-planning problem for a ``PlanningProblem`` and its objects by name."""

    problem: upm.Problem
    objects: dict[str, upm.Object]
    actions: dict[str, upm.InstantaneousAction]


def build_up_problem(task: PlanningProblem) -> UpModel:
    """Compile a ``PlanningProblem`` to a unified-planning ``Problem`` of the boxnav domain."""
    location = UserType("location")
    box = UserType("box")
    robot_at = Fluent("robot-at", BoolType(), l=location)
    connected = Fluent("connected", BoolType(), src=location, dst=location)
    box_at = Fluent("box-at", BoolType(), b=box, l=location)
    on = Fluent("on", BoolType(), b=box, under=box)
    on_floor = Fluent("on-floor", BoolType(), b=box)
    clear = Fluent("clear", BoolType(), b=box)
    holding = Fluent("holding", BoolType(), b=box)
    hand_empty = Fluent("hand-empty", BoolType())
    distance = Fluent("distance", IntType(), src=location, dst=location)

    move = InstantaneousAction("move", src=location, dst=location)
    s, d = move.parameter("src"), move.parameter("dst")
    move.add_precondition(robot_at(s))
    move.add_precondition(connected(s, d))
    move.add_effect(robot_at(d), True)
    move.add_effect(robot_at(s), False)

    pick_up = InstantaneousAction("pick-up", b=box, l=location)
    b, loc = pick_up.parameter("b"), pick_up.parameter("l")
    for pre in (robot_at(loc), box_at(b, loc), on_floor(b), clear(b), hand_empty()):
        pick_up.add_precondition(pre)
    pick_up.add_effect(holding(b), True)
    for gone in (box_at(b, loc), on_floor(b), clear(b), hand_empty()):
        pick_up.add_effect(gone, False)

    put_down = InstantaneousAction("put-down", b=box, l=location)
    b, loc = put_down.parameter("b"), put_down.parameter("l")
    put_down.add_precondition(robot_at(loc))
    put_down.add_precondition(holding(b))
    for new in (box_at(b, loc), on_floor(b), clear(b), hand_empty()):
        put_down.add_effect(new, True)
    put_down.add_effect(holding(b), False)

    stack = InstantaneousAction("stack", b=box, under=box, l=location)
    b, u, loc = stack.parameter("b"), stack.parameter("under"), stack.parameter("l")
    for pre in (robot_at(loc), holding(b), clear(u), box_at(u, loc)):
        stack.add_precondition(pre)
    for new in (on(b, u), box_at(b, loc), clear(b), hand_empty()):
        stack.add_effect(new, True)
    stack.add_effect(holding(b), False)
    stack.add_effect(clear(u), False)

    unstack = InstantaneousAction("unstack", b=box, under=box, l=location)
    b, u, loc = unstack.parameter("b"), unstack.parameter("under"), unstack.parameter("l")
    for pre in (robot_at(loc), on(b, u), clear(b), hand_empty(), box_at(b, loc)):
        unstack.add_precondition(pre)
    unstack.add_effect(holding(b), True)
    unstack.add_effect(clear(u), True)
    for gone in (on(b, u), box_at(b, loc), clear(b), hand_empty()):
        unstack.add_effect(gone, False)

    problem = Problem(task.name)
    fluents = {
        "robot-at": robot_at, "connected": connected, "box-at": box_at, "on": on, "on-floor": on_floor,
        "clear": clear, "holding": holding, "hand-empty": hand_empty,
    }
    for fluent in fluents.values():
        problem.add_fluent(fluent, default_initial_value=False)
    actions = {"move": move, "pick-up": pick_up, "put-down": put_down, "stack": stack, "unstack": unstack}
    for action in actions.values():
        problem.add_action(action)

    objects: dict[str, upm.Object] = {}
    for name in task.locations:
        objects[name] = Object(name, location)
    for name in task.boxes:
        objects[name] = Object(name, box)
    problem.add_objects(objects.values())

    for a, b_, _ in task.edges:
        problem.set_initial_value(connected(objects[a], objects[b_]), True)
        problem.set_initial_value(connected(objects[b_], objects[a]), True)
    for atom in task.init_atoms():
        fluent = fluents[atom[0]]
        problem.set_initial_value(fluent(*(objects[x] for x in atom[1:])), True)
    for atom in task.goal:
        problem.add_goal(fluents[atom[0]](*(objects[x] for x in atom[1:])))

    if task.use_costs:
        problem.add_fluent(distance, default_initial_value=0)
        for a, b_, cost in task.edges:
            problem.set_initial_value(distance(objects[a], objects[b_]), cost)
            problem.set_initial_value(distance(objects[b_], objects[a]), cost)
        costs = {
            move: distance(move.parameter("src"), move.parameter("dst")),
            pick_up: MANIPULATION_COST,
            put_down: MANIPULATION_COST,
            stack: MANIPULATION_COST,
            unstack: MANIPULATION_COST,
        }
        problem.add_quality_metric(MinimizeActionCosts(costs))
    return UpModel(problem, objects, actions)


def pddl_texts(task: PlanningProblem) -> tuple[str, str]:
    """Domain and problem PDDL text for a task (readable by any STRIPS planner; costs with ``use_costs``)."""
    from unified_planning.io import PDDLWriter

    writer = PDDLWriter(build_up_problem(task).problem, needs_requirements=True)
    domain = writer.get_domain().replace("(domain " + _up_domain_name(task) + ")", f"(domain {DOMAIN_NAME})")
    problem = writer.get_problem().replace("(:domain " + _up_domain_name(task) + ")", f"(:domain {DOMAIN_NAME})")
    return domain, problem


def _up_domain_name(task: PlanningProblem) -> str:
    return f"{task.name}-domain"
