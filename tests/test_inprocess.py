"""The in-process engine on box-domain problems: against Fast Downward on random problems (verdict, plan, cost,
counters), plans checked by the simulator, by pyperplan on the problem's PDDL and by unified-planning's validator,
its fallbacks, its bounds, the SAS+ task it shares with the Fast Downward path, and the registry."""

from __future__ import annotations

import ast
import dataclasses
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

import independent as ind
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_engines import SOLVABLE, UNSOLVABLE, hard_problem

from elvira_pddl.domains.problem import PlanningProblem
from elvira_pddl.domains.semantics import plan_cost, simulate
from elvira_pddl.domains.validate import validate_with_up
from elvira_pddl.errors import BadInput, UsageError
from elvira_pddl.planner import native, sas
from elvira_pddl.planner.base import Fallback, PlanResult, PlanStatus
from elvira_pddl.planner.fast_engine import FastEngine
from elvira_pddl.planner.inprocess_engine import InProcessEngine
from elvira_pddl.planner.registry import DEFAULT_ENGINE, ENGINE_NAMES, get_engine
from elvira_pddl.planner.sas import sas_task, sas_text
from elvira_pddl.planner.sastask import sas_task_text

needs_native = pytest.mark.skipif(not native.available(), reason="the compiled search is not built")


@st.composite
def box_problems(draw: st.DrawFn) -> PlanningProblem:
    """Random problems: 2-7 places joined by a random tree and a few shortcuts (sometimes a place cut off), up to
    three boxes in random towers or in the hand, a random goal of 1-3 atoms (some impossible), costs or not,
    manipulation sites or not."""
    n = draw(st.integers(2, 7))
    places = tuple(f"p{i}" for i in range(n))
    cut = n > 2 and draw(st.booleans()) and draw(st.booleans())
    linked = places[:-1] if cut else places
    edges = [(linked[draw(st.integers(0, i - 1))], linked[i], draw(st.integers(1, 500)))
             for i in range(1, len(linked))]
    for _ in range(draw(st.integers(0, 2))):
        a, b = draw(st.sampled_from(linked)), draw(st.sampled_from(linked))
        if a != b and not any({a, b} == {x, y} for x, y, _ in edges):  # one edge per pair
            edges.append((a, b, draw(st.integers(1, 900))))
    boxes = tuple(f"b{i}" for i in range(draw(st.integers(0, 3))))
    order = draw(st.permutations(boxes))
    holding = order[0] if order and draw(st.integers(0, 4)) == 0 else None
    on_floor, on, top = [], [], None
    for b in order:
        if b == holding:
            continue
        if top is not None and draw(st.booleans()):
            on.append((b, top))
        else:
            on_floor.append((b, draw(st.sampled_from(places))))
        top = b
    atoms = [("robot-at", draw(st.sampled_from(places))), ("hand-empty",)]
    for b in boxes:
        atoms += [("box-at", b, draw(st.sampled_from(places))), ("on-floor", b), ("clear", b), ("holding", b)]
        atoms += [("on", b, u) for u in boxes]
    goal = tuple(draw(st.lists(st.sampled_from(atoms), min_size=1, max_size=3, unique=True)))
    sites = None
    if draw(st.booleans()):
        sites = tuple(draw(st.lists(st.sampled_from(places), min_size=1, max_size=n, unique=True)))
    return PlanningProblem("random", places, tuple(edges), boxes, draw(st.sampled_from(places)), tuple(on_floor),
                           tuple(on), goal, holding=holding, use_costs=draw(st.booleans()), sites=sites)


def _same_as_fast_downward(problem: PlanningProblem, search: str) -> None:
    mine = InProcessEngine(search, exact=True).solve(problem, timeout=60)
    reference = FastEngine(search).solve(problem, timeout=60)
    assert mine.fallback is None
    assert mine.status is reference.status, mine.message
    if mine.solved:
        simulate(problem, mine.plan)
        ind.check_problem_plan(problem, mine.plan)  # Fast Downward's plan too: they are the same
        assert mine.planner_cost == (plan_cost(problem, mine.plan) if problem.use_costs else len(mine.plan))
        assert mine.planner_cost <= 1.02 * reference.planner_cost
        # the same search step for step: the same plan and the same counters
        assert mine.plan == reference.plan
        assert [mine.stats[k] for k in ("expanded", "evaluated", "generated")] == [
            reference.stats[k] for k in ("expanded", "evaluated", "generated")]
    else:
        assert mine.plan == []


@needs_native
@settings(max_examples=150, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(problem=box_problems())
def test_random_problems_are_solved_as_fast_downward_solves_them(problem):
    _same_as_fast_downward(problem, "wastar")


@needs_native
@settings(max_examples=60, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(problem=box_problems())
def test_random_problems_greedy_as_fast_downward_greedy(problem):
    _same_as_fast_downward(problem, "greedy")


def _raced_against_fast_downward(problem: PlanningProblem) -> PlanResult:
    """The default "wastar" (raced against a blind search): Fast Downward's plan and counters, or an optimal
    plan when the blind search ended first, never a dearer one; plans checked by both validators."""
    mine = InProcessEngine("wastar").solve(problem, timeout=60)
    reference = FastEngine("wastar").solve(problem, timeout=60)
    assert mine.fallback is None and mine.status is reference.status, mine.message
    if not mine.solved:
        return mine
    simulate(problem, mine.plan)
    validate_with_up(problem, mine.plan)
    ind.check_problem_plan(problem, mine.plan)
    assert mine.planner_cost == (plan_cost(problem, mine.plan) if problem.use_costs else len(mine.plan))
    if mine.stats["optimal"]:
        assert reference.planner_cost is not None and mine.planner_cost <= reference.planner_cost
    else:
        assert mine.plan == reference.plan
        assert [mine.stats[k] for k in ("expanded", "evaluated", "generated")] == [
            reference.stats[k] for k in ("expanded", "evaluated", "generated")]
    return mine


@needs_native
@settings(max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(problem=box_problems())
def test_random_problems_raced_are_never_dearer_than_fast_downward(problem):
    _raced_against_fast_downward(problem)


def ten_places() -> PlanningProblem:
    """A corridor of ten places with a loop; b2 sits on b1 at p4 and b1 must end on b2 at p8, the robot back at
    p0: about 1,400 reachable states, on which FF guides the weighted A* poorly (789 evaluations)."""
    locations = tuple(f"p{i}" for i in range(10))
    edges = tuple((locations[i], locations[i + 1], 100 + 10 * i) for i in range(9)) + (("p0", "p9", 400),)
    return PlanningProblem("ten-places", locations, edges, ("b1", "b2"), "p0", (("b1", "p4"),), (("b2", "b1"),),
                           (("on", "b1", "b2"), ("box-at", "b2", "p8"), ("robot-at", "p0")))


@needs_native
def test_on_a_small_state_space_the_blind_search_ends_the_race_with_an_optimal_plan():
    problem = ten_places()
    mine = _raced_against_fast_downward(problem)
    assert mine.stats["optimal"] == 1.0 and mine.stats["evaluated"] < 789
    optimal = FastEngine("astar(blind())").solve(problem, timeout=60)
    weighted = FastEngine("wastar").solve(problem, timeout=60)
    assert mine.planner_cost == optimal.planner_cost < weighted.planner_cost
    exact = InProcessEngine(exact=True).solve(problem, timeout=60)
    for result in (optimal, weighted, exact):
        ind.check_problem_plan(problem, result.plan)
    assert exact.stats["optimal"] == 0.0 and exact.stats["blind_expanded"] == 0 and exact.stats["evaluated"] == 789


@needs_native
@pytest.mark.parametrize("search", ["wastar", "greedy"])
@pytest.mark.parametrize("use_costs", [True, False], ids=["costs", "unit"])
@pytest.mark.parametrize("name", list(SOLVABLE))
def test_plans_pass_unified_plannings_validator(name, use_costs, search):
    problem = dataclasses.replace(SOLVABLE[name], use_costs=use_costs)
    result = InProcessEngine(search).solve(problem, timeout=60)
    assert result.solved and result.fallback is None
    simulate(problem, result.plan)
    validate_with_up(problem, result.plan)
    assert result.cpu_time_s is not None and 0 < result.cpu_time_s
    assert result.stats["expanded"] >= 0 and result.stats["search_time_s"] >= 0
    assert result.stats["process_cpu_s"] == 0.0  # no planner process: callers add their thread's CPU time


@needs_native
@settings(max_examples=12, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(problem=box_problems())
def test_random_plans_pass_unified_plannings_validator(problem):
    result = InProcessEngine().solve(problem, timeout=60)
    if result.solved:
        validate_with_up(problem, result.plan)


@needs_native
@pytest.mark.parametrize("name", list(UNSOLVABLE))
def test_unsolvable_problems_are_reported(name):
    result = InProcessEngine().solve(UNSOLVABLE[name], timeout=60)
    assert result.status is PlanStatus.UNSOLVABLE and result.plan == [] and result.fallback is None


@needs_native
def test_a_hard_problem_stops_at_its_time_limit():
    start = time.perf_counter()
    result = InProcessEngine().solve(hard_problem(), timeout=0.5)
    elapsed = time.perf_counter() - start
    assert result.status is PlanStatus.TIMEOUT and result.fallback is None
    assert elapsed < 1.0
    assert result.cpu_time_s is not None and 0 < result.cpu_time_s <= result.planning_time_s + 0.01


@needs_native
def test_a_memory_cap_is_an_error_not_a_crash():
    result = InProcessEngine(max_memory_mb=2).solve(hard_problem(), timeout=60)
    assert result.status is PlanStatus.ERROR
    assert "limit" in result.message and "\n" not in result.message


@needs_native
def test_concurrent_calls_from_threads_give_the_sequential_answers():
    problems = [dataclasses.replace(p, use_costs=c) for p in SOLVABLE.values() for c in (False, True)] * 3
    engine = InProcessEngine()
    expected = [engine.solve(p).plan for p in problems]
    for problem, plan in list(zip(problems, expected))[:len(SOLVABLE) * 2]:  # the first round: each problem once
        ind.check_problem_plan(problem, plan)
    with ThreadPoolExecutor(max_workers=4) as pool:
        results = list(pool.map(lambda p: engine.solve(p, timeout=60), problems))
    assert [r.plan for r in results] == expected


def test_searches_it_does_not_run_go_to_fast_downward():
    problem = SOLVABLE["buried"]
    result = InProcessEngine("optimal").solve(problem, timeout=60)
    assert result.fallback is Fallback.SEARCH and result.solved
    ind.check_problem_plan(problem, result.plan)
    assert result.planner_cost == FastEngine("optimal").solve(problem, timeout=60).planner_cost
    assert "process_cpu_s" in result.stats  # Fast Downward's own process did the work
    assert InProcessEngine("astar(blind())").solve(problem).fallback is Fallback.SEARCH
    with pytest.raises(UsageError, match="unknown search"):
        InProcessEngine("lama")


def test_problems_above_the_size_threshold_go_to_fast_downward():
    problem = SOLVABLE["stack"]
    engine = InProcessEngine(max_actions=problem.ground_action_count() - 1)
    result = engine.solve(problem, timeout=60)
    assert result.fallback is Fallback.SIZE and result.solved
    simulate(problem, result.plan)
    ind.check_problem_plan(problem, result.plan)
    assert InProcessEngine(max_actions=problem.ground_action_count()).fallback_reason(problem) is None


def test_without_the_compiled_search_problems_go_to_fast_downward(monkeypatch):
    monkeypatch.setattr(native, "_search", None)
    result = InProcessEngine().solve(SOLVABLE["holding"], timeout=60)
    assert result.fallback is Fallback.UNAVAILABLE and result.solved
    ind.check_problem_plan(SOLVABLE["holding"], result.plan)


@needs_native
def test_malformed_problems_raise_bad_input():
    problem = dataclasses.replace(SOLVABLE["stack"], goal=(("box-at", "nobox", "p1"),))
    with pytest.raises(BadInput, match="bad goal atom"):
        InProcessEngine().solve(problem)


@pytest.mark.parametrize("use_costs", [True, False], ids=["costs", "unit"])
@pytest.mark.parametrize("problem", list(SOLVABLE.values()) + list(UNSOLVABLE.values()), ids=lambda p: p.name)
def test_fast_downwards_text_is_the_text_of_the_shared_task(problem, use_costs):
    problem = dataclasses.replace(problem, use_costs=use_costs)
    task = sas_task(problem)
    task.check()
    assert sas_text(problem) == sas_task_text(task)
    assert sas_task(problem).operators is task.operators  # the cached tuple: compiled once per component


@settings(max_examples=80, deadline=None, derandomize=True)
@given(problem=box_problems())
def test_a_map_cached_for_other_boxes_gives_the_same_task(problem):
    """The map's share of a task (numbering, value names, move operators) is cached by the map's content and
    shared by every box set on it: a task built on a map that another box set cached is the task built cold,
    and its move operators are the other task's objects."""
    other = dataclasses.replace(problem, boxes=(), on_floor=(), on=(), holding=None,
                                goal=(("robot-at", problem.robot),), sites=None, stack_pairs=None)
    sas.clear_caches()
    try:
        cold = sas_task(problem)
    except BadInput:
        return
    sas.clear_caches()
    moves = sas_task(other).operators
    warm = sas_task(problem)
    assert warm.operators is not cold.operators
    assert warm == cold
    assert sas_task_text(warm) == sas_task_text(cold)
    assert all(a is b for a, b in zip(warm.operators, moves)) and all(op.name.startswith("move ") for op in moves)


@settings(max_examples=80, deadline=None, derandomize=True)
@given(problem=box_problems())
def test_text_and_task_agree_on_random_problems(problem):
    try:
        task = sas_task(problem)
    except BadInput:
        with pytest.raises(BadInput):
            sas_text(problem)
        return
    assert sas_text(problem) == sas_task_text(task)


def test_registry_names_default_and_errors():
    assert ENGINE_NAMES == ("inprocess", "fast", "up")
    assert DEFAULT_ENGINE == "inprocess"
    assert isinstance(get_engine(), InProcessEngine)
    assert isinstance(get_engine("inprocess", "greedy"), InProcessEngine)
    with pytest.raises(UsageError, match="unknown engine"):
        get_engine("ff")


def test_the_in_process_and_fast_engines_do_not_import_unified_planning():
    code = ("import sys\n"
            "from elvira_pddl.domains.problem import PlanningProblem\n"
            "from elvira_pddl.planner.registry import get_engine\n"
            "p = PlanningProblem('t', ('a', 'b'), (('a', 'b', 5),), ('x',), 'a', (('x', 'a'),), (),\n"
            "                    (('box-at', 'x', 'b'),))\n"
            "a, b = get_engine('inprocess').solve(p), get_engine('fast').solve(p)\n"
            "assert a.solved and b.solved\n"
            "print('unified_planning' in sys.modules)\n"
            "print(repr(a.plan)); print(repr(b.plan))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    flag, *plans = out.stdout.strip().splitlines()
    assert flag == "False"
    problem = PlanningProblem("t", ("a", "b"), (("a", "b", 5),), ("x",), "a", (("x", "a"),), (), (("box-at", "x", "b"),))
    for plan in plans:
        ind.check_problem_plan(problem, ast.literal_eval(plan))


@needs_native
def test_hpwa_and_flat_planning_report_cpu_time_with_the_in_process_engine(line_world):
    from elvira_pddl.hierarchy.builders import rooms_hierarchy
    from elvira_pddl.methods import plan_task

    goal = (("on", "b2", "b3"),)
    for method, hierarchy in (("flat", None), ("hpwa", rooms_hierarchy(line_world))):
        result = plan_task(line_world, goal, InProcessEngine(), hierarchy, method)
        assert result.solved, result.message
        ind.check_world_plan(line_world, goal, result.plan, cost=result.cost)
        assert result.cpu_time_s is not None and 0 < result.cpu_time_s <= result.planning_time_s + 0.01
