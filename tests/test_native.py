"""The compiled search on domain-independent SAS+ tasks: against Fast Downward's ``downward`` binary on the same
task text (random tasks and hand-made ones), unsolvable tasks, zero-cost operators, goals already true, bad input,
and its bounds (deadline, state and memory caps, Ctrl-C, the GIL released)."""

from __future__ import annotations

import os
import signal
import threading
import time
from dataclasses import dataclass, replace

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from elvira_pddl.errors import BadInput
from elvira_pddl.planner import fdlog, native
from elvira_pddl.planner.downward import run_downward
from elvira_pddl.planner.fast_engine import search_string
from elvira_pddl.planner.native import Algorithm, SearchStatus
from elvira_pddl.planner.sastask import SasOperator, SasTask, sas_task_text

pytestmark = pytest.mark.skipif(not native.available(), reason="the compiled search is not built")


def run_plan(task: SasTask, plan: tuple[int, ...]) -> tuple[int, ...]:
    """Apply ``plan`` (operator indices) from the initial state, checking every condition; the final state."""
    state = list(task.initial)
    for i in plan:
        op = task.operators[i]
        for var, val in op.prevail:
            assert state[var] == val, f"{op.name}: prevail ({var}, {val}) false"
        for var, pre, _ in op.effects:
            assert pre in (-1, state[var]), f"{op.name}: precondition ({var}, {pre}) false"
        for var, _, post in op.effects:
            state[var] = post
    for var, val in task.goal:
        assert state[var] == val, f"goal ({var}, {val}) false"
    return tuple(state)


def plan_cost(task: SasTask, plan: tuple[int, ...]) -> int:
    return sum(task.operators[i].cost if task.use_costs else 1 for i in plan)


def fast_downward(task: SasTask, algorithm: Algorithm) -> tuple[str, list[str], dict[str, float]]:
    """(status, plan as operator names, counters) from Fast Downward on the task's text."""
    run = run_downward(sas_task_text(task), search_string(algorithm.value, None), 60.0)
    log = fdlog.parse_search_log(run.stdout, run.exit_code)
    if run.exit_code in fdlog.EXIT_PLAN_FOUND_CODES and run.plan is not None:
        return "solved", [" ".join(step) for step in run.plan], log.stats()
    assert log.unsolvable, run.stdout[-300:] + run.stderr[-300:]
    return "unsolvable", [], log.stats()


@st.composite
def sas_tasks(draw: st.DrawFn) -> SasTask:
    """Small random SAS+ tasks: a few variables, operators with prevail conditions, effect conditions (or none)
    and costs from 0, an initial state and a goal on distinct variables, each goal value other than the initial
    one."""
    domains = draw(st.lists(st.integers(2, 5), min_size=1, max_size=6))
    n = len(domains)
    initial = tuple(draw(st.integers(0, d - 1)) for d in domains)
    operators = []
    for k in range(draw(st.integers(0, 40))):
        effect_vars = draw(st.lists(st.integers(0, n - 1), min_size=1, max_size=min(2, n), unique=True))
        effects = tuple((v, draw(st.integers(-1, domains[v] - 1)), draw(st.integers(0, domains[v] - 1)))
                        for v in effect_vars)
        others = [v for v in range(n) if v not in effect_vars]
        prevail_vars = draw(st.lists(st.sampled_from(others), max_size=1, unique=True)) if others else []
        prevail = tuple((v, draw(st.integers(0, domains[v] - 1))) for v in sorted(prevail_vars))
        operators.append(SasOperator(f"op{k}", prevail, effects, draw(st.integers(0, 5))))
    goal_vars = draw(st.lists(st.integers(0, n - 1), min_size=1, max_size=3, unique=True))
    goal_facts = [(v, draw(st.sampled_from([x for x in range(domains[v]) if x != initial[v]]))) for v in goal_vars]
    return SasTask(tuple(tuple(f"v{i}={x}" for x in range(d)) for i, d in enumerate(domains)), initial,
                   tuple(sorted(goal_facts)), tuple(operators), use_costs=draw(st.booleans()))


@settings(max_examples=120, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(task=sas_tasks(), algorithm=st.sampled_from(list(Algorithm)))
def test_random_tasks_are_solved_as_fast_downward_solves_them(task, algorithm):
    """Same verdict, the same plan step for step, and the same expanded/evaluated/generated counts."""
    result = native.search(task, algorithm, exact=True)
    status, fd_plan, fd_stats = fast_downward(task, algorithm)
    assert result.status.value == status
    if status == "solved":
        run_plan(task, result.plan)
        assert [task.operators[i].name for i in result.plan] == fd_plan
        assert result.cost == plan_cost(task, result.plan)
        assert (result.expanded, result.evaluated, result.generated) == (
            fd_stats["expanded"], fd_stats["evaluated"], fd_stats["generated"])
    else:
        assert result.plan == () and result.cost is None


def _logistics() -> SasTask:
    """A truck (at a, b or c) carries a package (at a, b, c or in the truck) from a to c; driving a-b-c is
    cheaper than the direct road a-c."""
    roads = {("a", "b"): 3, ("b", "c"): 3, ("a", "c"): 10}
    places = ("a", "b", "c")
    ops = []
    for (x, y), cost in roads.items():
        for p, q in ((x, y), (y, x)):
            ops.append(SasOperator(f"drive {p} {q}", (), ((0, places.index(p), places.index(q)),), cost))
    for i, p in enumerate(places):
        ops.append(SasOperator(f"load {p}", ((0, i),), ((1, i, 3),), 1))
        ops.append(SasOperator(f"unload {p}", ((0, i),), ((1, 3, i),), 1))
    return SasTask(variables=(places, places + ("truck",)), initial=(1, 0), goal=((1, 2),), operators=tuple(ops))


def test_a_hand_made_task_is_solved_with_the_cheap_roads():
    task = _logistics()
    result = native.search(task)
    assert result.status is SearchStatus.SOLVED
    assert [task.operators[i].name for i in result.plan] == [
        "drive b a", "load a", "drive a b", "drive b c", "unload c"]
    assert result.cost == 3 + 1 + 3 + 3 + 1
    assert run_plan(task, result.plan) == (2, 2)
    greedy = native.search(task, Algorithm.GREEDY)
    assert greedy.status is SearchStatus.SOLVED
    run_plan(task, greedy.plan)


@dataclass(frozen=True)
class _AttributeOperator:
    """An operator that is not a tuple: the compiled search reads its fields by name."""

    name: str
    prevail: tuple[tuple[int, int], ...]
    effects: tuple[tuple[int, int, int], ...]
    cost: int


@pytest.mark.parametrize("seed", range(4))
def test_operators_read_by_name_search_as_named_tuples_do(seed):
    """Operators given as objects with attributes compile to the same search as ``SasOperator``s (tuples, read
    by position): same plan and counters, on the tasks the tests compare with Fast Downward."""
    task = larger_task(seed)
    by_name = replace(task, operators=tuple(_AttributeOperator(*op) for op in task.operators))
    for algorithm in Algorithm:
        ours, theirs = native.search(task, algorithm), native.search(by_name, algorithm)
        assert ours.status is theirs.status
        assert (ours.plan, ours.expanded, ours.evaluated, ours.generated) == (
            theirs.plan, theirs.expanded, theirs.evaluated, theirs.generated)


def test_one_compiled_task_serves_many_initial_states_and_goals():
    task = _logistics()
    first = native.compiled(task)
    for truck in range(3):
        for package in range(4):
            for target in range(3):
                variant = SasTask(task.variables, (truck, package), ((1, target),), task.operators)
                assert native.compiled(variant) is first
                result = native.search(variant)
                assert result.status is SearchStatus.SOLVED
                run_plan(variant, result.plan)


def test_goals_already_true_need_no_plan():
    task = _logistics()
    done = SasTask(task.variables, (2, 2), ((1, 2), (0, 2)), task.operators)
    result = native.search(done)
    assert result.status is SearchStatus.SOLVED and result.plan == () and result.cost == 0
    assert result.expanded == 0 and result.evaluated == 1
    empty_goal = SasTask(task.variables, (0, 1), (), ())
    assert native.search(empty_goal).plan == ()


def test_zero_cost_operators_count_as_zero_in_the_plan_cost():
    ops = (SasOperator("free", (), ((0, 0, 1),), 0), SasOperator("paid", (), ((1, 0, 1),), 7))
    task = SasTask((("x0", "x1"), ("y0", "y1")), (0, 0), ((0, 1), (1, 1)), ops)
    result = native.search(task)
    assert result.status is SearchStatus.SOLVED and sorted(result.plan) == [0, 1] and result.cost == 7
    unit = SasTask(task.variables, task.initial, task.goal, ops, use_costs=False)
    assert native.search(unit).cost == 2


def _trap() -> SasTask:
    """Unsolvable although every goal fact is reachable on its own (the relaxation finds a plan): x may become 1
    only once y is 1, and y never becomes 0 again; the goal wants x = 1 and y = 0."""
    ops = (SasOperator("set-y", ((0, 0),), ((1, 0, 1),)), SasOperator("set-x", ((1, 1),), ((0, 0, 1),)))
    return SasTask((("x0", "x1"), ("y0", "y1")), (0, 0), ((0, 1), (1, 0)), ops)


@pytest.mark.parametrize("algorithm", list(Algorithm))
def test_unsolvable_tasks_are_reported(algorithm):
    trap = native.search(_trap(), algorithm)
    assert trap.status is SearchStatus.UNSOLVABLE and trap.expanded > 0
    # a goal value no operator produces: the initial state is a dead end
    task = _logistics()
    dead = native.search(SasTask(task.variables, task.initial, ((1, 2),), task.operators[:6]), algorithm)
    assert dead.status is SearchStatus.UNSOLVABLE and dead.expanded == 0 and dead.dead_ends == 1
    no_operators = native.search(SasTask((("a", "b"),), (0,), ((0, 1),), ()), algorithm)
    assert no_operators.status is SearchStatus.UNSOLVABLE


@pytest.mark.parametrize("task, message", [
    (SasTask((("a", "b"),), (2,), ((0, 1),), ()), "initial state"),
    (SasTask((("a", "b"),), (0,), ((1, 0),), ()), "goal"),
    (SasTask((("a", "b"),), (0,), ((0, 1),), (SasOperator("o", ((0, 5),), ((0, 0, 1),)),)), "out of range"),
    (SasTask((("a", "b"),), (0,), ((0, 1),), (SasOperator("o", (), ((0, -2, 1),)),)), "out of range"),
    (SasTask((("a", "b"),), (0,), ((0, 1),), (SasOperator("o", (), ((0, 0, 1),), -1),)), "negative cost"),
    (SasTask((("a", "b"),), (0, 0), ((0, 1),), ()), "initial state has 2 values"),
])
def test_malformed_tasks_are_bad_input(task, message):
    with pytest.raises(BadInput, match=message):
        native.search(task)


def hard_task(free: int = 40) -> SasTask:
    """The trap with ``free`` independent switches beside it: unsolvable, with 2^free states to explore."""
    trap = _trap()
    switches = tuple(SasOperator(f"flip {i}", (), ((2 + i, -1, 1),)) for i in range(free)) + tuple(
        SasOperator(f"unflip {i}", (), ((2 + i, -1, 0),)) for i in range(free))
    return SasTask(trap.variables + (("off", "on"),) * free, trap.initial + (0,) * free, trap.goal,
                   trap.operators + switches)


def test_the_deadline_stops_the_search():
    start = time.perf_counter()
    result = native.search(hard_task(), timeout=0.3)
    elapsed = time.perf_counter() - start
    assert result.status is SearchStatus.TIMEOUT and result.plan == ()
    assert 0.3 <= elapsed < 0.8
    assert result.expanded > 100


def test_state_and_memory_caps_end_the_search_with_a_status():
    capped = native.search(hard_task(), max_states=5000, timeout=60)
    assert capped.status is SearchStatus.LIMIT and capped.states == 5000
    assert "limit" in capped.message
    small = native.search(hard_task(), max_memory_mb=2, timeout=60)
    assert small.status is SearchStatus.LIMIT and 0 < small.states < 100_000


def test_the_search_releases_the_gil():
    """Python code runs while a search runs in another thread."""
    done: list[native.SearchResult] = []
    worker = threading.Thread(target=lambda: done.append(native.search(hard_task(), timeout=1.5)))
    worker.start()
    time.sleep(0.05)
    start = time.perf_counter()
    sum(range(2_000_000))
    spent = time.perf_counter() - start
    still_searching = worker.is_alive()
    worker.join()
    assert still_searching and spent < 1.0
    assert done and done[0].status is SearchStatus.TIMEOUT  # it searched until its deadline


def test_ctrl_c_interrupts_a_search():
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.2, os.kill, (os.getpid(), signal.SIGINT))
    start = time.perf_counter()
    try:
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            native.search(hard_task(), timeout=30)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    assert time.perf_counter() - start < 2.0


def larger_task(seed: int) -> SasTask:
    """A seeded random task with deeper searches than the hypothesis ones: 8 variables of 3-6 values, 80
    operators (each changing one or two variables, most with a condition on the old value), costs 0-9."""
    import numpy as np

    rng = np.random.default_rng(seed)
    domains = [int(d) for d in rng.integers(3, 7, size=8)]
    ops = []
    for k in range(80):
        effect_vars = rng.choice(8, size=int(rng.integers(1, 3)), replace=False)
        effects = tuple((int(v), int(rng.integers(domains[v])) if rng.random() < 0.8 else -1,
                         int(rng.integers(domains[v]))) for v in effect_vars)
        others = [v for v in range(8) if v not in effect_vars]
        prevail = () if rng.random() < 0.5 else ((int(o := rng.choice(others)), int(rng.integers(domains[o]))),)
        ops.append(SasOperator(f"op{k}", prevail, effects, int(rng.integers(0, 10))))
    initial = tuple(int(rng.integers(d)) for d in domains)
    goal = tuple(sorted((int(v), int((initial[v] + 1 + rng.integers(domains[v] - 1)) % domains[v]))
                        for v in rng.choice(8, size=3, replace=False)))
    return SasTask(tuple(tuple(f"v{i}={x}" for x in range(d)) for i, d in enumerate(domains)), initial, goal,
                   tuple(ops), use_costs=bool(seed % 3))


@pytest.mark.parametrize("algorithm", list(Algorithm))
@pytest.mark.parametrize("seed", range(12))
def test_larger_random_tasks_are_solved_as_fast_downward_solves_them(seed, algorithm):
    task = larger_task(seed)
    result = native.search(task, algorithm, exact=True)
    status, fd_plan, fd_stats = fast_downward(task, algorithm)
    assert result.status.value == status
    assert (result.expanded, result.evaluated, result.generated) == (
        fd_stats["expanded"], fd_stats["evaluated"], fd_stats["generated"])
    if status == "solved":
        run_plan(task, result.plan)
        assert [task.operators[i].name for i in result.plan] == fd_plan


def optimal_cost(task: SasTask) -> int | None:
    """The optimal plan cost by Fast Downward's A* with the blind heuristic (None: unsolvable)."""
    run = run_downward(sas_task_text(task), "astar(blind())", 60.0)
    log = fdlog.parse_search_log(run.stdout, run.exit_code)
    if run.exit_code in fdlog.EXIT_PLAN_FOUND_CODES and run.plan is not None:
        return int(log.stats()["plan_cost"])
    assert log.unsolvable
    return None


def _check_race(task: SasTask) -> native.SearchResult:
    """The raced search gives Fast Downward's weighted A* plan and counters, or (when the blind search ended
    first) an optimal plan: never a dearer one than Fast Downward's."""
    result = native.search(task)
    status, fd_plan, fd_stats = fast_downward(task, Algorithm.WASTAR)
    assert result.status.value == status
    if result.optimal:
        assert result.cost == optimal_cost(task)
        if status == "solved":
            run_plan(task, result.plan)
            assert result.cost == plan_cost(task, result.plan) <= fd_stats["plan_cost"]
    else:
        assert [task.operators[i].name for i in result.plan] == fd_plan
        assert (result.expanded, result.evaluated, result.generated) == (
            fd_stats["expanded"], fd_stats["evaluated"], fd_stats["generated"])
    return result


@settings(max_examples=80, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(task=sas_tasks())
def test_the_race_gives_fast_downwards_plan_or_an_optimal_one(task):
    _check_race(task)


@pytest.mark.parametrize("seed", range(12))
def test_the_race_on_larger_tasks(seed):
    result = _check_race(larger_task(seed))
    assert result.blind_expanded > 0 or result.evaluated == 1  # a dead end at once ends the race first


def test_the_blind_search_gives_up_on_large_state_spaces():
    """2^40 states: the blind search stops at its cap and the weighted A* searches on alone."""
    result = native.search(hard_task(), timeout=1.0)
    assert result.status is SearchStatus.TIMEOUT and not result.optimal
    assert 0 < result.blind_expanded < 4096 < result.states


def test_the_deadline_also_bounds_compiling_a_large_task():
    """A 60,000-operator chain: compiling it takes longer than the limit; nothing half-built is kept."""
    n = 60_000
    ops = tuple(SasOperator(f"step {i}", (), ((0, i, i + 1),)) for i in range(n))
    task = SasTask((tuple(str(i) for i in range(n + 1)),), (0,), ((0, 3),), ops)
    start = time.perf_counter()
    result = native.search(task, timeout=0.001)
    assert result.status is SearchStatus.TIMEOUT and result.states == 0  # stopped before any search
    assert time.perf_counter() - start < 0.5
    solved = native.search(task, timeout=60)
    assert solved.status is SearchStatus.SOLVED and solved.plan == (0, 1, 2)


@pytest.mark.parametrize("seed", range(4))
def test_work_units_are_counted_for_every_search_and_repeat_exactly(seed):
    """The work units (FF evaluations by the size of their relaxation, the raced blind search's expansions) are
    a count: the same on every run of a task; every FF evaluation of one search counts the same units (the size of
    its relaxation), and a search without the race has no blind work."""
    task = larger_task(seed)
    raced, again = native.search(task), native.search(task)
    assert raced.ff_work > 0 and (raced.ff_work, raced.blind_work) == (again.ff_work, again.blind_work)
    assert (raced.blind_work > 0) == (raced.blind_expanded > 0)
    exact = native.search(task, exact=True)
    for alone in (exact, native.search(task, Algorithm.GREEDY)):
        assert alone.blind_work == 0 and alone.ff_work > 0 and alone.ff_work % alone.evaluated == 0
    per_evaluation = exact.ff_work // exact.evaluated
    assert raced.ff_work == (raced.evaluated - raced.reopened) * per_evaluation


def test_a_search_out_of_time_before_it_starts_reports_no_work():
    """A deadline already passed: the result is whole (every counter, the work units 0), not a shorter tuple."""
    task = hard_task()
    result = native.run(native.compiled(task), task.initial, task.goal, timeout=0.0)
    assert result.status is SearchStatus.TIMEOUT and result.plan == () and result.cost is None
    assert (result.expanded, result.ff_work, result.blind_work) == (0, 0, 0)
