"""Flat planning: the whole task in one planner call on the ground level (the place graph itself).

With relevance pruning (the default) only the boxes that can matter for the goal are in the problem; with
``prune_sites`` manipulation is also limited to where it can be needed (``compile.manipulation_sites``).
"""

from __future__ import annotations

import time

from elvira_pddl.atoms import Atom
from elvira_pddl.capacity import paused_gc
from elvira_pddl.domains.compile import compile_ground, relevant_boxes
from elvira_pddl.planner.base import Engine, engine_for_task
from elvira_pddl.plans.check import finish
from elvira_pddl.plans.records import LevelRecord, PlanMethod, SubproblemRecord, TaskPlan
from elvira_pddl.world import World


def plan_flat(
    world: World,
    goal: tuple[Atom, ...],
    engine: Engine,
    timeout: float | None = None,
    prune: bool = True,
    use_costs: bool = True,
    validate: bool = True,
    prune_sites: bool = False,
) -> TaskPlan:
    """Plan ``goal`` (world ids) on the whole ground level in one call of ``engine``; the plan is in world ids."""
    start, cpu_start = time.perf_counter(), time.thread_time()
    with paused_gc():  # the ground problem is many small acyclic objects: see capacity.paused_gc
        boxes = relevant_boxes(world, goal) if prune else None
        compiled = compile_ground(world, goal, boxes=boxes, use_costs=use_costs, prune_sites=prune_sites)
        result = engine_for_task(engine, goal).solve(compiled.problem, timeout)
    elapsed = time.perf_counter() - start
    process_cpu = result.stats.get("process_cpu_s")
    subproblem = SubproblemRecord.of(compiled.problem, result, cached=False)
    record = LevelRecord(
        level=0,
        nodes=subproblem.nodes,
        boxes=subproblem.boxes,
        planning_time_s=result.planning_time_s,
        expanded=subproblem.expanded,
        plan_length=len(result.plan),
        status=result.status.value,
        subproblems=[subproblem],
    )
    task = TaskPlan(
        status=result.status,
        plan=compiled.plan_ids(result.plan) if result.solved else [],
        planning_time_s=elapsed,
        stats=dict(result.stats),
        levels=[record],
        message=result.message,
        method=PlanMethod.FLAT,
        cpu_time_s=None if process_cpu is None else time.thread_time() - cpu_start + process_cpu,
    )
    return finish(world, goal, task, validate)
