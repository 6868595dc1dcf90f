"""Window refinement: turn an abstract plan into ground actions a few abstract subgoals at a time.

The abstract plan is cut after every ``window``-th action that changes a fact without hierarchy nodes in it
(picking, placing, opening: a *subgoal*). Each chunk is planned on the ground level from the state the chunks
before it reached, over the nodes its abstract actions use (and where its objects are now), with the objects
it touches, to the goal that those facts are as the abstract plan has them after the chunk (the last chunk
adds the problem's goal); facts whose arguments are not collapsed at the abstract level (the robot in a room,
an item held) mean the same on the ground, so they are the goal. A chunk that fails is widened to the
neighbours of its nodes, then to every node; when that fails too, the caller plans the rest as one problem. Chunks keep each search small: a few rooms and one or two items.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

from elvira_pddl.pddl.ground import Fact, GroundAction
from elvira_pddl.pddl.scenegraph import SceneGraph
from elvira_pddl.pddl.syntax import Problem
from elvira_pddl.planner.base import PlanStatus

Step = tuple[str, ...]
#: (problem, level-0 nodes, objects, widening step) -> (status, plan, message, ground actions by name)
Solver = Callable[[Problem, set[str], set[str], int], tuple[PlanStatus, list[Step], str, dict[str, GroundAction]]]


@dataclass
class Chunk:
    """Abstract actions of one chunk and the abstract state after them."""

    steps: list[GroundAction]
    after: frozenset[Fact]


def apply(state: set[Fact] | frozenset[Fact], act: GroundAction) -> set[Fact]:
    """The state after ``act`` (add after delete)."""
    return (set(state) - set(act.delete)) | set(act.add)


def chunks(plan: list[GroundAction], start: frozenset[Fact], graph: SceneGraph, window: int) -> list[Chunk]:
    """The abstract plan cut after every ``window``-th subgoal action."""
    out: list[Chunk] = []
    state = set(start)
    current: list[GroundAction] = []
    events = 0
    for act in plan:
        state = apply(state, act)
        current.append(act)
        if any(not _positional(f, graph) for f in act.add + act.delete):
            events += 1
            if events == window:
                out.append(Chunk(current, frozenset(state)))
                current, events = [], 0
    if current or not out:
        out.append(Chunk(current, frozenset(state)))
    return out


def _positional(fact: Fact, graph: SceneGraph) -> bool:
    return any(a in graph.level_of for a in fact[1])


def exact_predicates(predicates: dict[str, tuple[str, ...]], graph: SceneGraph, level: int) -> set[str]:
    """Predicates whose facts mean the same at ``level`` as on the ground: no argument of a collapsed type."""
    below = set(graph.mapping.levels[:level])
    return {p for p, types in predicates.items() if not below.intersection(types)}


def refine_windows(problem: Problem, fluents: frozenset[str], graph: SceneGraph, level: int,
                   plan: list[GroundAction], abstract_init: frozenset[Fact], window: int, always: set[str],
                   solve: Solver, exact: set[str]) -> tuple[PlanStatus, list[Step], str, set[Fact]]:
    """The ground plan for ``plan`` (actions of ``level``) chunk by chunk, and the fluent state it reaches.

    A chunk that fails ends the refinement with its status.
    """
    static = frozenset(f for f in problem.init if f[0] not in fluents)
    state = {f for f in problem.init if f[0] in fluents}
    result: list[Step] = []
    parts = chunks(plan, abstract_init, graph, window)
    anchors = {p for p, _, _ in graph.mapping.anchors}
    for i, chunk in enumerate(parts):
        used = {a for act in chunk.steps for a in act.args if graph.level_of.get(a) == level}
        objects = {a for act in chunk.steps for a in act.args if a not in graph.level_of} | always
        # the chunk's goal: the facts that mean the same at both levels, as the abstract plan has them after it
        goal_pos = [f for f in chunk.after if f[0] in exact and _within(f, objects, graph)]
        goal_neg = [f for f in state if f[0] in exact and _within(f, objects, graph) and f not in chunk.after]
        if i == len(parts) - 1:  # the problem's goal, where the chunks before have not reached it
            extra_pos = [f for f in problem.goal_pos
                         if f not in goal_pos and (f not in state or _within(f, objects, graph))]
            extra_neg = [f for f in problem.goal_neg
                         if f not in goal_neg and (f in state or _within(f, objects, graph))]
            goal_pos += extra_pos
            goal_neg += extra_neg
            objects |= {a for _, args in extra_pos + extra_neg for a in args if a not in graph.level_of}
        here = {args[n] for pred, args in state if pred in anchors
                for p, o, n in graph.mapping.anchors if p == pred and args[o] in objects}
        used |= {graph.ancestor(n, level) for n in here if graph.level_of[n] <= level}
        sub = replace(problem, init=static | frozenset(state), goal_pos=tuple(goal_pos), goal_neg=tuple(goal_neg))
        status, message = PlanStatus.UNSOLVABLE, ""
        steps: list[Step] = []
        for widened, nodes in enumerate((used, _with_neighbours(graph, used), set(graph.nodes[level]))):
            ground_nodes = {d for n in nodes for d in graph.descendants(n) if graph.level_of[d] == 0}
            status, steps, message, actions = solve(sub, ground_nodes, objects, widened)
            if status is not PlanStatus.UNSOLVABLE:
                break
        if status is not PlanStatus.SOLVED:
            return status, result, message, state
        for step in steps:
            state = apply(state, actions[" ".join(step)])
        result.extend(steps)
    return PlanStatus.SOLVED, result, "", state


def _within(fact: Fact, objects: set[str], graph: SceneGraph) -> bool:
    return all(a in objects or a in graph.level_of for a in fact[1])


def _with_neighbours(graph: SceneGraph, nodes: set[str]) -> set[str]:
    wider = set(nodes)
    for n in nodes:
        wider.update(graph.neighbours.get(n, ()))
    return wider
