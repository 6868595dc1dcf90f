"""Decoding an individual into the levels of its AH-graph, and repairing it into canonical form.

Level 0 is the ground graph. Chromosome q clusters the level below it with Fig. 4 into the next level, whose
graph links two clusters when some of their children are adjacent. Seeds that are not nodes of the level below
(unknown ground id, index out of range) and repeated seeds are dropped; a chromosome left empty builds no level
(it would be a copy of the level below with the same numbering, so the chromosomes above keep their meaning).
A universal level with the single node ``"universe"`` is put on top when the last level has several nodes.

Abstract nodes are named ``"c{q}-{j}"``: node j (0-based, see ``encoding``) of level q.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from dataclasses import dataclass
from typing import cast

import networkx as nx

from elvira_pddl.hierarchy.ga.clustering import IndexedGraph, as_indexed, cluster_indices
from elvira_pddl.hierarchy.ga.encoding import Individual

UNIVERSE = "universe"


@dataclass(frozen=True, eq=False)
class DecodedLevel:
    """One level: sorted adjacency, the ground anchor of each node, and the parent of each node below.

    The anchor of a node is a ground node that identifies it across individuals: a ground node anchors itself,
    a seed cluster has its seed's anchor, a unitary cluster its single child's. Anchors of a level are distinct.
    """

    adj: tuple[tuple[int, ...], ...]
    anchors: tuple[Hashable, ...]
    owner: tuple[int, ...]
    n_seeded: int

    def __len__(self) -> int:
        return len(self.adj)


def ground_level(ground: IndexedGraph) -> DecodedLevel:
    """Level 0 of every hierarchy over ``ground``."""
    return DecodedLevel(ground.adj, ground.nodes, (), 0)


def next_level(level: DecodedLevel, seeds: Sequence[int]) -> DecodedLevel:
    """The level clustered from ``level`` by ``seeds`` (distinct valid indices of ``level``)."""
    clusters, owner = cluster_indices(level.adj, seeds)
    neighbours: list[set[int]] = [set() for _ in clusters]
    for u, around in enumerate(level.adj):
        ou = owner[u]
        mine = neighbours[ou]
        for v in around:
            ov = owner[v]
            if ov != ou:
                mine.add(ov)
    return DecodedLevel(
        adj=tuple(tuple(sorted(s)) for s in neighbours),
        anchors=tuple(level.anchors[c[0]] for c in clusters),
        owner=tuple(owner),
        n_seeded=len(seeds),
    )


class LevelStack:
    """Builds levels one chromosome at a time, keeping the canonical chromosomes that built them."""

    def __init__(self, ground: IndexedGraph) -> None:
        if len(ground) == 0:
            raise ValueError("the ground graph has no nodes")
        self.ground = ground
        self.levels: list[DecodedLevel] = [ground_level(ground)]
        self.chromosomes: list[tuple[Hashable, ...]] = []

    @property
    def top(self) -> DecodedLevel:
        return self.levels[-1]

    def push(self, indices: Sequence[int]) -> None:
        """Cluster the top level from ``indices``, invalid and repeated ones dropped (none left: no level)."""
        n = len(self.top)
        seen: set[int] = set()
        seeds = []
        for s in indices:
            if 0 <= s < n and s not in seen:
                seen.add(s)
                seeds.append(s)
        if not seeds:
            return
        on_ground = len(self.levels) == 1
        self.chromosomes.append(tuple(self.ground.nodes[s] for s in seeds) if on_ground else tuple(seeds))
        self.levels.append(next_level(self.top, seeds))

    def push_anchors(self, anchors: Sequence[Hashable]) -> None:
        """``push`` for seeds given by the anchors of top-level nodes (unknown anchors dropped)."""
        where = {a: j for j, a in enumerate(self.top.anchors)}
        self.push([where.get(a, -1) for a in anchors])

    def result(self) -> DecodedHierarchy:
        return DecodedHierarchy(Individual(tuple(self.chromosomes)), self.ground, tuple(self.levels))


@dataclass(frozen=True, eq=False)
class DecodedHierarchy:
    """The AH-graph of an individual: its canonical individual and its encoded levels (ground first)."""

    individual: Individual
    ground: IndexedGraph
    levels: tuple[DecodedLevel, ...]

    @property
    def has_universe(self) -> bool:
        """Whether a universal node is added on top of the encoded levels."""
        return len(self.levels[-1]) > 1

    @property
    def depth(self) -> int:
        """Number of levels, ground and universe included."""
        return len(self.levels) + int(self.has_universe)

    def sizes(self) -> list[int]:
        """Number of nodes of every level, ground first, universe included."""
        return [len(lv) for lv in self.levels] + ([1] if self.has_universe else [])

    def names(self, q: int) -> list[Hashable]:
        """Node names of level q (ground ids for q = 0)."""
        if q == 0:
            return list(self.ground.nodes)
        if q == len(self.levels):
            if not self.has_universe:
                raise IndexError(q)
            return [UNIVERSE]
        return [f"c{q}-{j}" for j in range(len(self.levels[q]))]

    def parent_maps(self) -> list[dict[Hashable, Hashable]]:
        """Per level but the top: node name -> parent name in the level above."""
        maps = []
        for q in range(1, len(self.levels)):
            below, above = self.names(q - 1), self.names(q)
            maps.append({below[i]: above[o] for i, o in enumerate(self.levels[q].owner)})
        if self.has_universe:
            maps.append({n: UNIVERSE for n in self.names(len(self.levels) - 1)})
        return maps

    def graph(self, q: int) -> nx.Graph:
        """The graph of level q as networkx (nodes named as in ``names``)."""
        names = self.names(q)
        g = nx.Graph()
        g.add_nodes_from(names)
        if q < len(self.levels):
            g.add_edges_from((names[u], names[v]) for u, nb in enumerate(self.levels[q].adj) for v in nb if u < v)
        return g


def decode_hierarchy(individual: Individual, ground: nx.Graph | IndexedGraph) -> DecodedHierarchy:
    """Build the levels encoded by ``individual`` over ``ground``, dropping invalid seeds."""
    stack = LevelStack(as_indexed(ground))
    index = stack.ground.index
    for position, chromosome in enumerate(individual):
        if position == 0:
            stack.push([index.get(s, -1) for s in chromosome])
        else:
            stack.push(cast(tuple[int, ...], chromosome))
    return stack.result()


def decode(individual: Individual, ground: nx.Graph | IndexedGraph) -> list[dict[Hashable, Hashable]]:
    """Parent maps level by level (ground nodes -> ``c1-j`` -> ``c2-j`` ... -> one top node)."""
    return decode_hierarchy(individual, ground).parent_maps()


def decode_world(individual: Individual, ground: nx.Graph | IndexedGraph) -> list[dict[str, str]]:
    """``decode`` over a world's place graph, whose node ids are strings (as ``build_hierarchy`` takes them)."""
    return [{str(k): str(v) for k, v in level.items()} for level in decode(individual, ground)]


def repair(individual: Individual, ground: nx.Graph | IndexedGraph) -> Individual:
    """The canonical individual decoding to the same hierarchy: no invalid or repeated seed, no empty chromosome.

    If the ground chromosome is dropped, the next chromosome (indices of ground nodes) is rewritten in ground ids.
    """
    return decode_hierarchy(individual, ground).individual
