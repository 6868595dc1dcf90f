"""Seed clustering of a graph, Fig. 4 of the ELVIRA paper.

Each seed starts a cluster. Then, round after round, every cluster in seed order takes all the still unclustered
neighbours of its nodes (neighbours in sorted order), so clusters grow one hop per round and a node contested by
two clusters goes to the earlier seed. When no cluster grows any more, each node no seed could reach becomes a
unitary cluster, in node order (the paper's note: "isolated nodes as unitary clusters in order to always end").
Clusters grown this way are connected.

The work is done on an ``IndexedGraph`` (nodes numbered by sorted id, sorted adjacency tuples), built once per
graph; ``cluster_indices`` is the plain-list core used by the decoder.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from dataclasses import dataclass

import networkx as nx


def node_sort_key(node: Hashable) -> tuple[str, Hashable]:
    """Sort key of ground node ids: by type name, then value (ids of one type must be comparable)."""
    return (type(node).__name__, node)


@dataclass(frozen=True, eq=False)
class IndexedGraph:
    """An undirected graph with nodes numbered 0..n-1 in sorted-id order and sorted neighbour tuples."""

    nodes: tuple[Hashable, ...]
    index: dict[Hashable, int]
    adj: tuple[tuple[int, ...], ...]

    @classmethod
    def from_graph(cls, graph: nx.Graph) -> IndexedGraph:
        """Index a networkx graph (self-loops are ignored)."""
        if graph.is_directed():
            raise ValueError("the ground graph of an AH-graph must be undirected")
        nodes = tuple(sorted(graph.nodes, key=node_sort_key))
        index = {n: i for i, n in enumerate(nodes)}
        adj = tuple(
            tuple(sorted(index[v] for v in graph.adj[n] if v != n)) for n in nodes
        )
        return cls(nodes, index, adj)

    def __len__(self) -> int:
        return len(self.nodes)


def as_indexed(graph: nx.Graph | IndexedGraph) -> IndexedGraph:
    """The graph itself if already indexed, else its index (build it once and reuse it in loops)."""
    return graph if isinstance(graph, IndexedGraph) else IndexedGraph.from_graph(graph)


def cluster_indices(adj: Sequence[Sequence[int]], seeds: Sequence[int]) -> tuple[list[list[int]], list[int]]:
    """Fig. 4 on an indexed graph; ``seeds`` must be distinct valid indices.

    Returns ``(clusters, owner)``: the member lists (seed clusters first, in seed order, each starting with its
    seed; then the unitary clusters) and the cluster index of every node.
    """
    owner = [-1] * len(adj)
    clusters: list[list[int]] = []
    for s in seeds:
        owner[s] = len(clusters)
        clusters.append([s])
    frontiers = [list(c) for c in clusters]
    active = list(range(len(clusters)))
    while active:
        still = []
        for j in active:
            grown = []
            for u in frontiers[j]:
                for v in adj[u]:
                    if owner[v] < 0:
                        owner[v] = j
                        grown.append(v)
            if grown:
                clusters[j].extend(grown)
                frontiers[j] = grown
                still.append(j)
        active = still
    for v, o in enumerate(owner):
        if o < 0:
            owner[v] = len(clusters)
            clusters.append([v])
    return clusters, owner


@dataclass(frozen=True)
class Clusterization:
    """Clusters of a graph's nodes: ``clusters[j]`` lists members (seed first); ``assignment[node] = j``."""

    clusters: list[list[Hashable]]
    assignment: dict[Hashable, int]
    n_seeded: int

    @property
    def unitary(self) -> list[list[Hashable]]:
        """The clusters of nodes no seed reached."""
        return self.clusters[self.n_seeded:]


def cluster(graph: nx.Graph | IndexedGraph, seeds: Sequence[Hashable]) -> Clusterization:
    """Fig. 4 clustering of ``graph`` from ``seeds`` (distinct node ids, in order)."""
    ig = as_indexed(graph)
    missing = [s for s in seeds if s not in ig.index]
    if missing:
        raise ValueError(f"seeds {missing!r} are not nodes of the graph")
    if len(set(seeds)) != len(seeds):
        raise ValueError("seeds must be distinct")
    clusters, owner = cluster_indices(ig.adj, [ig.index[s] for s in seeds])
    return Clusterization(
        clusters=[[ig.nodes[v] for v in c] for c in clusters],
        assignment={ig.nodes[v]: o for v, o in enumerate(owner)},
        n_seeded=len(seeds),
    )
