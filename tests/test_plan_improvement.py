"""Plan improvement's fast paths give what the plain definitions give.

* Shortest-route trees: the compiled Dijkstra (``elvira_pddl._routes``) against the Python one, on drawn graphs
  with many equal-cost routes (the two must pick the same route, not only one as short), and ``Routes`` without
  the extension.
* Action elimination: ``eliminate_actions`` (manipulations checked alone, from the state kept as the scan goes)
  against the definition it replaces, which replays every step from the start for each manipulation it tries,
  on greedy plans of drawn problems and on the same plans with a pointless pick-up and put-down put in. Every
  result is also checked by pyperplan on the problem's PDDL (``independent.check_problem_plan``).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import independent as ind
import pytest
from drawn import drawn_problems
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from elvira_pddl.domains import routes as routes_module
from elvira_pddl.domains.improve import edge_costs, eliminate_actions, metric_cost
from elvira_pddl.domains.problem import Action, PlanningProblem
from elvira_pddl.domains.routes import Routes, _dijkstra
from elvira_pddl.domains.semantics import InvalidPlan, State, apply_step, simulate
from elvira_pddl.planner.inprocess_engine import InProcessEngine

needs_compiled = pytest.mark.skipif(
    routes_module._compiled is None, reason="the _routes extension is not built (no C compiler at install time)")


@st.composite
def _graphs(draw: st.DrawFn) -> tuple[list[str], dict[tuple[str, str], int]]:
    names = draw(st.lists(st.text(alphabet="abxyz", min_size=1, max_size=3), min_size=1, max_size=12, unique=True))
    costs: dict[tuple[str, str], int] = {}
    for _ in range(draw(st.integers(0, 3 * len(names)))):
        a, b = draw(st.sampled_from(names)), draw(st.sampled_from(names))
        if a == b:
            continue
        c = draw(st.integers(0, 3))  # small costs: many routes of equal cost
        costs[(a, b)] = c
        if draw(st.integers(0, 3)):  # mostly both ways, as edge_costs gives them; sometimes one way only
            costs[(b, a)] = c
    return names, costs


def _python_moves(costs: dict[tuple[str, str], int], a: str, b: str) -> list[Action] | None:
    adjacency: dict[str, list[tuple[str, int]]] = {}
    for (u, v), c in costs.items():
        adjacency.setdefault(u, []).append((v, c))
    dist, back = _dijkstra(adjacency, a)
    if b not in dist:
        return None
    path = [b]
    while path[-1] != a:
        path.append(back[path[-1]])
    path.reverse()
    return [("move", u, v) for u, v in itertools.pairwise(path)]


def _same_as_python(routes: Routes, names: list[str], costs: dict[tuple[str, str], int]) -> None:
    adjacency: dict[str, list[tuple[str, int]]] = {}
    for (u, v), c in costs.items():
        adjacency.setdefault(u, []).append((v, c))
    for a in [*names, "not-a-place"]:
        dist, _ = _dijkstra(adjacency, a)
        assert routes.distances(a) == dist
        for b in [*names, "not-a-place"]:
            assert routes.distance(a, b) == dist.get(b, math.inf)
            if b in dist:
                assert routes.moves(a, b) == _python_moves(costs, a, b)


@needs_compiled
@settings(max_examples=200, deadline=None)
@given(_graphs())
def test_compiled_trees_give_the_python_dijkstras_distances_and_routes(graph) -> None:
    names, costs = graph
    routes = Routes(costs)
    assert routes._graph is not None  # the compiled trees answer
    _same_as_python(routes, names, costs)


@settings(max_examples=50, deadline=None)
@given(_graphs())
def test_routes_without_the_extension_are_the_same(graph) -> None:
    names, costs = graph
    saved, routes_module._compiled = routes_module._compiled, None
    try:
        routes = Routes(costs)
    finally:
        routes_module._compiled = saved
    assert routes._graph is None
    _same_as_python(routes, names, costs)


def test_costs_the_compiled_trees_cannot_hold_are_searched_in_python() -> None:
    costs = {("a", "b"): 2**40, ("b", "a"): 2**40, ("b", "c"): 1, ("c", "b"): 1}
    routes = Routes(costs)
    assert routes._graph is None
    assert routes.distance("a", "c") == 2**40 + 1
    assert routes.moves("a", "c") == [("move", "a", "b"), ("move", "b", "c")]


def _eliminate_by_replay(problem: PlanningProblem, plan: Sequence[Action]) -> list[Action]:
    """Greedy action elimination as defined: for each manipulation in turn, replay the plan from the start without
    it, dropping every later step no longer applicable; keep the result when it still reaches the goal and costs
    less."""
    costs = edge_costs(problem)
    edges = set(costs)
    current, best = list(plan), metric_cost(problem, plan, costs)
    i = 0
    while i < len(current):
        if current[i][0] == "move":
            i += 1
            continue
        state = State.initial(problem).atoms
        for step in current[:i]:
            apply_step(edges, state, step)
        kept = current[:i]
        for step in current[i + 1:]:
            try:
                apply_step(edges, state, step)
            except InvalidPlan:
                continue
            kept.append(step)
        if all(a in state for a in problem.goal) and metric_cost(problem, kept, costs) < best:
            current, best = kept, metric_cost(problem, kept, costs)
        else:
            i += 1
    return current


def _with_pointless_pair(problem: PlanningProblem, plan: list[Action]) -> list[Action] | None:
    """``plan`` with a box picked up and put down again where it lies, at the first step where the robot stands
    by a clear box on the floor with its hand empty; None when it never does."""
    edges = set(edge_costs(problem))
    state = State.initial(problem).atoms
    for i in range(len(plan) + 1):
        here = next(a[1] for a in state if a[0] == "robot-at")
        if ("hand-empty",) in state:
            for box in problem.boxes:
                if {("box-at", box, here), ("on-floor", box), ("clear", box)} <= state:
                    return [*plan[:i], ("pick-up", box, here), ("put-down", box, here), *plan[i:]]
        if i < len(plan):
            apply_step(edges, state, plan[i])
    return None


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(drawn_problems())
def test_elimination_gives_what_the_replay_definition_gives(problem: PlanningProblem) -> None:
    found = InProcessEngine("greedy").solve(problem, 20)
    if not found.solved:
        return
    plans = [list(found.plan)]
    padded = _with_pointless_pair(problem, list(found.plan))
    if padded is not None:
        simulate(problem, padded)
        plans.append(padded)
    for plan in plans:
        eliminated = eliminate_actions(problem, plan)
        assert eliminated == _eliminate_by_replay(problem, plan)
        ind.check_problem_plan(problem, eliminated)
    if padded is not None:  # the pair is dropped, whatever else is
        assert metric_cost(problem, eliminate_actions(problem, padded)) < metric_cost(problem, padded)


def test_edge_cost_tables_are_shared_only_by_problems_with_the_same_edges_and_metric() -> None:
    edges = (("a", "b", 7), ("b", "c", 2))
    problem = PlanningProblem("p", ("a", "b", "c"), edges, (), "a", (), (), (("robot-at", "c"),))
    assert edge_costs(problem) == {("a", "b"): 7, ("b", "a"): 7, ("b", "c"): 2, ("c", "b"): 2}
    same_edges = PlanningProblem("q", ("a", "b", "c"), edges, (), "b", (), (), (("robot-at", "a"),))
    assert edge_costs(same_edges) is edge_costs(problem)
    unit = PlanningProblem("u", ("a", "b", "c"), edges, (), "a", (), (), (("robot-at", "c"),), use_costs=False)
    assert edge_costs(unit) == {("a", "b"): 1, ("b", "a"): 1, ("b", "c"): 1, ("c", "b"): 1}
    other = PlanningProblem("o", ("a", "b", "c"), (("a", "b", 7), ("b", "c", 3)), (), "a", (), (),
                            (("robot-at", "c"),))
    assert edge_costs(other)[("c", "b")] == 3
    assert edge_costs(problem)[("c", "b")] == 2
