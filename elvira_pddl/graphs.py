"""A small undirected graph with node and edge attributes: the place graph and the AH-graph levels.

``Graph`` keeps networkx's ``Graph`` data layout and iteration orders (nodes in insertion order, each node's
neighbours in the order their edges were added, edges reported once from the earlier node, ``copy`` rebuilt
from the adjacency) for the few operations the planning path uses, so that everything derived from it (names,
edge orders, hierarchies, plans) is what it was when these graphs were networkx graphs, and a command that only
plans does not pay for importing networkx (about 0.2 s) and numpy.

Modules that need networkx's algorithms (community detection, the tests' shortest paths) convert with
``to_networkx``, which rebuilds the same node and neighbour orders; networkx is imported only there.
"""

from __future__ import annotations

import heapq
from collections.abc import Iterable, Iterator, Mapping
from itertools import count
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # pragma: no cover
    import networkx as nx

#: attributes of one node or one edge
Attributes = dict[str, Any]


class NodeView(Mapping[str, Attributes]):
    """The nodes of a graph in insertion order; ``view[n]`` is node ``n``'s attribute dictionary."""

    __slots__ = ("_node",)

    def __init__(self, node: dict[str, Attributes]) -> None:
        self._node = node

    def __getitem__(self, n: str) -> Attributes:
        return self._node[n]

    def __iter__(self) -> Iterator[str]:
        return iter(self._node)

    def __len__(self) -> int:
        return len(self._node)

    def __contains__(self, n: object) -> bool:
        return n in self._node


class EdgeView:
    """The edges of a graph, each once as ``(u, v)`` with ``u`` the node met first (networkx's order);
    ``view[u, v]`` is the edge's attribute dictionary (shared by both directions)."""

    __slots__ = ("_adj",)

    def __init__(self, adj: dict[str, dict[str, Attributes]]) -> None:
        self._adj = adj

    def __iter__(self) -> Iterator[tuple[str, str]]:
        seen: set[str] = set()
        for n, nbrs in self._adj.items():
            for nbr in list(nbrs):
                if nbr not in seen:
                    yield n, nbr
            seen.add(n)

    def data(self) -> Iterator[tuple[str, str, Attributes]]:
        """The edges as ``(u, v, attributes)``, in the order of iteration."""
        seen: set[str] = set()
        for n, nbrs in self._adj.items():
            for nbr, data in nbrs.items():
                if nbr not in seen:
                    yield n, nbr, data
            seen.add(n)

    def __getitem__(self, edge: tuple[str, str]) -> Attributes:
        u, v = edge
        return self._adj[u][v]

    def __contains__(self, edge: object) -> bool:
        if not isinstance(edge, tuple) or len(edge) != 2:
            return False
        u, v = edge
        return u in self._adj and v in self._adj[u]

    def __len__(self) -> int:
        loops = sum(1 for n, nbrs in self._adj.items() if n in nbrs)
        return (sum(len(nbrs) for nbrs in self._adj.values()) + loops) // 2


class Graph:
    """An undirected graph of string nodes with attribute dictionaries on nodes and edges (see the module
    docstring for the orders it keeps)."""

    __slots__ = ("__weakref__", "_added", "_adj", "_node", "edges", "nodes")

    def __init__(self) -> None:
        self._node: dict[str, Attributes] = {}
        self._adj: dict[str, dict[str, Attributes]] = {}
        #: the edges in the order they were (last) added, each under the orientation it was added in
        self._added: dict[tuple[str, str], None] = {}
        self.nodes = NodeView(self._node)
        self.edges = EdgeView(self._adj)

    # ----------------------------------------------------------------- building
    def add_node(self, n: str, /, **attr: Any) -> None:
        """Add node ``n`` (or update its attributes)."""
        if n not in self._node:
            self._adj[n] = {}
            self._node[n] = {}
        self._node[n].update(attr)

    def add_nodes_from(self, nodes: Iterable[str | tuple[str, Mapping[str, Any]]]) -> None:
        """Add nodes given as ids or as ``(id, attributes)``."""
        node, adj = self._node, self._adj
        for entry in nodes:
            if isinstance(entry, tuple):
                n, attr = entry
            else:
                n, attr = entry, {}
            if n not in node:
                adj[n] = {}
                node[n] = dict(attr)
            else:
                node[n].update(attr)

    def add_edge(self, u: str, v: str, /, **attr: Any) -> None:
        """Add the edge ``u``-``v`` (and its nodes), or update its attributes."""
        adj = self._adj
        for n in (u, v):
            if n not in self._node:
                adj[n] = {}
                self._node[n] = {}
        data = adj[u].get(v)
        if data is None:
            data = {}
            self._added[(u, v)] = None
        data.update(attr)
        adj[u][v] = data
        adj[v][u] = data

    def add_edges_from(self, edges: Iterable[tuple[str, str] | tuple[str, str, Mapping[str, Any]]]) -> None:
        """Add edges given as ``(u, v)`` or ``(u, v, attributes)``."""
        node, adj, added = self._node, self._adj, self._added
        for edge in edges:
            u, v = edge[0], edge[1]
            for n in (u, v):
                if n not in node:
                    adj[n] = {}
                    node[n] = {}
            data = adj[u].get(v)
            if data is None:
                data = {}
                added[(u, v)] = None
            if len(edge) == 3:
                data.update(edge[2])  # type: ignore[misc]
            adj[u][v] = data
            adj[v][u] = data

    def remove_edge(self, u: str, v: str) -> None:
        """Remove the edge ``u``-``v``; ``KeyError`` when there is none."""
        if not self.has_edge(u, v):
            raise KeyError(f"no edge {u!r}-{v!r} in the graph")
        del self._adj[u][v]
        if u != v:
            del self._adj[v][u]
        self._forget(u, v)

    def remove_node(self, n: str) -> None:
        """Remove node ``n`` and its edges; ``KeyError`` when it is not in the graph."""
        if n not in self._node:
            raise KeyError(f"node {n!r} is not in the graph")
        nbrs = list(self._adj[n])
        del self._node[n]
        for u in nbrs:
            del self._adj[u][n]
            self._forget(n, u)
        del self._adj[n]

    def _forget(self, u: str, v: str) -> None:
        if (u, v) in self._added:
            del self._added[(u, v)]
        else:
            del self._added[(v, u)]

    # ----------------------------------------------------------------- queries
    @property
    def adj(self) -> Mapping[str, Mapping[str, Attributes]]:
        """Node -> its neighbours (in edge order) -> the edge's attributes."""
        return self._adj

    def __getitem__(self, n: str) -> Mapping[str, Attributes]:
        return self._adj[n]

    def __iter__(self) -> Iterator[str]:
        return iter(self._node)

    def __len__(self) -> int:
        return len(self._node)

    def __contains__(self, n: object) -> bool:
        return n in self._node

    def has_node(self, n: str) -> bool:
        return n in self._node

    def has_edge(self, u: str, v: str) -> bool:
        nbrs = self._adj.get(u)
        return nbrs is not None and v in nbrs

    def neighbors(self, n: str) -> Iterator[str]:
        """The neighbours of ``n`` in edge order; ``KeyError`` when ``n`` is not in the graph."""
        return iter(self._adj[n])

    def degree(self, n: str) -> int:
        """The number of edges at ``n`` (a self-loop counts twice)."""
        nbrs = self._adj[n]
        return len(nbrs) + (1 if n in nbrs else 0)

    def number_of_nodes(self) -> int:
        return len(self._node)

    def number_of_edges(self) -> int:
        return len(self._added)

    @staticmethod
    def is_directed() -> bool:
        return False

    # ----------------------------------------------------------------- copies
    def copy(self) -> Graph:
        """An independent copy (attribute dictionaries copied), rebuilt as networkx's ``copy`` rebuilds it."""
        g = Graph()
        g.add_nodes_from((n, d) for n, d in self._node.items())
        g.add_edges_from((u, v, d) for u, nbrs in self._adj.items() for v, d in nbrs.items())
        return g

    def subgraph(self, nodes: Iterable[str]) -> Graph:
        """The induced subgraph on ``nodes`` (those in the graph) as an independent copy, in this graph's node
        and edge orders."""
        keep = {n for n in nodes if n in self._node}
        g = Graph()
        g.add_nodes_from((n, d) for n, d in self._node.items() if n in keep)
        g.add_edges_from((u, v, self._adj[u][v]) for u, v in self._added if u in keep and v in keep)
        return g

    def __getstate__(self) -> tuple[dict[str, Attributes], dict[str, dict[str, Attributes]], list[tuple[str, str]]]:
        return self._node, self._adj, list(self._added)

    def __setstate__(
        self, state: tuple[dict[str, Attributes], dict[str, dict[str, Attributes]], list[tuple[str, str]]]
    ) -> None:
        node, adj, added = state
        self._node, self._adj, self._added = node, adj, dict.fromkeys(added)
        self.nodes = NodeView(node)
        self.edges = EdgeView(adj)

    def __repr__(self) -> str:
        return f"Graph({self.number_of_nodes()} nodes, {self.number_of_edges()} edges)"


# --------------------------------------------------------------------- algorithms
def node_connected_component(graph: Graph, n: str) -> set[str]:
    """The nodes connected to ``n`` (``n`` included); ``KeyError`` when ``n`` is not in the graph."""
    adj = graph.adj
    seen = {n}
    frontier = [n]
    while frontier:
        nxt = []
        for u in frontier:
            for v in adj[u]:
                if v not in seen:
                    seen.add(v)
                    nxt.append(v)
        frontier = nxt
    return seen


def connected_components(graph: Graph) -> Iterator[set[str]]:
    """The connected components, in the order of their first node."""
    seen: set[str] = set()
    for n in graph:
        if n not in seen:
            component = node_connected_component(graph, n)
            seen |= component
            yield component


def is_connected(graph: Graph) -> bool:
    """Whether every node reaches every other; ``ValueError`` on a graph without nodes (connectivity is
    undefined there, as networkx says)."""
    if not len(graph):
        raise ValueError("connectivity is undefined for a graph without nodes")
    return len(node_connected_component(graph, next(iter(graph)))) == len(graph)


def shortest_path_lengths(graph: Graph, source: str, weight: str = "length") -> dict[str, float]:
    """The shortest-path length from ``source`` to every node it reaches (edge attribute ``weight``, 1 when
    an edge has none), in the order the nodes are settled: networkx's ``single_source_dijkstra_path_length``,
    step for step, so ties and sums come out the same."""
    if source not in graph:
        raise KeyError(f"node {source!r} is not in the graph")
    adj = graph.adj
    dist: dict[str, float] = {}
    seen: dict[str, float] = {source: 0}
    tie = count()
    fringe: list[tuple[float, int, str]] = [(0, next(tie), source)]
    while fringe:
        d, _, v = heapq.heappop(fringe)
        if v in dist:
            continue
        dist[v] = d
        for u, data in adj[v].items():
            vu = d + data.get(weight, 1)
            if u in dist:
                continue
            if u not in seen or vu < seen[u]:
                seen[u] = vu
                heapq.heappush(fringe, (vu, next(tie), u))
    return dist


def to_networkx(graph: Graph) -> nx.Graph:
    """The same graph as a ``networkx.Graph`` with the same node order and neighbour orders (attribute
    dictionaries copied); imports networkx."""
    import networkx as nx

    g = nx.Graph()
    g.add_nodes_from((n, dict(d)) for n, d in graph.nodes.items())
    g.add_edges_from((u, v, dict(graph.adj[u][v])) for u, v in graph._added)
    return g


def component_labels(n: int, edges: Iterable[tuple[int, int]]) -> list[int]:
    """A connected-component label of each of ``n`` nodes joined by ``edges`` (union-find: equal labels, same
    component)."""
    root = list(range(n))
    for a, b in edges:
        while root[a] != a:  # path halving, inlined: this runs for every subproblem's map
            root[a] = a = root[root[a]]
        while root[b] != b:
            root[b] = b = root[root[b]]
        if a != b:
            root[a] = b
    for i in range(n):
        r = root[i]
        while root[r] != r:
            r = root[r]
        root[i] = r
    return root
