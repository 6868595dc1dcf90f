"""HPWA: solve the task at the top of the AH-graph, then refine it level by level down to the places.

At each level the problem holds only the children of the nodes that the plan one level up used. Two
refinements: ``whole`` plans the whole task once per level over those children; ``window`` refines the plan
above chunk by chunk (``chunks.py``), so every subproblem spans a few clusters however long the plan is. An
unsolvable subproblem is widened: first by the neighbour clusters, then to the whole level, so HPWA never
fails on a solvable task. Identical subproblems are solved once (``SubproblemCache``).

With ``whole``, every level plans the same goal over a finer graph of the same part of the world. When an
engine is a portfolio whose first stages did not solve a level (weighted A* ran out of its budget on a
multi-box task, and greedy search answered), the levels below start at the stage that answered
(``PortfolioEngine.from_stage``) instead of paying for the failing stages again on a larger problem: measured
on five campuses' histories, three hierarchies each, a lower level needed an earlier stage once in 289 pairs
of consecutive levels (bench/RESULTS.md). ``window``'s chunks plan other, smaller goals and keep the whole portfolio.

With ``whole``, an abstract level's plan serves only to choose the nodes the level below plans over: the level
below plans the whole task again and keeps nothing of the abstract plan's order, only the nodes its tour passes.
Above level 1 those nodes are clusters of small abstract problems, so the plans there are improved keeping the
order of their manipulations (shortest routes and action elimination, no reordering: the engine's
``without_reordering`` variant, when it has one). Level 1's plan chooses the places of the ground problem, where
the search is dearest and a longer tour can cost it several times over, so it is reordered, as is the level-0
plan (bench/RESULTS.md, "Abstract plans not reordered": reordering every abstract level made deep hierarchies'
multi-box histories up to a third slower; not reordering level 1 either made one office history's 5-box task
1.6x slower). ``window`` refines the abstract plan in its order, so its levels are all reordered.
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from dataclasses import dataclass, field

from elvira_pddl.atoms import Action, Atom
from elvira_pddl.capacity import paused_gc
from elvira_pddl.domains.compile import (
    LevelState,
    compile_state,
    goal_at_level,
    relevant_boxes,
    step_locations,
)
from elvira_pddl.hierarchy.ahgraph import Hierarchy
from elvira_pddl.hpwa.cache import SubproblemCache, engine_key
from elvira_pddl.hpwa.chunks import chunk_goal, split_plan
from elvira_pddl.planner.base import Engine, PlanResult, PlanStatus, engine_for_task
from elvira_pddl.plans.check import finish
from elvira_pddl.plans.records import LevelRecord, PlanMethod, Refinement, SubproblemRecord, TaskPlan
from elvira_pddl.world import World

#: With ``whole`` refinement the plans of the levels above this one are improved without reordering (see the
#: module docstring): level 1's plan chooses the places of the ground problem and is reordered.
KEEP_ORDER_ABOVE = 1


class _Failed(Exception):
    """A subproblem over ``nodes`` nodes that the planner did not solve."""

    def __init__(self, result: PlanResult, nodes: int) -> None:
        super().__init__(result.message)
        self.result = result
        self.nodes = nodes


@dataclass
class _Context:
    world: World
    hierarchy: Hierarchy
    engine: Engine
    boxes: set[str]
    use_costs: bool
    deadline: float | None
    cache: SubproblemCache | None
    prune_sites: bool = True
    #: start the next levels' calls at the portfolio stage that answered this one (``whole`` refinement)
    carry_stage: bool = False
    #: plan the levels above level 1 with the engine's ``without_reordering`` variant, where it has one (``whole``
    #: refinement: the order of an abstract plan is not kept below; see the module docstring)
    keep_abstract_order: bool = False
    records: dict[int, LevelRecord] = field(default_factory=dict)
    planner_time: float = 0.0
    cached_time: float = 0.0
    process_cpu: float | None = 0.0  # None once a call could not measure its planner process
    cached_cpu: float = 0.0
    #: every place a level-0 subproblem spanned: the scope of the final improvement (``_improve_whole``)
    ground_nodes: set[str] = field(default_factory=set)
    #: the world's state (of the task's boxes) and the task's goal at each level met so far
    states: dict[int, LevelState] = field(default_factory=dict)
    goals: dict[int, tuple[Atom, ...]] = field(default_factory=dict)

    def state_at(self, level: int) -> LevelState:
        """The world's state at ``level`` with the task's boxes (a fresh copy: callers may change it)."""
        state = self.states.get(level)
        if state is None:
            state = self.states[level] = LevelState.from_world(self.world, self.hierarchy, level, self.boxes)
        return LevelState(state.level, state.robot, dict(state.floor), dict(state.on), state.holding)

    def goal_at(self, goal: tuple[Atom, ...], level: int) -> tuple[Atom, ...]:
        """The task's ``goal`` at ``level`` (the task has one goal: it is kept per level)."""
        hit = self.goals.get(level)
        if hit is None:
            hit = self.goals[level] = goal_at_level(self.hierarchy, goal, level)
        return hit

    def remaining(self, nodes: int) -> float | None:
        """Seconds left for the next planner call; ``_Failed`` (a timeout) once the task's deadline has passed."""
        if self.deadline is None:
            return None
        left = self.deadline - time.perf_counter()
        if left <= 0:
            raise _Failed(PlanResult(PlanStatus.TIMEOUT, message="time limit reached"), nodes)
        return left

    def record(self, level: int) -> LevelRecord:
        if level not in self.records:
            self.records[level] = LevelRecord(level, 0, 0, 0.0, 0, 0, "solved", calls=0)
        return self.records[level]


def _satisfied(state: LevelState, goal: Iterable[Atom]) -> bool:
    for atom in goal:
        kind = atom[0]
        if kind == "robot-at" and state.robot != atom[1]:
            return False
        if kind == "box-at" and state.box_node(atom[1]) != atom[2]:
            return False
        if kind == "on" and state.on.get(atom[1]) != atom[2]:
            return False
        if kind == "on-floor" and atom[1] not in state.floor:
            return False
        if kind == "holding" and state.holding != atom[1]:
            return False
        if kind == "hand-empty" and state.holding is not None:
            return False
        if kind == "clear" and (atom[1] in state.on.values() or state.holding == atom[1]):
            return False
    return True


def _solve(ctx: _Context, state: LevelState, goal: tuple[Atom, ...], nodes: set[str], widened: int) -> list[Action]:
    """One subproblem at ``state.level``: plan, using the cache; raise ``_Failed`` unless solved."""
    record = ctx.record(state.level)
    if _satisfied(state, goal):
        return []
    in_scope = {b for b in ctx.boxes if b == state.holding or state.box_node(b) in nodes}
    if state.level == 0:
        ctx.ground_nodes |= nodes
    compiled = compile_state(ctx.world, ctx.hierarchy.levels[state.level].graph, state, goal, nodes, in_scope,
                             ctx.use_costs,
                             prune_sites=ctx.prune_sites)
    keep_order = ctx.keep_abstract_order and state.level > KEEP_ORDER_ABOVE
    engine = _abstract_engine(ctx.engine) if keep_order else ctx.engine
    result = ctx.cache.get(engine_key(engine), compiled.problem) if ctx.cache is not None else None
    cached = result is not None
    if result is None:
        result = engine.solve(compiled.problem, ctx.remaining(len(nodes)))
        if ctx.cache is not None:
            ctx.cache.put(engine_key(engine), compiled.problem, result)
    ctx.planner_time += result.planning_time_s
    if cached:
        ctx.cached_time += result.planning_time_s
        ctx.cached_cpu += result.cpu_s
    elif ctx.process_cpu is not None:
        process = result.stats.get("process_cpu_s")
        ctx.process_cpu = None if process is None else ctx.process_cpu + process
    record.calls += 1
    record.cached += int(cached)
    record.widened += int(widened > 0)
    record.nodes = max(record.nodes, len(nodes))
    record.boxes = max(record.boxes, len(in_scope))
    record.planning_time_s += 0.0 if cached else result.planning_time_s
    record.expanded += 0 if cached else int(result.stats.get("expanded", 0))
    record.subproblems.append(SubproblemRecord.of(compiled.problem, result, cached, widened))
    if not result.solved:
        raise _Failed(result, len(nodes))
    if ctx.carry_stage:
        ctx.engine = _from_answering_stage(ctx.engine, result)
    return compiled.plan_ids(result.plan)


def _abstract_engine(engine: Engine) -> Engine:
    """``engine`` as it plans a level above ``KEEP_ORDER_ABOVE`` in the ``whole`` refinement: its
    ``without_reordering`` variant when it has one (a portfolio's improvement keeps the plan's order), else
    ``engine``."""
    without = getattr(engine, "without_reordering", None)
    return engine if without is None else without()


def _from_answering_stage(engine: Engine, result: PlanResult) -> Engine:
    """``engine`` starting at the stage that gave ``result`` when it is a portfolio (``from_stage``); else
    ``engine``."""
    from_stage = getattr(engine, "from_stage", None)
    stage = result.stats.get("stage")
    return engine if from_stage is None or stage is None else from_stage(int(stage))


def _children(hierarchy: Hierarchy, level: int, clusters: Iterable[str]) -> set[str]:
    upper = hierarchy.levels[level + 1]
    return {c for cl in clusters for c in upper.children[cl]}


def _solve_widening(ctx: _Context, state: LevelState, goal: tuple[Atom, ...], clusters: set[str]) -> list[Action]:
    """Solve over the children of ``clusters``; on failure add neighbour clusters, then take the whole level."""
    level = state.level
    upper_graph = ctx.hierarchy.levels[level + 1].graph
    last: _Failed | None = None
    for widened in range(3):
        if widened == 0:
            nodes = _children(ctx.hierarchy, level, clusters)
        elif widened == 1:  # the neighbour clusters too
            around = {n for c in clusters for n in upper_graph.neighbors(c)}
            nodes = _children(ctx.hierarchy, level, clusters | around)
        else:  # the whole level
            nodes = set(ctx.hierarchy.levels[level].graph.nodes)
        if widened and last is not None and len(nodes) <= last.nodes:
            continue
        try:
            return _solve(ctx, state, goal, nodes, widened)
        except _Failed as exc:
            if exc.result.status is PlanStatus.TIMEOUT:
                raise
            last = exc
    assert last is not None
    raise last


def _used_clusters(state_above: LevelState, plan: list[Action], goal_above: tuple[Atom, ...],
                   boxes: set[str]) -> set[str]:
    """The nodes a plan one level up uses: the robot's, those it visits, the boxes' and the goal's."""
    used = {state_above.robot}
    for step in plan:
        used.update(step_locations(step))
    for b in boxes:
        node = state_above.box_node(b)
        if node is not None:
            used.add(node)
    for atom in goal_above:
        if atom[0] in ("robot-at", "box-at"):
            used.add(atom[-1])
    return used


def _refine_level(
    ctx: _Context,
    level: int,
    plan_above: list[Action],
    goal: tuple[Atom, ...],
    refinement: Refinement,
    window: int,
) -> list[Action]:
    """The plan at ``level`` that refines ``plan_above`` (a plan at ``level + 1``)."""
    h, world = ctx.hierarchy, ctx.world
    # only the boxes the task may use: the others are in no subproblem and move in no plan
    state_above = ctx.state_at(level + 1)
    state = ctx.state_at(level)
    goal_k = ctx.goal_at(goal, level)
    goal_above = ctx.goal_at(goal, level + 1)
    task_boxes = {x for a in goal for x in a[1:] if x in world.boxes}
    if refinement is Refinement.WHOLE or not plan_above:
        clusters = _used_clusters(state_above, plan_above, goal_above, ctx.boxes & task_boxes or ctx.boxes)
        return _solve_widening(ctx, state, goal_k, clusters)
    plan: list[Action] = []
    for chunk in split_plan(plan_above, state_above.robot, window):
        sub_goal = chunk_goal(world, h, level, chunk, state_above, state, goal_k)
        steps = _solve_widening(ctx, state, sub_goal, set(chunk.clusters))
        plan.extend(steps)
        state = state.apply(steps)
        state_above = state_above.apply(chunk.steps)
        if state.lift(h) != state_above:  # the refinement left the abstract plan: finish the task directly
            ctx.record(level).widened += 1
            break
    if not _satisfied(state, goal_k):
        clusters = {h.levels[level].parent[state.robot]} | {
            h.levels[level].parent[a[-1]] for a in goal_k if a[0] in ("robot-at", "box-at")
        } | {h.levels[level].parent[n] for b in task_boxes if (n := state.box_node(b)) is not None}
        steps = _solve_widening(ctx, state, goal_k, clusters)
        plan.extend(steps)
    return plan


def _improve_whole(ctx: _Context, goal: tuple[Atom, ...], plan: list[Action]) -> tuple[list[Action], float]:
    """The level-0 plan improved as a whole by the engine (``improve``, when it has one) over every place its
    subproblems spanned, and the cost saved (problem units). Each subproblem's plan was improved on its own; the
    plan stitched from them was not: only the whole plan can serve boxes of different chunks in a better order
    or build a stack where the boxes of several chunks meet."""
    improve = getattr(ctx.engine, "improve", None)
    if improve is None or sum(1 for step in plan if step[0] != "move") < 3:
        return plan, 0.0
    state = LevelState.ground(ctx.world)
    boxes = {b for b in ctx.boxes if state.box_node(b) in ctx.ground_nodes}
    compiled = compile_state(ctx.world, ctx.hierarchy.levels[0].graph, state, goal, ctx.ground_nodes, boxes,
                             ctx.use_costs)
    names = compiled.plan_names(plan)
    better, saved = improve(compiled.problem, names)
    return (compiled.plan_ids(better), saved) if saved > 0 else (plan, 0.0)


def plan_hpwa(
    world: World,
    goal: tuple[Atom, ...],
    hierarchy: Hierarchy,
    engine: Engine,
    timeout: float | None = None,
    prune: bool = True,
    use_costs: bool = True,
    validate: bool = True,
    refinement: Refinement = Refinement.WINDOW,
    window: int = 2,
    cache: SubproblemCache | None = None,
    prune_sites: bool = True,
    carry_stage: bool = True,
    keep_abstract_order: bool | None = None,
) -> TaskPlan:
    """Plan ``goal`` (world ids) with HPWA over ``hierarchy``; the result's plan is in world ids. ``carry_stage``
    (``whole`` refinement only): the levels below one that a later stage of a portfolio engine answered start
    at that stage; ``keep_abstract_order`` (default: on for ``whole``): the plans of the levels above level 1
    are improved without reordering (see the module docstring)."""
    start, cpu_start = time.perf_counter(), time.thread_time()
    if cache is not None:
        cache.check_version(world.version)
    boxes = relevant_boxes(world, goal) if prune else set(world.boxes)
    ctx = _Context(world, hierarchy, engine_for_task(engine, goal), boxes, use_costs,
                   None if timeout is None else start + timeout, cache, prune_sites=prune_sites,
                   carry_stage=carry_stage and Refinement(refinement) is Refinement.WHOLE,
                   keep_abstract_order=(Refinement(refinement) is Refinement.WHOLE if keep_abstract_order is None
                                        else keep_abstract_order))
    plan: list[Action] = []
    status, message = PlanStatus.SOLVED, ""
    failed_level: int | None = None
    improved = 0.0
    try:
        with paused_gc():  # a task's subproblems are many small acyclic objects: see capacity.paused_gc
            for level in range(hierarchy.top - 1, -1, -1):
                plan = _refine_level(ctx, level, plan, goal, Refinement(refinement), window)
                ctx.record(level).plan_length = len(plan)
            plan, improved = _improve_whole(ctx, goal, plan)
            if improved:
                ctx.record(0).plan_length = len(plan)
    except _Failed as exc:
        status, message = exc.result.status, exc.result.message
        failed_level = min(ctx.records, default=None)  # levels are planned top-down: the last one met failed
        plan = []
    levels = [ctx.records[k] for k in sorted(ctx.records, reverse=True)]
    for rec in levels:
        rec.status = status.value if rec.level == failed_level else "widened" if rec.widened else "solved"
    stats = {
        "expanded": float(sum(r.expanded for r in levels)),
        "planner_time_s": ctx.planner_time,
        "calls": float(sum(r.calls for r in levels)),
        "cached": float(sum(r.cached for r in levels)),
        "cached_time_s": ctx.cached_time,
        "cached_cpu_s": ctx.cached_cpu,
        "improved": improved,
    }
    cpu = None if ctx.process_cpu is None else time.thread_time() - cpu_start + ctx.process_cpu
    result = TaskPlan(status, plan, None, time.perf_counter() - start, stats, levels, message, PlanMethod.HPWA, cpu,
                      cached_time_s=ctx.cached_time, cached_cpu_s=ctx.cached_cpu)
    return finish(world, goal, result, validate)
