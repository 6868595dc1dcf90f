"""Reordering a plan's manipulations (``domains.reorder``): or-opt, stopovers, and that every result is a plan.

The property tests draw small worlds (random trees with random edge costs, stacks, a box in the hand or not, goals
on boxes and the robot's place), plan them with unit-cost greedy search (which ignores distances, so its orders
leave room), and check that reordering keeps a valid plan that is never dearer; every plan, given or made, is
checked by pyperplan on the problem's PDDL (``independent.check_problem_plan``), the fixed cases' results by
unified-planning's validator as well.
"""

from __future__ import annotations

from dataclasses import replace

import independent as ind
from drawn import drawn_problems
from hypothesis import HealthCheck, given, settings

from elvira_pddl.domains.improve import edge_costs, improve_plan, metric_cost
from elvira_pddl.domains.problem import PlanningProblem
from elvira_pddl.domains.reorder import reorder_manipulations
from elvira_pddl.domains.semantics import simulate
from elvira_pddl.domains.validate import validate_with_up
from elvira_pddl.planner.inprocess_engine import InProcessEngine


def _line(n: int, **fields) -> PlanningProblem:
    """Locations l0 ... l{n-1} in a row, 100 apart."""
    locations = tuple(f"l{i}" for i in range(n))
    edges = tuple((f"l{i}", f"l{i + 1}", 100) for i in range(n - 1))
    return PlanningProblem(name="line", locations=locations, edges=edges, **fields)


def _with_moves(problem: PlanningProblem, manipulations: list[tuple[str, ...]]) -> list[tuple[str, ...]]:
    """The manipulations joined by moves along the line."""
    plan: list[tuple[str, ...]] = []
    here = int(problem.robot[1:])
    for step in manipulations:
        there = int(step[-1][1:])
        direction = 1 if there > here else -1
        plan += [("move", f"l{i}", f"l{i + direction}") for i in range(here, there, direction)]
        plan.append(step)
        here = there
    return plan


def test_or_opt_serves_the_near_box_first() -> None:
    problem = _line(5, boxes=("x", "y"), robot="l0", on_floor=(("x", "l1"), ("y", "l3")), on=(),
                    goal=(("box-at", "x", "l2"), ("box-at", "y", "l4")))
    far_first = _with_moves(problem, [("pick-up", "y", "l3"), ("put-down", "y", "l4"),
                                      ("pick-up", "x", "l1"), ("put-down", "x", "l2")])
    simulate(problem, far_first)
    ind.check_problem_plan(problem, far_first)
    better = reorder_manipulations(problem, far_first, edge_costs(problem))
    validate_with_up(problem, better)
    ind.check_problem_plan(problem, better)
    assert [s for s in better if s[0] != "move"] == [("pick-up", "x", "l1"), ("put-down", "x", "l2"),
                                                      ("pick-up", "y", "l3"), ("put-down", "y", "l4")]
    assert metric_cost(problem, better) == 404 < metric_cost(problem, far_first) == 804
    # routes and elimination alone cannot change the order: the reordering is what improve_plan adds
    unordered, improved = improve_plan(problem, far_first, reorder=False), improve_plan(problem, far_first)
    ind.check_problem_plan(problem, unordered)
    ind.check_problem_plan(problem, improved)
    assert metric_cost(problem, unordered) == 804
    assert metric_cost(problem, improved) == 404


def test_a_stopover_is_dropped_and_the_box_carried_straight_on() -> None:
    # x is carried past its goal to l4, set down there to carry y on, then taken back: a stopover
    problem = _line(6, boxes=("x", "y"), robot="l1", on_floor=(("x", "l1"), ("y", "l4")), on=(),
                    goal=(("box-at", "x", "l2"), ("box-at", "y", "l5")))
    detour = _with_moves(problem, [("pick-up", "x", "l1"), ("put-down", "x", "l4"), ("pick-up", "y", "l4"),
                                   ("put-down", "y", "l5"), ("pick-up", "x", "l4"), ("put-down", "x", "l2")])
    simulate(problem, detour)
    ind.check_problem_plan(problem, detour)
    better = reorder_manipulations(problem, detour, edge_costs(problem))
    validate_with_up(problem, better)
    ind.check_problem_plan(problem, better)
    assert [s for s in better if s[0] != "move"] == [("pick-up", "x", "l1"), ("put-down", "x", "l2"),
                                                      ("pick-up", "y", "l4"), ("put-down", "y", "l5")]
    assert metric_cost(problem, better) == 404 < metric_cost(problem, detour)


def test_a_tower_is_built_where_most_of_its_boxes_are() -> None:
    # the goal stacks y and z (both at l1) onto x (at l5) and does not say where: carrying x to l1 once beats
    # carrying y and z to l5 one by one
    problem = _line(6, boxes=("x", "y", "z"), robot="l0", on_floor=(("x", "l5"), ("y", "l1"), ("z", "l1")), on=(),
                    goal=(("on", "y", "x"), ("on", "z", "y")))
    to_x = _with_moves(problem, [("pick-up", "y", "l1"), ("stack", "y", "x", "l5"), ("pick-up", "z", "l1"),
                                 ("stack", "z", "y", "l5")])
    simulate(problem, to_x)
    ind.check_problem_plan(problem, to_x)
    better = reorder_manipulations(problem, to_x, edge_costs(problem))
    validate_with_up(problem, better)
    ind.check_problem_plan(problem, better)
    assert [s for s in better if s[0] != "move"] == [("pick-up", "x", "l5"), ("put-down", "x", "l1"),
                                                      ("pick-up", "y", "l1"), ("stack", "y", "x", "l1"),
                                                      ("pick-up", "z", "l1"), ("stack", "z", "y", "l1")]
    assert metric_cost(problem, better) == 906 < metric_cost(problem, to_x) == 1304
    # where the goal fixes the tower's place, it stays
    fixed = replace(problem, goal=problem.goal + (("box-at", "x", "l5"),))
    ind.check_problem_plan(fixed, to_x)
    assert reorder_manipulations(fixed, to_x, edge_costs(fixed)) == to_x


def test_a_base_move_is_judged_with_its_stopovers_dropped() -> None:
    # found by a search over drawn problems: the bases of both goal stacks are carried to l0 and the boxes on them
    # fetched one by one; that pays only once the stopovers the base moves leave behind are dropped as well
    edges = (("l0", "l1", 1), ("l0", "l2", 1))
    problem = PlanningProblem(name="drawn", locations=("l0", "l1", "l2"), edges=edges,
                              boxes=("b0", "b1", "b2", "b3", "b4", "b5"), robot="l0",
                              on_floor=(("b0", "l1"), ("b2", "l1"), ("b4", "l0")), on=(("b1", "b0"), ("b5", "b1")),
                              goal=(("box-at", "b0", "l0"), ("on", "b3", "b0"), ("on", "b1", "b3"),
                                    ("box-at", "b2", "l0"), ("on", "b5", "b2")), holding="b3")
    plan = [("move", "l0", "l1"), ("put-down", "b3", "l1"), ("unstack", "b5", "b1", "l1"), ("stack", "b5", "b2", "l1"),
            ("unstack", "b1", "b0", "l1"), ("stack", "b1", "b3", "l1"), ("pick-up", "b0", "l1"), ("move", "l1", "l0"),
            ("put-down", "b0", "l0"), ("move", "l0", "l1"), ("unstack", "b5", "b2", "l1"), ("put-down", "b5", "l1"),
            ("pick-up", "b2", "l1"), ("move", "l1", "l0"), ("put-down", "b2", "l0"), ("move", "l0", "l1"),
            ("pick-up", "b5", "l1"), ("move", "l1", "l0"), ("stack", "b5", "b2", "l0"), ("move", "l0", "l1"),
            ("unstack", "b1", "b3", "l1"), ("put-down", "b1", "l1"), ("pick-up", "b3", "l1"), ("move", "l1", "l0"),
            ("stack", "b3", "b0", "l0"), ("move", "l0", "l1"), ("pick-up", "b1", "l1"), ("move", "l1", "l0"),
            ("stack", "b1", "b3", "l0")]
    simulate(problem, plan)
    ind.check_problem_plan(problem, plan)
    better = reorder_manipulations(problem, plan, edge_costs(problem))
    validate_with_up(problem, better)
    ind.check_problem_plan(problem, better)
    assert metric_cost(problem, better) == 21 < metric_cost(problem, plan) == 29


def test_a_stopover_is_moved_to_where_the_robot_comes_back() -> None:
    # holding z, the robot drives to l0 to set it down and dig out x, which goes to l1, then fetches z back from
    # l0: z set down at l1 from the start saves the second round trip
    problem = _line(2, boxes=("x", "y", "z"), robot="l1", on_floor=(("x", "l0"),), on=(("y", "x"),), holding="z",
                    goal=(("box-at", "x", "l1"), ("on", "z", "x")))
    plan = _with_moves(problem, [("put-down", "z", "l0"), ("unstack", "y", "x", "l0"), ("put-down", "y", "l0"),
                                 ("pick-up", "x", "l0"), ("put-down", "x", "l1"), ("pick-up", "z", "l0"),
                                 ("stack", "z", "x", "l1")])
    simulate(problem, plan)
    ind.check_problem_plan(problem, plan)
    better = reorder_manipulations(problem, plan, edge_costs(problem))
    validate_with_up(problem, better)
    ind.check_problem_plan(problem, better)
    assert [s for s in better if s[0] != "move"] == [("put-down", "z", "l1"), ("unstack", "y", "x", "l0"),
                                                      ("put-down", "y", "l0"), ("pick-up", "x", "l0"),
                                                      ("put-down", "x", "l1"), ("pick-up", "z", "l1"),
                                                      ("stack", "z", "x", "l1")]
    assert metric_cost(problem, better) == 207 < metric_cost(problem, plan) == 407


def test_a_tower_of_boxes_from_far_apart_is_built_between_them() -> None:
    # x, y and z stand at the ends of a star's three arms; building the tower at its centre c, where no box
    # stands, saves the robot a trip along an arm
    edges = (("c", "a", 100), ("c", "b", 100), ("c", "d", 100))
    problem = PlanningProblem(name="star", locations=("a", "b", "c", "d"), edges=edges, boxes=("x", "y", "z"),
                              robot="c", on_floor=(("x", "a"), ("y", "b"), ("z", "d")), on=(),
                              goal=(("on", "y", "x"), ("on", "z", "y")))
    moves = {("c", "b"): [("move", "c", "b")], ("b", "a"): [("move", "b", "c"), ("move", "c", "a")],
             ("a", "d"): [("move", "a", "c"), ("move", "c", "d")], ("d", "a"): [("move", "d", "c"), ("move", "c", "a")]}
    at_x = [*moves["c", "b"], ("pick-up", "y", "b"), *moves["b", "a"], ("stack", "y", "x", "a"), *moves["a", "d"],
            ("pick-up", "z", "d"), *moves["d", "a"], ("stack", "z", "y", "a")]
    simulate(problem, at_x)
    ind.check_problem_plan(problem, at_x)
    better = reorder_manipulations(problem, at_x, edge_costs(problem))
    validate_with_up(problem, better)
    ind.check_problem_plan(problem, better)
    assert {s[-1] for s in better if s[0] == "stack"} == {"c"}
    assert metric_cost(problem, better) == 606 < metric_cost(problem, at_x) == 704


def test_a_box_is_taken_along_and_set_down_until_its_turn() -> None:
    # y, at the robot's start, goes on top of z, which goes onto x at l2; the plan fetches z first and comes back
    # for y. Carried along on the first trip and set down at l2 until z is stacked, y needs no trip of its own
    problem = _line(3, boxes=("x", "y", "z"), robot="l0", on_floor=(("x", "l2"), ("y", "l0"), ("z", "l2")), on=(),
                    goal=(("box-at", "x", "l2"), ("on", "z", "x"), ("on", "y", "z")))
    plan = _with_moves(problem, [("pick-up", "z", "l2"), ("stack", "z", "x", "l2"), ("pick-up", "y", "l0"),
                                 ("stack", "y", "z", "l2")])
    simulate(problem, plan)
    ind.check_problem_plan(problem, plan)
    better = reorder_manipulations(problem, plan, edge_costs(problem))
    validate_with_up(problem, better)
    ind.check_problem_plan(problem, better)
    assert [s for s in better if s[0] != "move"] == [("pick-up", "y", "l0"), ("put-down", "y", "l2"),
                                                      ("pick-up", "z", "l2"), ("stack", "z", "x", "l2"),
                                                      ("pick-up", "y", "l2"), ("stack", "y", "z", "l2")]
    assert metric_cost(problem, better) == 206 < metric_cost(problem, plan) == 604


def test_a_base_the_plan_carries_is_set_down_where_the_tower_is_best() -> None:
    # the plan carries x to l2 and builds there from boxes at l4: x set down at l4 in the first place
    problem = _line(5, boxes=("x", "y", "z"), robot="l0", on_floor=(("x", "l0"), ("y", "l4"), ("z", "l4")), on=(),
                    goal=(("on", "y", "x"), ("on", "z", "y")))
    plan = _with_moves(problem, [("pick-up", "x", "l0"), ("put-down", "x", "l2"), ("pick-up", "y", "l4"),
                                 ("stack", "y", "x", "l2"), ("pick-up", "z", "l4"), ("stack", "z", "y", "l2")])
    simulate(problem, plan)
    ind.check_problem_plan(problem, plan)
    better = reorder_manipulations(problem, plan, edge_costs(problem))
    validate_with_up(problem, better)
    ind.check_problem_plan(problem, better)
    assert [s for s in better if s[0] != "move"] == [("pick-up", "x", "l0"), ("put-down", "x", "l4"),
                                                      ("pick-up", "y", "l4"), ("stack", "y", "x", "l4"),
                                                      ("pick-up", "z", "l4"), ("stack", "z", "y", "l4")]
    assert metric_cost(problem, better) == 406 < metric_cost(problem, plan) == 1006


def test_a_plan_without_a_better_order_comes_back_unchanged() -> None:
    problem = _line(4, boxes=("x",), robot="l0", on_floor=(("x", "l1"),), on=(), goal=(("box-at", "x", "l3"),))
    plan = _with_moves(problem, [("pick-up", "x", "l1"), ("put-down", "x", "l3")])
    ind.check_problem_plan(problem, plan)
    assert reorder_manipulations(problem, plan, edge_costs(problem)) == plan


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(drawn_problems())
def test_reordering_keeps_a_plan_and_never_makes_it_dearer(problem: PlanningProblem) -> None:
    found = InProcessEngine("greedy").solve(problem, 20)
    if not found.solved:  # e.g. a box to stack on one that must stay in the hand: nothing to reorder
        return
    simulate(problem, found.plan)
    ind.check_problem_plan(problem, found.plan)
    costs = edge_costs(problem)
    reordered = reorder_manipulations(problem, found.plan, costs)
    simulate(problem, reordered)
    ind.check_problem_plan(problem, reordered)
    improved = improve_plan(problem, found.plan)
    simulate(problem, improved)
    ind.check_problem_plan(problem, improved)
    assert metric_cost(problem, reordered) <= metric_cost(problem, found.plan)
    assert metric_cost(problem, improved) <= metric_cost(problem, found.plan)
    # only the boxes the plan moved are moved
    assert {s[1] for s in reordered if s[0] != "move"} <= {s[1] for s in found.plan if s[0] != "move"}
