"""Plan a task on a world: the result type shared by every method, and flat planning on the ground level.

``plan_task`` is the one entry point the CLI, the benchmarks and the optimizer use; the method (``flat`` or
``hpwa``) and the engine are parameters. Every plan reported as solved has been checked on the full, unpruned
ground problem (the in-process simulator always; unified-planning's validator when ``validate`` is on).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field, replace
from typing import Any

from elvira_pddl.domains.compile import compile_level, relevant_boxes
from elvira_pddl.domains.problem import Action, Atom
from elvira_pddl.domains.semantics import InvalidPlan, simulate
from elvira_pddl.hierarchy.ahgraph import Hierarchy
from elvira_pddl.hierarchy.builders import flat_hierarchy
from elvira_pddl.planner.base import Engine, PlanStatus
from elvira_pddl.world import World


@dataclass
class LevelRecord:
    """What one planner call (or one level of HPWA) did."""

    level: int
    nodes: int
    boxes: int
    planning_time_s: float
    expanded: int
    plan_length: int
    status: str
    calls: int = 1
    cached: int = 0
    widened: int = 0
    subproblems: list[dict[str, Any]] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return dict(self.__dict__)


@dataclass
class TaskPlan:
    """The outcome of planning one task: status, ground plan in world ids, distance, time, per-level records.

    ``planning_time_s`` is wall time; ``cpu_time_s`` the CPU time of the same work (this thread plus the
    planner processes), or None when an engine could not measure it.
    """

    status: PlanStatus
    plan: list[Action] = field(default_factory=list)
    cost: float | None = None
    planning_time_s: float = 0.0
    stats: dict[str, float] = field(default_factory=dict)
    levels: list[LevelRecord] = field(default_factory=list)
    message: str = ""
    method: str = "flat"
    cpu_time_s: float | None = None

    @property
    def solved(self) -> bool:
        return self.status is PlanStatus.SOLVED

    def to_json(self) -> dict[str, Any]:
        """The ``--json`` form of the CLI."""
        return {
            "status": self.status.value,
            "plan": [list(step) for step in self.plan],
            "cost": None if self.cost is None else round(self.cost, 4),
            "planning_time_s": round(self.planning_time_s, 6),
            "cpu_time_s": None if self.cpu_time_s is None else round(self.cpu_time_s, 6),
            "stats": self.stats,
            "method": self.method,
            "levels": [r.to_dict() for r in self.levels],
            "message": self.message,
        }


def plan_distance(world: World, plan: Iterable[Action]) -> float:
    """Metres driven by a ground plan (sum of the lengths of its moves)."""
    g = world.graph()
    return sum(g.edges[s[1], s[2]]["length"] for s in plan if s[0] == "move")


def check_ground_plan(world: World, goal: Iterable[Atom], plan: list[Action], with_up: bool) -> None:
    """Check a world-id plan on the full ground problem (all places, all boxes); ``InvalidPlan`` if it fails.

    The goal-less ground problem is compiled once per world object; ground ids map to the world's PDDL names.
    """
    if "ground_problem" not in world.cache:
        world.cache["ground_problem"] = compile_level(world, flat_hierarchy(world), 0, ())
    full = world.cache["ground_problem"]
    names = world.pddl_names()
    problem = replace(full.problem, goal=tuple((a[0], *(names[x] for x in a[1:])) for a in goal))
    steps = full.plan_names(plan)
    simulate(problem, steps)
    if with_up:
        from elvira_pddl.domains.validate import validate_with_up

        validate_with_up(problem, steps)


def finish(world: World, goal: tuple[Atom, ...], result: TaskPlan, validate: bool) -> TaskPlan:
    """Validate a solved result on the full problem and fill in its distance; failures become ERROR."""
    if result.status is not PlanStatus.SOLVED:
        return result
    try:
        check_ground_plan(world, goal, result.plan, with_up=validate)
    except InvalidPlan as exc:
        result.status = PlanStatus.ERROR
        result.message = f"plan failed validation on the full problem: {exc}"
        return result
    result.cost = plan_distance(world, result.plan)
    result.stats["validated"] = 1.0 if validate else 0.0
    return result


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
    """Plan on the whole ground level in one planner call (with relevance pruning unless ``prune`` is off;
    ``prune_sites`` also limits manipulation to where it can be needed, see ``manipulation_sites``)."""
    start, cpu_start = time.perf_counter(), time.thread_time()
    boxes = relevant_boxes(world, goal) if prune else None
    compiled = compile_level(world, flat_hierarchy(world), 0, goal, boxes=boxes, use_costs=use_costs,
                             prune_sites=prune_sites)
    result = engine.solve(compiled.problem, timeout)
    elapsed = time.perf_counter() - start
    process_cpu = result.stats.get("process_cpu_s")
    record = LevelRecord(
        level=0,
        nodes=len(compiled.problem.locations),
        boxes=len(compiled.problem.boxes),
        planning_time_s=result.planning_time_s,
        expanded=int(result.stats.get("expanded", 0)),
        plan_length=len(result.plan),
        status=result.status.value,
        subproblems=[{
            "nodes": len(compiled.problem.locations), "boxes": len(compiled.problem.boxes),
            "time_s": round(result.planning_time_s, 6), "expanded": int(result.stats.get("expanded", 0)),
            "actions": compiled.problem.ground_action_count(), "cached": False, "widened": 0,
            "status": result.status.value,
        }],
    )
    task = TaskPlan(
        status=result.status,
        plan=compiled.plan_ids(result.plan) if result.solved else [],
        planning_time_s=elapsed,
        stats=dict(result.stats),
        levels=[record],
        message=result.message,
        method="flat",
        cpu_time_s=None if process_cpu is None else time.thread_time() - cpu_start + process_cpu,
    )
    return finish(world, goal, task, validate)


def plan_task(
    world: World,
    goal: tuple[Atom, ...],
    engine: Engine,
    hierarchy: Hierarchy | None = None,
    method: str = "flat",
    timeout: float | None = None,
    prune: bool = True,
    use_costs: bool = True,
    validate: bool = True,
    **options: Any,
) -> TaskPlan:
    """Plan ``goal`` with ``method`` (``flat`` or ``hpwa``) on ``engine``."""
    if method == "flat":
        return plan_flat(world, goal, engine, timeout, prune, use_costs, validate, options.get("prune_sites", False))
    from elvira_pddl.hpwa.refine import plan_hpwa

    assert hierarchy is not None, "HPWA needs a hierarchy"
    return plan_hpwa(world, goal, hierarchy, engine, timeout=timeout, prune=prune, use_costs=use_costs,
                     validate=validate, **options)


def make_planner(engine: Engine, hierarchy_spec: str = "rooms", method: str = "hpwa",
                 timeout: float | None = 120.0) -> Callable[[World, tuple[Atom, ...]], list[Action]]:
    """A (world, goal) -> plan callable for simulators; raises ``Unsolvable``, ``PlannerTimeout`` or
    ``PlannerFailure`` when no plan comes back. The hierarchy is rebuilt when the world changes shape."""
    from elvira_pddl.errors import PlannerFailure, PlannerTimeout, Unsolvable
    from elvira_pddl.hierarchy.builders import resolve_hierarchy

    built: dict[int, Hierarchy] = {}

    def planner(world: World, goal: tuple[Atom, ...]) -> list[Action]:
        key = hash((tuple(world.places), tuple((c.a, c.b) for c in world.connections)))
        if key not in built:
            built.clear()
            built[key] = resolve_hierarchy(world, hierarchy_spec)
        result = plan_task(world, goal, engine, built[key], method, timeout=timeout, validate=False)
        if result.status is PlanStatus.SOLVED:
            return result.plan
        if result.status is PlanStatus.UNSOLVABLE:
            raise Unsolvable(result.message or "no plan")
        if result.status is PlanStatus.TIMEOUT:
            raise PlannerTimeout(result.message or "planner timeout")
        raise PlannerFailure(result.message or "planner failure")

    return planner
