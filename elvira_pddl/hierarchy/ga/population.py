"""Initial populations: random individuals (section IV-A) and individuals that encode a given partition.

``max_levels`` is the paper's k: the ground level plus the k-1 encoded levels (a universal node, when the last
encoded level has several nodes, comes on top of those).
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from typing import Any

import networkx as nx
import numpy as np

from elvira_pddl.hierarchy.ga.clustering import IndexedGraph, as_indexed, cluster_indices
from elvira_pddl.hierarchy.ga.decode import LevelStack, repair
from elvira_pddl.hierarchy.ga.encoding import Individual

EXACT_CENTRE_LIMIT = 100  # blocks up to this size get exact eccentricities, larger ones estimated ones
LANDMARKS = 8  # BFS sources of the estimate
MAX_TRIALS = 64  # alternative seeds tried per level when seeding a given partition


def random_individual(
    ground: nx.Graph | IndexedGraph,
    rng: np.random.Generator,
    *,
    max_levels: int = 5,
    min_ratio: float = 1 / 8,
    max_ratio: float = 1 / 2,
) -> Individual:
    """k uniform in 2..max_levels; each chromosome a random ordered subset of its level's nodes whose size is a
    random fraction in [min_ratio, max_ratio] of them (at least one). Stops early at a single-node level."""
    if max_levels < 2 or not 0 < min_ratio <= max_ratio <= 1:
        raise ValueError("need max_levels >= 2 and 0 < min_ratio <= max_ratio <= 1")
    stack = LevelStack(as_indexed(ground))
    for _ in range(int(rng.integers(2, max_levels + 1)) - 1):
        n = len(stack.top)
        if n <= 1:
            break
        size = min(n, max(1, round(n * rng.uniform(min_ratio, max_ratio))))
        stack.push([int(j) for j in rng.choice(n, size=size, replace=False)])
    return stack.result().individual


def initial_population(
    ground: nx.Graph | IndexedGraph,
    rng: np.random.Generator,
    size: int = 15,
    *,
    include: Sequence[Individual] = (),
    max_levels: int = 5,
    min_ratio: float = 1 / 8,
    max_ratio: float = 1 / 2,
) -> list[Individual]:
    """``include`` (repaired, at most ``size``) followed by random individuals up to ``size``."""
    ig = as_indexed(ground)
    population = [repair(ind, ig) for ind in include][:size]
    while len(population) < size:
        population.append(
            random_individual(ig, rng, max_levels=max_levels, min_ratio=min_ratio, max_ratio=max_ratio)
        )
    return population


def _bfs(adj: Sequence[Sequence[int]], start: int, allowed: set[int]) -> dict[int, int]:
    """Distances from ``start`` inside ``allowed`` (insertion order = BFS order)."""
    dist = {start: 0}
    frontier = [start]
    while frontier:
        nxt = []
        for u in frontier:
            for v in adj[u]:
                if v in allowed and v not in dist:
                    dist[v] = dist[u] + 1
                    nxt.append(v)
        frontier = nxt
    return dist


def _central_nodes(adj: Sequence[Sequence[int]], block: list[int], count: int) -> list[int]:
    """Up to ``count`` nodes of the block's largest connected part, most central first."""
    left, part = set(block), [block[0]]
    while left:
        piece = list(_bfs(adj, min(left), left))
        left -= set(piece)
        part = piece if len(piece) > len(part) else part
    allowed = set(part)
    if len(part) <= EXACT_CENTRE_LIMIT:
        ecc = {u: max(_bfs(adj, u, allowed).values()) for u in part}
    else:  # eccentricity estimated from farthest-point landmarks (exact at the landmarks' extremes)
        ecc = dict.fromkeys(part, 0)
        spread = dict.fromkeys(part, len(part))
        landmark = part[0]
        for _ in range(LANDMARKS):
            dist = _bfs(adj, landmark, allowed)
            for u, d in dist.items():
                ecc[u] = max(ecc[u], d)
                spread[u] = min(spread[u], d)
            landmark = max(part, key=lambda u: (spread[u], -u))
    return sorted(part, key=lambda u: (ecc[u], u))[:count]


def _owners(adj: Sequence[Sequence[int]], seeds: list[int]) -> list[int]:
    return cluster_indices(adj, seeds)[1]


def _partition_seeds(adj: Sequence[Sequence[int]], labels: list[Hashable], candidates: int) -> list[int]:
    """One seed per block (blocks ordered by first node), chosen among central nodes to maximise agreement
    (nodes that Fig. 4 puts in the cluster of their own block's seed).

    Only the blocks where some node disagrees try their alternative seeds, at most ``MAX_TRIALS`` trials in
    all (each trial clusters the whole level): a partition Fig. 4 reproduces at once costs one clustering.
    """
    blocks: dict[Hashable, list[int]] = {}
    for u, label in enumerate(labels):
        blocks.setdefault(label, []).append(u)
    block_of = [0] * len(labels)
    for j, members in enumerate(blocks.values()):
        for u in members:
            block_of[u] = j
    options = [_central_nodes(adj, members, candidates) for members in blocks.values()]
    seeds = [o[0] for o in options]
    owner = _owners(adj, seeds)
    best = sum(1 for u, o in enumerate(owner) if o == block_of[u])
    unhappy = sorted({block_of[u] for u, o in enumerate(owner) if o != block_of[u]})
    trials = 0
    for j in unhappy:
        for alt in options[j][1:]:
            if best == len(labels) or trials >= MAX_TRIALS:
                return seeds
            trials += 1
            trial = seeds[:j] + [alt] + seeds[j + 1:]
            score = sum(1 for u, o in enumerate(_owners(adj, trial)) if o == block_of[u])
            if score > best:
                seeds, best = trial, score
    return seeds


def _majority(ground_labels: list[Hashable], ground_owner: list[int], n: int) -> list[Hashable]:
    """Per node of a level, the most frequent label of its ground nodes (ties: first seen in ground order)."""
    counts: list[dict[Hashable, int]] = [{} for _ in range(n)]
    for label, o in zip(ground_labels, ground_owner):
        counts[o][label] = counts[o].get(label, 0) + 1
    return [max(c, key=c.__getitem__) for c in counts]


def individual_from_parent_maps(
    ground: nx.Graph | IndexedGraph, parent_maps: Sequence[Mapping[Any, Hashable]], *, candidates: int = 4
) -> Individual:
    """An individual whose Fig. 4 levels reproduce a given hierarchy as closely as the clustering allows.

    ``parent_maps[0]`` maps every ground node to its level-1 block, ``parent_maps[q]`` every level-q block to its
    block above (the ``decode`` format). Each block is seeded by the central node (least eccentricity in the
    block's largest connected part) of the level built so far, then each seed is swapped for one of the next
    ``candidates - 1`` central nodes when that puts more nodes in their own block. A last map with a single
    block (the universe) is skipped.
    """
    ig = as_indexed(ground)
    maps = list(parent_maps)
    if len(maps) > 1 and len(set(maps[-1].values())) == 1:
        maps.pop()
    stack = LevelStack(ig)
    labels: list[Hashable] = list(ig.nodes)
    ground_owner = list(range(len(ig)))
    for q, pmap in enumerate(maps):
        missing = sorted({str(x) for x in labels if x not in pmap})
        if missing:
            raise ValueError(f"parent map {q} has no parent for {missing[:5]}")
        labels = [pmap[x] for x in labels]
        node_labels = _majority(labels, ground_owner, len(stack.top))
        stack.push(_partition_seeds(stack.top.adj, node_labels, candidates))
        ground_owner = [stack.top.owner[o] for o in ground_owner]
    return stack.result().individual


def individual_from_partition(
    ground: nx.Graph | IndexedGraph, parent_map: Mapping[Any, Hashable], *, candidates: int = 4
) -> Individual:
    """A one-chromosome individual reproducing the partition ``parent_map`` (ground node -> block), e.g. rooms."""
    return individual_from_parent_maps(ground, [parent_map], candidates=candidates)
