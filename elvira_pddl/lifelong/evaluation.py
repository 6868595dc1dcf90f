"""What the fitness of the life-long run depends on, and the subproblem cache that survives world changes.

The **context** is what eq. 11 depends on: the known world as the optimizer scores it (the scene, with the
robot at its dock), the weighted task set and the execution-cost model. Its ``key`` changes whenever any of
them does, its ``plan_key`` when what the plans depend on does (places, connections, boxes, dock, and the cost
model when the planner plans on learned driving times) and its ``ground_key`` only when the place graph does.

The ``ContentCache`` is keyed by the whole content of each subproblem (places, edges, boxes, robot, goal), so
unlike ``SubproblemCache`` it is *not* cleared when the world version changes: a subproblem that a world change
did not touch stays solved, for every GA variant and every generation. Cached subproblems count at the time
they took when solved (``fitness.planning_seconds``), so the cache never flatters a hierarchy.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass

from elvira_pddl.costmodel import ExecutionCostModel
from elvira_pddl.hierarchy.ga.clustering import IndexedGraph, as_indexed
from elvira_pddl.hpwa.cache import SubproblemCache
from elvira_pddl.optimize.fitness import WeightedTask
from elvira_pddl.world import World


class ContentCache(SubproblemCache):
    """A subproblem cache that survives world versions (its key is the subproblem's whole content)."""

    def check_version(self, world_version: int) -> None:
        """Remember the version; nothing is dropped (a changed subproblem has another key)."""
        self.world_version = world_version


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
    tasks: tuple[WeightedTask, ...]
    model: ExecutionCostModel
    ground: IndexedGraph
    ground_key: str
    plan_key: str
    key: str

    @classmethod
    def make(cls, world: World, tasks: tuple[WeightedTask, ...], model: ExecutionCostModel,
             plan_costs: str) -> FitnessContext:
        """Build the context and its keys (``plan_costs`` as in ``FitnessConfig``)."""
        ground = ground_key(world)
        scene = [ground, sorted([b.id, b.at, b.on] for b in world.boxes.values()), world.robot]
        plan = _digest([scene, model.to_dict() if plan_costs == "learned" else None])
        weighted = [[list(map(list, t.goal)), t.frequency] for t in tasks]
        key = _digest([plan, weighted, model.to_dict()])
        return cls(world, tasks, model, as_indexed(world.graph()), ground, plan, key)
