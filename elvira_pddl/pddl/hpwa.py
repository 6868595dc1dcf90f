"""HPWA on a PDDL scene graph: plan over rooms, refine over places, then locations, grounding only what is used.

Level k of the hierarchy is the problem with every node below k collapsed onto its ancestor at k (a location
stands for its room: moves inside a room become no-ops and are dropped), so each abstract problem is the domain's
own actions on fewer objects. The top level holds every top node; the level below holds the children of the
nodes the plan above used (and of the nodes where the goal's objects are), and objects of the mapping's
``prune`` types only when the goal needs them (its objects and those sharing an initial fact with them). The
ground-level plan is the answer: its actions touch only objects of its scope, and every fact about those is the
same as in the full problem, so it is a plan of the full problem.

A refinement that fails is widened: the neighbours of the used nodes above are added, then every node of the
level, then every object; when even that fails at an abstract level (an abstraction can lose plans, e.g. through
negative preconditions), the whole problem is planned flat. So HPWA finds a plan whenever flat planning does.
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from dataclasses import dataclass

from elvira_pddl.pddl.engine import DEFAULT_SEARCH, solve_task
from elvira_pddl.pddl.ground import ground
from elvira_pddl.pddl.project import prune_unreachable
from elvira_pddl.pddl.result import CallRecord, PddlPlan, Step
from elvira_pddl.pddl.sas import encode
from elvira_pddl.pddl.scenegraph import SceneGraph
from elvira_pddl.pddl.syntax import Domain, Problem
from elvira_pddl.planner.base import PlanStatus

#: widening steps of a refinement: the used nodes above, with their neighbours, every node, every object
WIDENINGS = ("used", "neighbours", "level", "all")


@dataclass
class Scope:
    """The objects a (level's) problem keeps, and how the nodes below the level collapse."""

    keep: set[str]
    image: dict[str, str]
    nodes: set[str]


class _Run:
    """One planning run: deadline, CPU accounting and the records of every call."""

    def __init__(self, timeout: float | None, search: str) -> None:
        self.start = time.perf_counter()
        self.cpu0 = time.process_time()
        self.deadline = None if timeout is None else self.start + timeout
        self.search = search
        self.calls: list[CallRecord] = []
        self.search_cpu = 0.0

    def remaining(self) -> float | None:
        return None if self.deadline is None else self.deadline - time.perf_counter()

    def solve(self, domain: Domain, problem: Problem, level: int, widened: int,
              scope: Scope | None, project: Iterable[str]) -> tuple[PlanStatus, list[Step], str]:
        """Ground the (scoped) problem, drop actions a projection on ``project`` rules out, search it."""
        t0 = time.perf_counter()
        g = ground(domain, problem, None if scope is None else scope.keep, None if scope is None else scope.image)
        g = prune_unreachable(g, project)
        record = CallRecord(level, widened, g.objects, len(g.actions), "unsolvable", 0, 0.0, 0.0)
        self.calls.append(record)
        if not g.goal_possible:
            record.ground_s = time.perf_counter() - t0
            return PlanStatus.UNSOLVABLE, [], "goal unreachable"
        task = encode(g).task
        record.actions = len(task.operators)
        record.ground_s = time.perf_counter() - t0
        left = self.remaining()
        if left is not None and left <= 0:
            record.status = PlanStatus.TIMEOUT.value
            return PlanStatus.TIMEOUT, [], "time limit reached while grounding"
        result = solve_task(task, left, self.search)
        record.search_s = result.planning_time_s
        record.status = result.status.value
        record.plan_length = len(result.plan)
        record.expanded = result.stats.get("expanded")  # type: ignore[assignment]
        self.search_cpu += float(result.stats.get("process_cpu_s", 0.0) or 0.0)
        return result.status, [tuple(step) for step in result.plan], result.message

    def finish(self, status: PlanStatus, plan: list[Step], method: str, message: str = "") -> PddlPlan:
        searches = sum(c.search_s for c in self.calls)
        return PddlPlan(status, plan if status is PlanStatus.SOLVED else [], method,
                        time.perf_counter() - self.start, time.process_time() - self.cpu0 + self.search_cpu,
                        self.calls, message, {"search_wall_s": round(searches, 6), "calls": len(self.calls)})


def plan_flat(domain: Domain, problem: Problem, timeout: float | None = None,
              search: str = DEFAULT_SEARCH) -> PddlPlan:
    """Ground the whole problem and search it."""
    run = _Run(timeout, search)
    status, plan, message = run.solve(domain, problem, 0, 0, None, problem.objects)
    return run.finish(status, plan, "flat", message)


def relevant_objects(domain: Domain, problem: Problem, graph: SceneGraph) -> set[str]:
    """Objects of the ``prune`` types that the goal names, and those sharing an initial fact with one of them."""
    prune = graph.mapping.prune
    below = domain.subtypes()
    pruned = {o for o, t in problem.objects.items() if any(t in below[p] for p in prune)}
    goal = {a for _, args in problem.goal_pos + problem.goal_neg for a in args if a in pruned}
    result = set(goal)
    for _, args in problem.init:
        if any(a in goal for a in args):
            result.update(a for a in args if a in pruned)
    return result


def _scope(graph: SceneGraph, level: int, nodes: Iterable[str], objects: set[str]) -> Scope:
    nodes = set(nodes)
    keep = set(objects)
    for n in nodes:
        keep.update(graph.descendants(n))
        up = n
        while up in graph.parent:
            up = graph.parent[up]
            keep.add(up)
    image = {n: graph.ancestor(n, level) for n in keep if graph.level_of.get(n, level) < level}
    return Scope(keep, image, nodes)


def _used(graph: SceneGraph, plan: list[Step], level: int, anchors: Iterable[str]) -> set[str]:
    used = {a for step in plan for a in step[1:] if graph.level_of.get(a) == level}
    used.update(graph.ancestor(n, level) for n in anchors if graph.level_of[n] <= level)
    return used


def plan_hpwa(domain: Domain, problem: Problem, graph: SceneGraph, timeout: float | None = None,
              search: str = DEFAULT_SEARCH) -> PddlPlan:
    """Plan with HPWA over ``graph`` (see the module docstring); the plan is in the problem's action names."""
    run = _Run(timeout, search)
    hierarchy_objects = set(graph.level_of)
    below = domain.subtypes()
    prune = graph.mapping.prune
    pruned = {o for o, t in problem.objects.items() if any(t in below[p] for p in prune)}
    others = {o for o in problem.objects if o not in hierarchy_objects and o not in pruned}
    relevant = relevant_objects(domain, problem, graph) | others
    anchors = [graph.anchor[o] for o in relevant if o in graph.anchor]
    everything = relevant | pruned
    used: set[str] = set(graph.nodes[graph.top])
    plan: list[Step] = []
    for level in range(graph.top, -1, -1):
        steps = _widenings(graph, level, used, anchors, relevant, everything)
        for widened, (nodes, objects) in enumerate(steps):
            status, plan, message = run.solve(domain, problem, level, widened, _scope(graph, level, nodes, objects),
                                              objects & pruned)
            if status is PlanStatus.SOLVED or status in (PlanStatus.TIMEOUT, PlanStatus.ERROR):
                break
        if status in (PlanStatus.TIMEOUT, PlanStatus.ERROR):
            return run.finish(status, [], "hpwa", message)
        if status is not PlanStatus.SOLVED:
            if level == 0:  # the last widening at the ground level is the whole problem
                return run.finish(status, [], "hpwa", message)
            status, plan, message = run.solve(domain, problem, 0, len(WIDENINGS), None, pruned)
            return run.finish(status, plan, "hpwa", message)
        used = _used(graph, plan, level, anchors)
    return run.finish(PlanStatus.SOLVED, plan, "hpwa")


def _widenings(graph: SceneGraph, level: int, used_above: set[str], anchors: list[str], relevant: set[str],
               everything: set[str]) -> list[tuple[set[str], set[str]]]:
    """(nodes of ``level``, objects) of each widening step, without repeats."""
    everyone = set(graph.nodes[level])
    if level == graph.top:
        candidates = [(everyone, relevant), (everyone, everything)]
    else:
        own = {graph.ancestor(n, level) for n in anchors if graph.level_of[n] <= level}
        wider = set(used_above)
        for n in used_above:
            wider.update(graph.neighbours.get(n, ()))
            parent = graph.parent.get(n)
            if parent is not None:
                wider.update(graph.children[parent])
        candidates = [
            ({c for n in used_above for c in graph.children.get(n, ())} | own, relevant),
            ({c for n in wider for c in graph.children.get(n, ())} | own, relevant),
            (everyone, relevant),
            (everyone, everything),
        ]
    steps: list[tuple[set[str], set[str]]] = []
    for nodes, objects in candidates:
        if not steps or (nodes, objects) != steps[-1]:
            steps.append((nodes, objects))
    return steps
