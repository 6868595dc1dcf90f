"""Making a valid plan cheaper without planning again: shortest routes, action elimination, reordering.

Greedy searches solve the large multi-box problems fast but drive detours (unit-cost greedy does not look at
lengths), serve the boxes in a poor order and sometimes carry a box back and forth. ``improve_plan`` repeats
three steps that keep a plan valid and never make it dearer, until none helps:

* **routes**: every maximal run of moves between two manipulations is replaced by a shortest path between its
  ends (moves change nothing but the robot's place, so any path between the same ends does);
* **elimination** (greedy action elimination, Nakhost and Müller 2010): a manipulation is dropped together with
  every later action that is no longer applicable without it, when the rest still reaches the goal and costs
  less;
* **reordering** (``reorder``): the manipulations reordered by or-opt and stopovers dropped, the moves between
  them shortest routes.

Costs are the problem's own (edge costs for moves with action costs, else one per action).
"""

from __future__ import annotations

import threading
from collections.abc import Sequence

from elvira_pddl.domains.problem import Action, Atom, PlanningProblem
from elvira_pddl.domains.reorder import reorder_manipulations
from elvira_pddl.domains.routes import Routes
from elvira_pddl.domains.semantics import State, applicable_steps, apply_step, drive, steps_cost

#: Rounds of (routes, elimination, reordering) at most.
MAX_ROUNDS = 4


#: The tables ``edge_costs`` made last, by the identity of the problem's edges (the portfolio prices a problem's
#: plans several times, and the compiler hands out one edges tuple per node set): key -> (edges, table).
_EDGE_COSTS: dict[tuple[int, bool], tuple[tuple[tuple[str, str, int], ...], dict[tuple[str, str], int]]] = {}
#: How many tables ``edge_costs`` keeps.
EDGE_COSTS_KEPT = 8
_EDGE_COSTS_LOCK = threading.Lock()


def edge_costs(problem: PlanningProblem) -> dict[tuple[str, str], int]:
    """The cost of each move, both directions of every edge, under the problem's metric (a table shared by the
    calls for the same edges: read it, never change it)."""
    unit = not problem.use_costs
    key = (id(problem.edges), unit)
    known = _EDGE_COSTS.get(key)
    if known is not None and known[0] is problem.edges:
        return known[1]
    costs: dict[tuple[str, str], int] = {}
    for a, b, c in problem.edges:
        costs[(a, b)] = costs[(b, a)] = 1 if unit else c
    with _EDGE_COSTS_LOCK:  # planning threads may share the tables (the life-long optimizers' two GAs)
        while len(_EDGE_COSTS) >= EDGE_COSTS_KEPT:
            _EDGE_COSTS.pop(next(iter(_EDGE_COSTS)))
        _EDGE_COSTS[key] = (problem.edges, costs)
    return costs


def metric_cost(problem: PlanningProblem, plan: Sequence[Action], costs: dict[tuple[str, str], int] | None = None
              ) -> int:
    """The plan's cost under the problem's metric."""
    costs = edge_costs(problem) if costs is None else costs
    return steps_cost(plan, costs, problem.manipulation_cost)


def shorten_routes(problem: PlanningProblem, plan: Sequence[Action],
                   costs: dict[tuple[str, str], int] | None = None, routes: Routes | None = None) -> list[Action]:
    """``plan`` with each run of moves replaced by a shortest path between its ends (when that is cheaper);
    ``routes``: the shortest routes over ``costs``, when the caller has them already."""
    costs = edge_costs(problem) if costs is None else costs
    routes = Routes(costs) if routes is None else routes
    result: list[Action] = []
    i = 0
    while i < len(plan):
        if plan[i][0] != "move":
            result.append(plan[i])
            i += 1
            continue
        j = i
        while j < len(plan) and plan[j][0] == "move":
            j += 1
        run = plan[i:j]
        start, end = run[0][1], run[-1][2]
        steps = routes.moves(start, end) if routes.distance(start, end) < float("inf") else run
        if metric_cost(problem, steps, costs) < metric_cost(problem, run, costs):
            result.extend(steps)
        else:
            result.extend(run)
        i = j
    return result


def _goal_holds(atoms: set[Atom], goal: Sequence[Atom]) -> bool:
    return all(a in atoms for a in goal)


def eliminate_actions(problem: PlanningProblem, plan: Sequence[Action],
                      costs: dict[tuple[str, str], int] | None = None) -> list[Action]:
    """Greedy action elimination of manipulations (see the module docstring) in ``plan``, a valid plan.

    Only manipulations are dropped and a manipulation never moves the robot, so every move of a valid plan stays
    applicable and the robot is where the plan's own moves take it: a candidate is checked by applying its
    manipulations alone, the robot set at each one's place, from the state before the dropped one (kept as the
    scan goes), not by replaying every step from the start."""
    costs = edge_costs(problem) if costs is None else costs
    edges = costs.keys()  # the moves' pairs (membership only)
    manipulation = problem.manipulation_cost
    current = list(plan)
    end = _robot_after(problem.robot, current)
    prefix = State.initial(problem).atoms  # the state before current[i]
    here = problem.robot
    i = 0
    while i < len(current):
        if current[i][0] == "move":  # a run of moves takes the robot to its last move's end
            j = i + 1
            while j < len(current) and current[j][0] == "move":
                j += 1
            here = drive(prefix, here, current[j - 1][2])
            i = j
            continue
        state = set(prefix)
        rest, at = applicable_steps(edges, state, here, current[i + 1:])
        kept = current[:i] + rest
        drive(state, at, end)
        # only manipulations are dropped: the candidate is cheaper exactly when manipulations cost something
        if manipulation > 0 and _goal_holds(state, problem.goal):
            current = kept
        else:
            apply_step(edges, prefix, current[i])
            i += 1
    return current


def _robot_after(start: str, plan: Sequence[Action]) -> str:
    """Where the robot stands after ``plan`` (a valid plan) from ``start``."""
    return next((step[2] for step in reversed(plan) if step[0] == "move"), start)


def improve_plan(problem: PlanningProblem, plan: Sequence[Action], reorder: bool = True) -> list[Action]:
    """A plan for ``problem`` at most as costly as ``plan`` (a valid plan), by routes, elimination and (unless not
    ``reorder``) reordering."""
    costs = edge_costs(problem)
    routes = Routes(costs)  # one set of shortest-route trees for every round and step
    current = [step if type(step) is tuple else tuple(step) for step in plan]  # the compiled steps take tuples
    cost = metric_cost(problem, current, costs)
    for _ in range(MAX_ROUNDS):
        better = eliminate_actions(problem, shorten_routes(problem, current, costs, routes), costs)
        if reorder:
            reordered = reorder_manipulations(problem, better, costs, routes)
            if metric_cost(problem, reordered, costs) < metric_cost(problem, better, costs):
                better = reordered
        new = metric_cost(problem, better, costs)
        if new >= cost:
            break
        current, cost = better, new
    return current
