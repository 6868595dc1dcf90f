"""Ground shortest-path distances between given pairs of places, without all-pairs or whole-graph searches.

An abstract edge of the AH-graph is as long as the ground shortest path between its two nodes' representative
places. ``pair_distances`` groups the pairs by source and runs one Dijkstra per source that stops as soon as
all of that source's targets are settled: the work is the ball around each source that reaches its farthest
target, which for the neighbouring clusters of a level is a few clusters' worth of places, not the world
(measured on campus-l in docs/campus.md).
The index-based adjacency of a world is built once per world object.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Iterable
from dataclasses import dataclass

from elvira_pddl.capacity import paused_gc
from elvira_pddl.memo import PerObjectMemo
from elvira_pddl.world import World


@dataclass(frozen=True, eq=False)
class GroundIndex:
    """Places numbered 0..n-1 and, per place, its neighbours with the connection lengths."""

    index: dict[str, int]
    neighbours: list[list[tuple[int, float]]]


_INDEX: PerObjectMemo[World, GroundIndex] = PerObjectMemo()


def _build_index(world: World) -> GroundIndex:
    with paused_gc():
        index = {p: i for i, p in enumerate(world.places)}
        neighbours: list[list[tuple[int, float]]] = [[] for _ in index]
        for c in world.connections:
            a, b, length = index[c.a], index[c.b], max(c.length, 1e-9)
            neighbours[a].append((b, length))
            neighbours[b].append((a, length))
    return GroundIndex(index, neighbours)


def ground_index(world: World) -> GroundIndex:
    """The (memoised) index-based adjacency of the world's place graph."""
    return _INDEX.get(world, _build_index)


def _settle(neighbours: list[list[tuple[int, float]]], source: int, targets: set[int]) -> dict[int, float]:
    """Dijkstra from ``source`` until every target is settled (or the component is exhausted)."""
    dist = {source: 0.0}
    get = dist.get
    found: dict[int, float] = {}
    left = len(targets)
    heap = [(0.0, source)]
    pop, push = heapq.heappop, heapq.heappush
    while heap:
        d, u = pop(heap)
        if d > dist[u]:
            continue
        if u in targets:
            found[u] = d
            left -= 1
            if not left:
                break
        for v, w in neighbours[u]:
            nd = d + w
            if nd < get(v, math.inf):
                dist[v] = nd
                push(heap, (nd, v))
    return found


def pair_distances(world: World, pairs: Iterable[tuple[str, str]]) -> dict[tuple[str, str], float]:
    """The ground shortest-path length (metres) of each ``(a, b)`` pair of places, under both ``(a, b)`` and
    ``(b, a)``; 0 for ``a == b``, ``inf`` when unreachable.

    Each unordered pair is searched once, from the end that takes part in more pairs (a hub such as the
    outdoors of a campus is one search for all its neighbours, not one search from each of them)."""
    ground = ground_index(world)
    result: dict[tuple[str, str], float] = {}
    unordered: set[tuple[str, str]] = set()
    for a, b in pairs:
        if a == b:
            result[(a, b)] = 0.0
        else:
            unordered.add((a, b) if a < b else (b, a))
    degree: dict[str, int] = {}
    for a, b in unordered:
        degree[a] = degree.get(a, 0) + 1
        degree[b] = degree.get(b, 0) + 1
    by_source: dict[str, set[str]] = {}
    for a, b in unordered:
        source, target = (a, b) if (degree[a], b) >= (degree[b], a) else (b, a)
        by_source.setdefault(source, set()).add(target)
    for a in sorted(by_source):
        targets = by_source[a]
        found = _settle(ground.neighbours, ground.index[a], {ground.index[b] for b in targets})
        for b in targets:
            result[(a, b)] = result[(b, a)] = found.get(ground.index[b], math.inf)
    return result
