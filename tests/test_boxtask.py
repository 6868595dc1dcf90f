"""The box domain's task built straight into the compiled search (``planner.boxtask``) is the task
``sas.sas_task`` builds: the same compiled operators, initial state and goal, the same actions for every
operator index, the same plans and counters (each plan checked by pyperplan on the problem's PDDL); malformed
problems are refused as ``sas_task`` refuses them."""

from __future__ import annotations

import dataclasses

import independent as ind
import pytest
from hypothesis import HealthCheck, given, settings
from test_engines import SOLVABLE, UNSOLVABLE
from test_inprocess import box_problems

from elvira_pddl.domains.problem import PlanningProblem
from elvira_pddl.errors import BadInput
from elvira_pddl.planner import boxtask, native, sas
from elvira_pddl.planner.inprocess_engine import InProcessEngine
from elvira_pddl.planner.sas import DeadlineReached, sas_task

pytestmark = pytest.mark.skipif(not native.available(), reason="the compiled search is not built")


def _check_same_task(problem: PlanningProblem) -> None:
    reference = sas_task(problem, mutexes=False)
    prepared = boxtask.prepare(problem)
    assert prepared.initial == reference.initial
    assert prepared.goal == reference.goal
    assert prepared.task.operator_count == len(reference.operators)
    assert prepared.task.compiled.arrays() == native.compiled(reference).arrays()  # type: ignore[attr-defined]
    assert [prepared.task.action(i) for i in range(len(reference.operators))] == [
        tuple(op.name.split()) for op in reference.operators]


@given(box_problems())
@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_random_problems_compile_to_the_sas_task(problem):
    try:
        sas_task(problem, mutexes=False)
    except BadInput as exc:
        with pytest.raises(BadInput, match=str(exc).split(":")[0]):
            boxtask.prepare(problem)
        return
    _check_same_task(problem)


@pytest.mark.parametrize("name", sorted(SOLVABLE) + sorted(UNSOLVABLE))
@pytest.mark.parametrize("use_costs", [True, False])
def test_the_engines_test_problems_compile_to_the_sas_task(name, use_costs):
    problems = SOLVABLE | UNSOLVABLE
    _check_same_task(dataclasses.replace(problems[name], use_costs=use_costs))


@given(box_problems())
@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_random_problems_are_solved_as_the_sas_task_is(problem):
    try:
        reference_task = sas_task(problem, mutexes=False)
    except BadInput:
        return
    for exact in (False, True):
        reference = native.search(reference_task, exact=exact)
        result = InProcessEngine(exact=exact).solve(problem)
        assert result.status.value == reference.status.value
        assert result.stats["expanded"] == reference.expanded
        assert result.stats["blind_expanded"] == reference.blind_expanded
        assert result.planner_cost == reference.cost
        assert result.plan == [tuple(reference_task.operators[i].name.split()) for i in reference.plan]
        if result.solved:
            ind.check_problem_plan(problem, result.plan)


def test_a_cached_task_serves_other_initial_states_and_goals():
    problem = SOLVABLE["buried"]
    first = boxtask.prepare(problem)
    a, b, _ = problem.edges[0]  # a place next to another, both in the robot's component
    moved = dataclasses.replace(problem, robot=b if problem.robot == a else a, goal=(("robot-at", a),))
    second = boxtask.prepare(moved)
    assert second.task is first.task
    _check_same_task(moved)


def test_many_boxes_and_stacks_compile_to_the_sas_task():
    places = tuple(f"p{i}" for i in range(6))
    edges = tuple((places[i], places[i + 1], 10 * (i + 1)) for i in range(5)) + (("p0", "p5", 77), ("p1", "p1", 5))
    boxes = tuple(f"b{i}" for i in range(5))
    problem = PlanningProblem("stacks", places, edges, boxes, "p2", (("b0", "p1"), ("b3", "p4")),
                              (("b1", "b0"), ("b2", "b1")), (("on", "b0", "b3"), ("box-at", "b2", "p5")),
                              holding="b4", sites=("p1", "p4", "p5", "p0", "nowhere"))
    _check_same_task(problem)
    result = InProcessEngine(exact=True).solve(problem)
    assert result.solved
    ind.check_problem_plan(problem, result.plan)


@pytest.mark.parametrize("change, message", [
    ({"locations": ("p0", "p0")}, "duplicate location"),
    ({"boxes": ("b1", "b1")}, "duplicate location or box"),
    ({"robot": "nowhere"}, "robot location"),
    ({"goal": (("box-at", "b1", "nowhere"),)}, "bad goal atom"),
    ({"edges": (("p0", "nowhere", 1),)}, "unknown location"),
])
def test_malformed_problems_are_refused_as_the_sas_task_refuses_them(change, message):
    base = PlanningProblem("bad", ("p0", "p1"), (("p0", "p1", 3),), ("b1",), "p0", (("b1", "p1"),), (),
                           (("robot-at", "p1"),))
    problem = dataclasses.replace(base, **change)
    with pytest.raises(BadInput, match=message):
        sas_task(problem)
    with pytest.raises(BadInput, match=message):
        boxtask.prepare(problem)


def test_a_passed_deadline_is_reported_while_writing_the_task():
    boxtask.clear_caches()
    sas.clear_caches()
    places = tuple(f"p{i}" for i in range(40))
    problem = PlanningProblem("late", places, tuple((places[i], places[i + 1], 1) for i in range(39)), ("b1",),
                              "p0", (("b1", "p3"),), (), (("box-at", "b1", "p9"),))
    with pytest.raises(DeadlineReached):
        boxtask.prepare(problem, deadline=0.0)
    assert boxtask.prepare(problem).task.operator_count == len(sas_task(problem).operators)


def test_the_c_builder_refuses_numbers_out_of_range():
    with pytest.raises(ValueError, match="out of range"):
        native.box_task(2, 1, (0, 2, 1), [0], [0], 1, False)
    with pytest.raises(ValueError, match="out of range"):
        native.box_task(2, 1, (0, 1, 1), [5], [0], 1, False)
    with pytest.raises(ValueError, match="out of range"):
        native.box_task(2, 1, (0, 1, 1), [0], [1], 1, False)
    with pytest.raises(ValueError, match="triples"):
        native.box_task(2, 1, (0, 1), [0], [0], 1, False)
    with pytest.raises(ValueError, match="distinct"):
        native.box_task(2, 2, (0, 1, 1), [0], [0, 0], 1, False)


@given(box_problems())
@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_the_python_map_numbers_are_the_extensions(problem):
    """``sas`` numbers a map in Python where the extension is not built: the same numbering, moves and
    components."""
    from elvira_pddl.planner.native import _search

    edges = problem.edges + (problem.edges[:1] if problem.edges else ())  # a duplicate edge keeps its place
    for use_costs in (True, False):
        assert sas._map_numbers(problem.locations, edges, use_costs) == _search.map_numbers(  # type: ignore[union-attr]
            problem.locations, edges, use_costs)
