"""Shortest routes between a graph's locations, one Dijkstra per source location, computed when first asked for.

Plan improvement (``improve``, ``reorder``) asks for routes between the few places a plan's manipulations use:
never all pairs of the graph. The trees come from the compiled Dijkstra (the optional ``elvira_pddl._routes``
extension) when it is built, else from the Python one here; both order their queue by (distance, name), so they
give the same distances and the same routes.
"""

from __future__ import annotations

import heapq
import itertools
from collections.abc import Sequence
from types import ModuleType

from elvira_pddl.domains.problem import Action

_compiled: ModuleType | None
try:
    from elvira_pddl import _routes as _compiled  # type: ignore[attr-defined, no-redef]
except ImportError:  # not built (no C compiler at install time): the Python Dijkstra below
    _compiled = None

_Adjacency = dict[str, list[tuple[str, int]]]
_Tree = tuple[dict[str, int], dict[str, str]]


def _dijkstra(adjacency: _Adjacency, source: str) -> _Tree:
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


class _CompiledGraph:
    """The graph of ``costs`` in adjacency form for ``_routes.tree``, its locations numbered in the order of their
    names. A location's out-edges may come in any order: the queue pops in the order of (distance, number) and a
    location's predecessor is the first popped that reaches it at its distance, whatever the order in which one
    location's edges are relaxed."""

    def __init__(self, names: list[str], index: dict[str, int], arrays: tuple[bytes, bytes, bytes]) -> None:
        self.names, self.index, self.arrays = names, index, arrays

    @classmethod
    def of(cls, costs: dict[tuple[str, str], int]) -> _CompiledGraph | None:
        """The graph of ``costs``; None when a cost is not an integer the compiled trees take (0..2**31-1)."""
        assert _compiled is not None
        built = _compiled.adjacency(costs)
        return None if built is None else cls(built[0], built[1], built[2:])

    def tree(self, source: str) -> tuple[memoryview, memoryview]:
        """Distances (-1: unreached) and predecessors (-1: none) by location number."""
        assert _compiled is not None
        dist, back = _compiled.tree(*self.arrays, self.index[source])
        return memoryview(dist).cast("q"), memoryview(back).cast("i")


class Routes:
    """Shortest distances and routes between the locations asked for (one Dijkstra per source, on demand)."""

    def __init__(self, costs: dict[tuple[str, str], int]) -> None:
        self._adjacency: _Adjacency = {}
        self._trees: dict[str, _Tree] = {}
        self._graph: _CompiledGraph | None = None
        self._compiled_trees: dict[str, tuple[memoryview, memoryview]] = {}
        if _compiled is not None:
            self._graph = _CompiledGraph.of(costs)
        if self._graph is None:
            for (a, b), c in costs.items():
                self._adjacency.setdefault(a, []).append((b, c))

    def _compiled_tree(self, source: str) -> tuple[memoryview, memoryview] | None:
        graph = self._graph
        if graph is None or source not in graph.index:
            return None
        tree = self._compiled_trees.get(source)
        if tree is None:
            tree = self._compiled_trees[source] = graph.tree(source)
        return tree

    def _tree(self, source: str) -> _Tree:
        tree = self._trees.get(source)
        if tree is None:
            compiled = self._compiled_tree(source)
            if compiled is None:
                tree = _dijkstra(self._adjacency, source)
            else:
                assert self._graph is not None
                names, (dist, back) = self._graph.names, compiled
                tree = ({names[k]: d for k, d in enumerate(dist) if d >= 0},
                        {names[k]: names[b] for k, b in enumerate(back) if b >= 0})
            self._trees[source] = tree
        return tree

    def distances(self, a: str) -> dict[str, int]:
        """The distance from ``a`` to every location reachable from it."""
        return self._tree(a)[0]

    def distance(self, a: str, b: str) -> float:
        compiled = self._compiled_tree(a)
        if compiled is None:
            return self._tree(a)[0].get(b, float("inf"))
        assert self._graph is not None
        k = self._graph.index.get(b)
        d = -1 if k is None else compiled[0][k]
        return float("inf") if d < 0 else d

    def distance_row(self, a: str, targets: Sequence[str | None]) -> list[float]:
        """``distance(a, b)`` for each ``b`` of ``targets`` in turn, 0 for a None."""
        compiled = self._compiled_tree(a)
        if compiled is None:
            return [0.0 if b is None else self.distance(a, b) for b in targets]
        assert self._graph is not None
        index, dist, inf = self._graph.index, compiled[0], float("inf")
        row = []
        for b in targets:
            if b is None:
                row.append(0.0)
                continue
            k = index.get(b)
            d = -1 if k is None else dist[k]
            row.append(inf if d < 0 else d)
        return row

    def moves(self, a: str, b: str) -> list[Action]:
        """The moves of a shortest route from ``a`` to ``b`` (``b`` reachable from ``a``)."""
        compiled = self._compiled_tree(a)
        path = [b]
        if compiled is None:
            back = self._tree(a)[1]
            while path[-1] != a:
                path.append(back[path[-1]])
        else:
            assert self._graph is not None
            names, index, parent = self._graph.names, self._graph.index, compiled[1]
            k, source = index[b], index[a]
            while k != source:
                k = parent[k]
                if k < 0:
                    raise KeyError(b)
                path.append(names[k])
        return [("move", u, v) for u, v in itertools.pairwise(reversed(path))]
