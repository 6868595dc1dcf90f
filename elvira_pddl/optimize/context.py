"""What a hierarchy's fitness depends on: the world it is scored on, the weighted tasks, the cost model.

Its ``key`` changes whenever any of them does, its ``plan_key`` when what the plans depend on does (places,
connections, boxes, the robot, and the cost model when the planner plans on learned driving times) and its
``ground_key`` only when the place graph does. An ``optimize`` run has one context; the life-long run makes a
new one at every optimizer step (the scene changes, tasks arrive, the cost model learns).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass

from elvira_pddl.costmodel import ExecutionCostModel
from elvira_pddl.hierarchy.ga.clustering import IndexedGraph, as_indexed
from elvira_pddl.optimize.kinds import PlanCosts
from elvira_pddl.tasks import Task
from elvira_pddl.world import World


def _digest(data: object) -> str:
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()[:16]


def ground_key(world: World) -> str:
    """A digest of the place graph (places and connections with their lengths)."""
    return _digest([sorted(world.places), sorted([c.a, c.b, c.length] if c.a < c.b else [c.b, c.a, c.length]
                                                 for c in world.connections)])


@dataclass(frozen=True)
class FitnessContext:
    """The world the optimizer scores hierarchies on, the weighted tasks and the cost model."""

    world: World
    tasks: tuple[Task, ...]
    model: ExecutionCostModel
    ground: IndexedGraph
    ground_key: str
    plan_key: str
    key: str

    @classmethod
    def make(cls, world: World, tasks: tuple[Task, ...], model: ExecutionCostModel,
             plan_costs: PlanCosts) -> FitnessContext:
        """Build the context and its keys (``plan_costs`` as in ``FitnessConfig``)."""
        ground = ground_key(world)
        scene = [ground, sorted([b.id, b.at, b.on] for b in world.boxes.values()), world.robot]
        plan = _digest([scene, model.to_dict() if PlanCosts(plan_costs) is PlanCosts.LEARNED else None])
        weighted = [[list(map(list, t.goal)), t.frequency] for t in tasks]
        key = _digest([plan, weighted, model.to_dict()])
        return cls(world, tasks, model, as_indexed(world.graph()), ground, plan, key)
