"""The goal agenda: which goal facts to plan for next, nearest first in the scene graph.

A Rearr(10) task is ten independent errands for a robot that carries one thing at a time; planned jointly,
relaxed-plan heuristics see all ten as one tour and searches stall on plateaus. The agenda hands out a few goal
facts at a time: those whose objects are nearest to the agent in the top level of the hierarchy (breadth-first
over its adjacency), the planner orders the errands within a batch, and facts already reached stay goals while
their objects are in scope.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable

from elvira_pddl.pddl.ground import Fact
from elvira_pddl.pddl.scenegraph import SceneGraph


def positions(graph: SceneGraph, state: Iterable[Fact]) -> dict[str, str]:
    """Where each anchored object is in ``state`` (static anchors: where the initial state put it)."""
    where = dict(graph.anchor)
    anchors = {p: (o, n) for p, o, n in graph.mapping.anchors}
    for pred, args in state:
        spec = anchors.get(pred)
        if spec is not None and args[spec[1]] in graph.level_of:
            where[args[spec[0]]] = args[spec[1]]
    return where


def top_distances(graph: SceneGraph, start: str) -> dict[str, int]:
    """Breadth-first hops from ``start`` to every node of the top level over its adjacency."""
    dist = {start: 0}
    queue = deque([start])
    while queue:
        n = queue.popleft()
        for m in graph.neighbours.get(n, ()):
            if m not in dist and graph.level_of.get(m) == graph.top:
                dist[m] = dist[n] + 1
                queue.append(m)
    return dist


def next_batch(graph: SceneGraph, remaining: list[Fact], state: set[Fact], agent: str | None,
               size: int, movable: set[str]) -> list[Fact]:
    """The ``size`` goal facts of ``remaining`` whose objects are nearest the agent (ties: goal order).

    A fact's distance is that of its nearest ``movable`` object (of its nearest object when it has none).
    """
    where = positions(graph, state)
    start = where.get(agent) if agent is not None else None
    dist = top_distances(graph, graph.ancestor(start, graph.top)) if start is not None else {}
    far = len(graph.nodes[graph.top]) + 1

    def distance(fact: Fact) -> int:
        hops, moving = [], []
        for a in fact[1]:
            node = where.get(a)
            if node is not None and a != agent:
                hops.append(dist.get(graph.ancestor(node, graph.top), far))
                if a in movable:
                    moving.append(hops[-1])
        return min(moving or hops or [0])

    ranked = sorted(range(len(remaining)), key=lambda k: (distance(remaining[k]), k))
    return [remaining[k] for k in ranked[:size]]
