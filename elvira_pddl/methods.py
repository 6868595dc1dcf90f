"""Choosing a planning method: ``plan_task`` calls flat planning or HPWA, the two peers below it.

``plan_task`` is the one entry point of the CLI, the benchmarks and the optimizer; ``make_planner`` wraps it as
the (world, goal) -> plan callable the simulators use.
"""

from __future__ import annotations

from collections.abc import Callable

from elvira_pddl.atoms import Action, Atom
from elvira_pddl.errors import PlannerFailure, PlannerTimeout, Unsolvable, UsageError
from elvira_pddl.flat_planning import plan_flat
from elvira_pddl.hierarchy.ahgraph import Hierarchy
from elvira_pddl.hierarchy.builders import resolve_hierarchy
from elvira_pddl.hpwa.cache import SubproblemCache
from elvira_pddl.hpwa.refine import plan_hpwa
from elvira_pddl.planner.base import Engine, PlanStatus
from elvira_pddl.plans.records import PlanMethod, Refinement, TaskPlan
from elvira_pddl.world import World


def plan_task(
    world: World,
    goal: tuple[Atom, ...],
    engine: Engine,
    hierarchy: Hierarchy | None = None,
    method: PlanMethod = PlanMethod.FLAT,
    *,
    timeout: float | None = None,
    prune: bool = True,
    use_costs: bool = True,
    validate: bool = True,
    refinement: Refinement = Refinement.WINDOW,
    window: int = 2,
    cache: SubproblemCache | None = None,
    prune_sites: bool | None = None,
) -> TaskPlan:
    """Plan ``goal`` (world ids) with ``method`` on ``engine``; HPWA needs ``hierarchy``.

    ``refinement``, ``window`` and ``cache`` are HPWA's; ``prune_sites`` (limit manipulation to where it can be
    needed) defaults to on for HPWA and off for flat planning, whose pruned form is the box-pruned baseline.
    """
    if PlanMethod(method) is PlanMethod.FLAT:
        return plan_flat(world, goal, engine, timeout, prune, use_costs, validate, prune_sites=bool(prune_sites))
    if hierarchy is None:
        raise UsageError("HPWA needs a hierarchy")
    return plan_hpwa(world, goal, hierarchy, engine, timeout=timeout, prune=prune, use_costs=use_costs,
                     validate=validate, refinement=Refinement(refinement), window=window, cache=cache,
                     prune_sites=True if prune_sites is None else prune_sites)


def make_planner(engine: Engine, hierarchy_spec: str = "rooms", method: PlanMethod = PlanMethod.HPWA,
                 timeout: float | None = 120.0) -> Callable[[World, tuple[Atom, ...]], list[Action]]:
    """A (world, goal) -> plan callable for simulators; raises ``Unsolvable``, ``PlannerTimeout`` or
    ``PlannerFailure`` when no plan comes back. The hierarchy is rebuilt when the world changes shape."""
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
