"""Seed clustering of a graph, Fig. 4 of the ELVIRA paper.

Each seed starts a cluster. Then, round after round, every cluster in seed order takes all the still unclustered
neighbours of its nodes (neighbours in sorted order), so clusters grow one hop per round and a node contested by
two clusters goes to the earlier seed. When no cluster grows any more, each node no seed could reach becomes a
unitary cluster, in node order (the paper's note: "isolated nodes as unitary clusters in order to always end").
Clusters grown this way are connected.

The work is done on an ``IndexedGraph`` (nodes numbered by sorted id, sorted adjacency tuples), built once per
graph; ``cluster_indices`` is the plain-list core used by the decoder. ``seed_owners`` computes the same
ownership (not the member lists) with numpy, for callers that cluster one large level many times.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from dataclasses import dataclass

import networkx as nx
import numpy as np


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


@dataclass(frozen=True, eq=False)
class Adjacency:
    """An adjacency in compressed sparse rows: the neighbours of node u are ``indices[indptr[u]:indptr[u+1]]``."""

    indptr: np.ndarray
    indices: np.ndarray

    @classmethod
    def of(cls, adj: Sequence[Sequence[int]]) -> Adjacency:
        lengths = np.fromiter((len(a) for a in adj), dtype=np.int64, count=len(adj))
        indptr = np.zeros(len(adj) + 1, dtype=np.int64)
        np.cumsum(lengths, out=indptr[1:])
        indices = np.fromiter((v for a in adj for v in a), dtype=np.int64, count=int(indptr[-1]))
        return cls(indptr, indices)

    def __len__(self) -> int:
        return len(self.indptr) - 1


def seed_owners(adj: Adjacency, seeds: Sequence[int]) -> np.ndarray:
    """The seed index owning each node under Fig. 4 (``cluster_indices``'s ``owner`` for the seeded clusters),
    -1 for the nodes no seed reaches, computed a round at a time: the nodes next to the last round's new ones
    that nobody owns go, each, to the earliest seed among those whose new nodes touch it. O(edges) in all."""
    owner = np.full(len(adj), -1, dtype=np.int64)
    frontier = np.asarray(seeds, dtype=np.int64)
    owner[frontier] = np.arange(len(frontier))
    while frontier.size:
        starts = adj.indptr[frontier]
        counts = adj.indptr[frontier + 1] - starts
        total = int(counts.sum())
        if total == 0:
            break
        base = np.repeat(starts - np.cumsum(counts) + counts, counts)
        neighbours = adj.indices[base + np.arange(total)]
        claim = np.repeat(owner[frontier], counts)
        free = owner[neighbours] < 0
        neighbours, claim = neighbours[free], claim[free]
        order = np.lexsort((claim, neighbours))
        neighbours, claim = neighbours[order], claim[order]
        first = np.ones(len(neighbours), dtype=bool)
        first[1:] = neighbours[1:] != neighbours[:-1]
        frontier = neighbours[first]
        owner[frontier] = claim[first]
    return owner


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
