"""HPWA on a PDDL scene graph: plan over rooms, refine over places, then locations, grounding only what is used.

Level k of the hierarchy is the problem with every node below k collapsed onto its ancestor at k (a location
stands for its room: moves inside a room become no-ops and are dropped), so each abstract problem is the domain's
own actions on fewer objects. The top level holds every top node; the level below holds the children of the
nodes the plan above used (and of the nodes where the goal's objects are), and objects of the mapping's
``prune`` types only when the goal needs them (its objects and those sharing an initial fact with them). The
ground-level plan is the answer: its actions touch only objects of its scope, and every fact about those is the
same as in the full problem, so it is a plan of the full problem.

The ground level is refined in windows (``window.py``): a few subgoals of the plan above at a time, each over
the few nodes and objects they touch. A refinement that fails is widened: the neighbours of the used nodes above
are added, then every node of the level, then every object (at the ground level: the whole problem, planned as
one); when even that fails at an abstract level (an abstraction can lose plans, e.g. through negative
preconditions), the whole problem is planned flat. So HPWA finds a plan whenever flat planning does.
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from dataclasses import dataclass, replace

from elvira_pddl.pddl.agenda import next_batch, positions
from elvira_pddl.pddl.engine import DEFAULT_SEARCH, solve_task
from elvira_pddl.pddl.ground import Fact, GroundAction, GroundingCache, ground
from elvira_pddl.pddl.project import prune_unreachable
from elvira_pddl.pddl.result import CallRecord, PddlPlan, Step
from elvira_pddl.pddl.sas import encode
from elvira_pddl.pddl.scenegraph import SceneGraph
from elvira_pddl.pddl.syntax import Domain, Problem
from elvira_pddl.pddl.window import apply, exact_predicates, refine_windows
from elvira_pddl.planner.base import PlanStatus

#: widening steps of a refinement: the used nodes above, with their neighbours, every node, every object
WIDENINGS = ("used", "neighbours", "level", "all")
#: subgoals (picks, placements, openings...) of the abstract plan per ground-level window (None: one refinement
#: per agenda batch, over the rooms its abstract plan uses)
DEFAULT_WINDOW: int | None = None
#: goal facts per agenda step
DEFAULT_BATCH = 2


@dataclass
class Scope:
    """The objects a (level's) problem keeps, and how the nodes below the level collapse."""

    keep: set[str]
    image: dict[str, str]
    nodes: set[str]


class _Run:
    """One planning run: deadline, CPU accounting and the records of every call."""

    def __init__(self, domain: Domain, timeout: float | None, search: str, top_search: str | None = None) -> None:
        self.domain = domain
        self.top_search = top_search or search
        self.start = time.perf_counter()
        self.cpu0 = time.process_time()
        self.deadline = None if timeout is None else self.start + timeout
        self.search = search
        self.calls: list[CallRecord] = []
        self.search_cpu = 0.0
        self.cache = GroundingCache.of(domain)

    def remaining(self) -> float | None:
        return None if self.deadline is None else self.deadline - time.perf_counter()

    def solve(self, problem: Problem, level: int, widened: int, scope: Scope | None,
              project: Iterable[str], top: bool = False) -> tuple[PlanStatus, list[GroundAction], str, frozenset[Fact]]:
        """Ground the (scoped) problem, drop actions a projection on ``project`` rules out, search it.

        Returns the status, the plan as ground actions, a message and the grounded initial state.
        """
        t0 = time.perf_counter()
        g = ground(self.domain, problem, None if scope is None else scope.keep,
                   None if scope is None else scope.image, self.cache)
        g = prune_unreachable(g, project)
        record = CallRecord(level, widened, g.objects, len(g.actions), "unsolvable", 0, 0.0, 0.0)
        self.calls.append(record)
        init = frozenset(g.init)
        if not g.goal_possible:
            record.ground_s = time.perf_counter() - t0
            return PlanStatus.UNSOLVABLE, [], "goal unreachable", init
        task = encode(g).task
        record.actions = len(task.operators)
        record.ground_s = time.perf_counter() - t0
        left = self.remaining()
        if left is not None and left <= 0:
            record.status = PlanStatus.TIMEOUT.value
            return PlanStatus.TIMEOUT, [], "time limit reached while grounding", init
        result = solve_task(task, left, self.top_search if top else self.search)
        record.search_s = result.planning_time_s
        record.status = result.status.value
        record.plan_length = len(result.plan)
        record.expanded = result.stats.get("expanded")  # type: ignore[assignment]
        self.search_cpu += float(result.stats.get("process_cpu_s", 0.0) or 0.0)
        if result.status is not PlanStatus.SOLVED:
            return result.status, [], result.message, init
        by_name: dict[str, list[int]] = {}
        for k, step in enumerate(result.plan):
            by_name.setdefault(" ".join(step), []).append(k)
        plan: list[GroundAction | None] = [None] * len(result.plan)
        for act in g.actions:
            for k in by_name.get(act.name, ()):
                plan[k] = act
        if any(a is None for a in plan):
            return PlanStatus.ERROR, [], "the planner returned an action that is not in the task", init
        return PlanStatus.SOLVED, plan, "", init  # type: ignore[return-value]

    def finish(self, status: PlanStatus, plan: list[GroundAction] | list[Step], method: str,
               message: str = "") -> PddlPlan:
        searches = sum(c.search_s for c in self.calls)
        steps = [a if isinstance(a, tuple) and not isinstance(a, GroundAction) else (a.schema, *a.args)
                 for a in plan]
        return PddlPlan(status, steps if status is PlanStatus.SOLVED else [], method,  # type: ignore[arg-type]
                        time.perf_counter() - self.start, time.process_time() - self.cpu0 + self.search_cpu,
                        self.calls, message, {"search_wall_s": round(searches, 6), "calls": len(self.calls)})


def plan_flat(domain: Domain, problem: Problem, timeout: float | None = None,
              search: str = DEFAULT_SEARCH) -> PddlPlan:
    """Ground the whole problem and search it."""
    run = _Run(domain, timeout, search)
    status, plan, message, _ = run.solve(problem, 0, 0, None, problem.objects)
    return run.finish(status, plan, "flat", message)


def relevant_objects(domain: Domain, problem: Problem, graph: SceneGraph) -> set[str]:
    """Objects of the ``prune`` types that the goal names, and those sharing an initial fact with one of them."""
    pruned = _pruned(domain, problem, graph)
    goal = {a for _, args in problem.goal_pos + problem.goal_neg for a in args if a in pruned}
    result = set(goal)
    for _, args in problem.init:
        if any(a in goal for a in args):
            result.update(a for a in args if a in pruned)
    return result


def _pruned(domain: Domain, problem: Problem, graph: SceneGraph) -> set[str]:
    below = domain.subtypes()
    prune = graph.mapping.prune
    return {o for o, t in problem.objects.items() if any(t in below[p] for p in prune)}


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


def _used(graph: SceneGraph, plan: list[GroundAction], level: int, anchors: Iterable[str]) -> set[str]:
    used = {a for act in plan for a in act.args if graph.level_of.get(a) == level}
    used.update(graph.ancestor(n, level) for n in anchors if graph.level_of[n] <= level)
    return used


def plan_hpwa(domain: Domain, problem: Problem, graph: SceneGraph, timeout: float | None = None,
              search: str = DEFAULT_SEARCH, window: int | None = DEFAULT_WINDOW,
              levels: Iterable[int] | None = None, top_search: str | None = None,
              batch: int | None = DEFAULT_BATCH) -> PddlPlan:
    """Plan with HPWA over ``graph`` (see the module docstring); the plan is in the problem's action names.

    ``levels`` are the abstract levels planned, top first (default: the top level only); ``window`` is the
    number of subgoals per ground-level window (None: refine the ground level as a whole); ``batch`` the goal
    facts per agenda step (None: the whole goal at once).
    """
    run = _Run(domain, timeout, search, top_search)
    if batch is not None and levels is None:
        steps = _plan_agenda(run, domain, problem, graph, batch, window)
        if steps is not None:
            return run.finish(PlanStatus.SOLVED, steps, "hpwa")
        if run.remaining() is not None and run.remaining() <= 0:  # type: ignore[operator]
            return run.finish(PlanStatus.TIMEOUT, [], "hpwa", "time limit reached")
    return _plan_joint(run, domain, problem, graph, window, levels)


def _plan_agenda(run: _Run, domain: Domain, problem: Problem, graph: SceneGraph, batch: int,
                 window: int | None) -> list[Step] | None:
    """Plan the goal a batch at a time (``agenda.py``): top level, then ground windows, from the state reached.

    None when a batch fails (the caller then plans the goal jointly, which is complete).
    """
    fluents = domain.fluent_predicates()
    static = frozenset(f for f in problem.init if f[0] not in fluents)
    state = {f for f in problem.init if f[0] in fluents}
    pruned = _pruned(domain, problem, graph)
    others = {o for o in problem.objects if o not in graph.level_of and o not in pruned}
    movable = {args[o] for pred, o, _ in graph.mapping.anchors if pred in fluents
               for p, args in problem.init if p == pred}
    agent = next(iter(sorted(o for o in others if o in graph.anchor)), None)
    goal = list(problem.goal_pos)
    remaining = [f for f in goal if f not in state]
    steps: list[Step] = []
    top = graph.top
    while remaining:
        chosen = next_batch(graph, remaining, state, agent, batch, movable)
        current = replace(problem, init=static | frozenset(state))
        objects = _closure({a for f in chosen for a in f[1] if a in pruned}, state, pruned, movable) | others
        sub = replace(current, goal_pos=tuple(f for f in goal if all(a in objects or a in graph.level_of
                                                                       for a in f[1])), goal_neg=())
        nodes = set(graph.nodes[top])
        status, plan, _, init = run.solve(sub, top, 0, _scope(graph, top, nodes, objects), objects & pruned,
                                          top=True)
        if status is not PlanStatus.SOLVED:
            return None
        if window is None:
            used = _used(graph, plan, top, [w for o, w in positions(graph, state).items() if o in objects])
            wider = used | {m for n in used for m in graph.neighbours.get(n, ())}
            for widened, tops in enumerate((used, wider, set(graph.nodes[top]))):
                ground_nodes = {d for n in tops for d in graph.descendants(n) if graph.level_of[d] == 0}
                status, sub_plan, _, _ = run.solve(sub, 0, widened, _scope(graph, 0, ground_nodes, objects),
                                                   objects & pruned)
                if status is not PlanStatus.UNSOLVABLE:
                    break
            if status is not PlanStatus.SOLVED:
                return None
            new = [(a.schema, *a.args) for a in sub_plan]
            for act in sub_plan:
                state = apply(state, act)
        else:
            status, new, _, state = refine_windows(
                sub, fluents, graph, top, plan, init, window, others,
                lambda p, n, o, w: _window_call(run, graph, p, n, o, w, pruned),
                exact_predicates(domain.predicates, graph, top))
            if status is not PlanStatus.SOLVED:
                return None
        steps.extend(new)
        remaining = [f for f in goal if f not in state]
        if any(f in state for f in problem.goal_neg):
            return None
    if any(f in state for f in problem.goal_neg):
        return None
    return steps


def _closure(objects: set[str], state: set[Fact], pruned: set[str], movable: set[str]) -> set[str]:
    """``objects`` and the pruned objects sharing a fact of ``state`` with one of its movable objects."""
    result = set(objects)
    moving = objects & movable
    for _, args in state:
        if any(a in moving for a in args):
            result.update(a for a in args if a in pruned)
    return result


def _plan_joint(run: _Run, domain: Domain, problem: Problem, graph: SceneGraph, window: int | None,
                levels: Iterable[int] | None) -> PddlPlan:
    """The whole goal at once: every abstract level in turn, then the ground level (windows), widening."""
    pruned = _pruned(domain, problem, graph)
    others = {o for o in problem.objects if o not in graph.level_of and o not in pruned}
    relevant = relevant_objects(domain, problem, graph) | others
    anchors = [graph.anchor[o] for o in relevant if o in graph.anchor]
    everything = relevant | pruned
    abstract = sorted(set([graph.top] if levels is None else levels) - {0}, reverse=True)
    used: set[str] = set(graph.nodes[graph.top])
    plan: list[GroundAction] = []
    init: frozenset[Fact] = frozenset()
    above = graph.top
    for level in abstract + [0]:
        if level == 0 and window is not None and abstract:
            status, steps, message, _ = refine_windows(
                problem, domain.fluent_predicates(), graph, above, plan, init, window, others,
                lambda sub, nodes, objects, widened: _window_call(run, graph, sub, nodes, objects, widened, pruned),
                exact_predicates(domain.predicates, graph, above))
            if status is PlanStatus.SOLVED:
                return run.finish(status, steps, "hpwa")
            if status in (PlanStatus.TIMEOUT, PlanStatus.ERROR):
                return run.finish(status, [], "hpwa", message)
        steps_k = _widenings(graph, level, above, used, anchors, relevant, everything)
        for widened, (nodes, objects) in enumerate(steps_k):
            status, plan, message, init = run.solve(problem, level, widened, _scope(graph, level, nodes, objects),
                                                    objects & pruned, top=level == abstract[0])
            if status is PlanStatus.SOLVED or status in (PlanStatus.TIMEOUT, PlanStatus.ERROR):
                break
        if status in (PlanStatus.TIMEOUT, PlanStatus.ERROR):
            return run.finish(status, [], "hpwa", message)
        if status is not PlanStatus.SOLVED:
            if level == 0:  # the last widening at the ground level is the whole problem
                return run.finish(status, [], "hpwa", message)
            status, plan, message, _ = run.solve(problem, 0, len(WIDENINGS), None, pruned)
            return run.finish(status, plan, "hpwa", message)
        used = _used(graph, plan, level, anchors)
        above = level
    return run.finish(PlanStatus.SOLVED, plan, "hpwa")


def _window_call(run: _Run, graph: SceneGraph, sub: Problem, nodes: set[str], objects: set[str], widened: int,
                 pruned: set[str]) -> tuple[PlanStatus, list[Step], str, dict[str, GroundAction]]:
    status, plan, message, _ = run.solve(sub, 0, widened, _scope(graph, 0, nodes, objects), objects & pruned)
    return status, [(a.schema, *a.args) for a in plan], message, {a.name: a for a in plan}


def _widenings(graph: SceneGraph, level: int, above: int, used_above: set[str], anchors: list[str],
               relevant: set[str], everything: set[str]) -> list[tuple[set[str], set[str]]]:
    """(nodes of ``level``, objects) of each widening step, without repeats (``used_above`` are of ``above``)."""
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

        def below(nodes: set[str]) -> set[str]:
            return {d for n in nodes for d in graph.descendants(n) if graph.level_of[d] == level}

        candidates = [
            (below(used_above) | own, relevant),
            (below(wider) | own, relevant),
            (everyone, relevant),
            (everyone, everything),
        ]
    steps: list[tuple[set[str], set[str]]] = []
    for nodes, objects in candidates:
        if not steps or (nodes, objects) != steps[-1]:
            steps.append((nodes, objects))
    return steps
