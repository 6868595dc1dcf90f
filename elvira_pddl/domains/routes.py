"""Shortest routes between a graph's locations, one Dijkstra per source location, computed when first asked for.

Plan improvement (``improve``, ``reorder``) asks for routes between the few places a plan's manipulations use:
never all pairs of the graph.
"""

from __future__ import annotations

import heapq
import itertools

from elvira_pddl.domains.problem import Action

_Adjacency = dict[str, list[tuple[str, int]]]


def _dijkstra(adjacency: _Adjacency, source: str) -> tuple[dict[str, int], dict[str, str]]:
    """Distances from ``source`` and the predecessor of each reached location on a shortest path."""
    dist = {source: 0}
    back: dict[str, str] = {}
    heap = [(0, source)]
    while heap:
        d, u = heapq.heappop(heap)
        if d > dist[u]:
            continue
        for v, w in adjacency.get(u, ()):
            nd = d + w
            if nd < dist.get(v, nd + 1):
                dist[v], back[v] = nd, u
                heapq.heappush(heap, (nd, v))
    return dist, back


class Routes:
    """Shortest distances and routes between the locations asked for (one Dijkstra per source, on demand)."""

    def __init__(self, costs: dict[tuple[str, str], int]) -> None:
        self._adjacency: _Adjacency = {}
        for (a, b), c in costs.items():
            self._adjacency.setdefault(a, []).append((b, c))
        self._trees: dict[str, tuple[dict[str, int], dict[str, str]]] = {}

    def _tree(self, source: str) -> tuple[dict[str, int], dict[str, str]]:
        tree = self._trees.get(source)
        if tree is None:
            tree = self._trees[source] = _dijkstra(self._adjacency, source)
        return tree

    def distances(self, a: str) -> dict[str, int]:
        """The distance from ``a`` to every location reachable from it."""
        return self._tree(a)[0]

    def distance(self, a: str, b: str) -> float:
        return self._tree(a)[0].get(b, float("inf"))

    def moves(self, a: str, b: str) -> list[Action]:
        """The moves of a shortest route from ``a`` to ``b`` (``b`` reachable from ``a``)."""
        back = self._tree(a)[1]
        path = [b]
        while path[-1] != a:
            path.append(back[path[-1]])
        return [("move", u, v) for u, v in itertools.pairwise(reversed(path))]
