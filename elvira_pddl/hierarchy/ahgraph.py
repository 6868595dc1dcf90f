"""The AH-graph: level 0 is the place graph, every level maps each node to one parent above, one node on top.

Edges of an abstract level exist where children of the two nodes are connected; the edge's length is the
shortest ground distance between the two nodes' representative places. A node's representative is the ground
place nearest to the centroid of its ground places (its seed's representative when built from seeds).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

from elvira_pddl.capacity import paused_gc
from elvira_pddl.errors import BadInput
from elvira_pddl.fileio import check_format
from elvira_pddl.graphs import Graph
from elvira_pddl.hierarchy.distances import pair_distances
from elvira_pddl.world import World

UNIVERSE = "universe"
HIERARCHY_FORMAT = "elvira-hierarchy"


@dataclass
class Level:
    """One level: its graph (edge attribute ``length`` in metres) and each node's parent in the level above."""

    index: int
    graph: Graph
    parent: dict[str, str]
    representative: dict[str, str]
    children: dict[str, list[str]] = field(default_factory=dict)


@dataclass
class Hierarchy:
    """A validated stack of levels over a world's place graph; build it with ``build_hierarchy``."""

    name: str
    levels: list[Level]
    world_version: int = 0

    @property
    def depth(self) -> int:
        """Number of levels, ground and universal included."""
        return len(self.levels)

    @property
    def top(self) -> int:
        return len(self.levels) - 1

    def ancestor(self, node: str, level: int, from_level: int = 0) -> str:
        """The node of ``level`` that contains ``node`` of ``from_level``."""
        for k in range(from_level, level):
            node = self.levels[k].parent[node]
        return node

    def ground_places(self, node: str, level: int) -> list[str]:
        """All ground places under ``node`` of ``level``."""
        frontier = [node]
        for k in range(level, 0, -1):
            frontier = [c for n in frontier for c in self.levels[k].children[n]]
        return frontier

    def parent_maps(self) -> list[dict[str, str]]:
        """The parent map of each level but the top (the hierarchy file's content)."""
        return [dict(level.parent) for level in self.levels[:-1]]

    def to_dict(self) -> dict:
        """The JSON hierarchy file form."""
        return {"format": HIERARCHY_FORMAT, "format_version": 1, "name": self.name, "levels": self.parent_maps()}

    def summary(self) -> list[dict[str, int]]:
        """Per level: nodes and edges."""
        return [{"level": lv.index, "nodes": lv.graph.number_of_nodes(), "edges": lv.graph.number_of_edges()}
                for lv in self.levels]


def _pairwise_sum(values: list[float], start: int, n: int) -> float:
    """The sum of ``values[start:start + n]`` added in numpy's order (pairwise, eight partial sums per block of
    at most 128), so that a centroid comes out to the last bit as ``numpy.mean`` computes it: the
    representatives and with them every abstract edge length stay what they were when numpy computed them."""
    if n < 8:
        total = 0.0
        for i in range(start, start + n):
            total += values[i]
        return total
    if n <= 128:
        r = values[start:start + 8]
        end = start + n - n % 8
        for i in range(start + 8, end, 8):
            for j in range(8):
                r[j] += values[i + j]
        total = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
        for i in range(end, start + n):
            total += values[i]
        return total
    half = n // 2
    half -= half % 8
    return _pairwise_sum(values, start, half) + _pairwise_sum(values, start + half, n - half)


def mean(values: list[float]) -> float:
    """The mean of ``values`` (not empty), as ``numpy.mean`` computes it for a float array."""
    return _pairwise_sum(values, 0, len(values)) / len(values)


def _centroid_place(world: World, places: list[str]) -> str:
    xs = [world.places[p].x for p in places]
    ys = [world.places[p].y for p in places]
    mx, my = mean(xs), mean(ys)
    d2 = [(x - mx) * (x - mx) + (y - my) * (y - my) for x, y in zip(xs, ys)]
    best = min(range(len(places)), key=lambda i: (round(d2[i], 9), places[i]))
    return places[best]


def build_hierarchy(
    world: World,
    parent_maps: Sequence[Mapping[str, str]],
    name: str = "hierarchy",
    representatives: list[Mapping[str, str]] | None = None,
) -> Hierarchy:
    """Build and validate an AH-graph from parent maps (level k node -> level k+1 node), ground first.

    A universal level is added on top when the last map has more than one parent. ``representatives`` may give,
    per abstract level (index 0 for level 1), a node's representative child; otherwise the child whose ground
    representative is nearest to the node's ground centroid is used.
    """
    with paused_gc():
        return _build(world, parent_maps, name, representatives)


def _build(world: World, parent_maps: Sequence[Mapping[str, str]], name: str,
           representatives: list[Mapping[str, str]] | None) -> Hierarchy:
    maps = [dict(m) for m in parent_maps]
    if not maps or len(set(maps[-1].values())) > 1:
        top_nodes = list(world.places) if not maps else sorted(set(maps[-1].values()))
        maps.append({n: UNIVERSE for n in top_nodes})
    graph = world.graph()
    levels = [Level(0, graph, {}, {p: p for p in world.places})]
    for k, pmap in enumerate(maps):
        below = levels[k]
        missing = [n for n in below.graph.nodes if n not in pmap]
        if missing:
            raise BadInput(f"hierarchy level {k}: node {missing[0]!r} has no parent")
        extra = [n for n in pmap if n not in below.graph]
        if extra:
            raise BadInput(f"hierarchy level {k}: unknown node {extra[0]!r}")
        below.parent = {n: str(pmap[n]) for n in below.graph.nodes}
        children: dict[str, list[str]] = {}
        for n in below.graph.nodes:
            children.setdefault(below.parent[n], []).append(n)
        reps = _representatives(world, below, children, representatives, k)
        upper = Graph()
        upper.add_nodes_from(children)
        for a, b in below.graph.edges:
            pa, pb = below.parent[a], below.parent[b]
            if pa != pb:
                upper.add_edge(pa, pb)
        levels.append(Level(k + 1, upper, {}, reps, children))
    _set_abstract_lengths(world, levels)
    hierarchy = Hierarchy(name, levels, world.version)
    validate(hierarchy)
    return hierarchy


def _representatives(
    world: World,
    below: Level,
    children: dict[str, list[str]],
    given: list[Mapping[str, str]] | None,
    k: int,
) -> dict[str, str]:
    reps: dict[str, str] = {}
    chosen = given[k] if given is not None and k < len(given) else {}
    for node, kids in children.items():
        child = chosen.get(node)
        if child is not None and child in kids:
            reps[node] = below.representative[child]
            continue
        candidates = [below.representative[c] for c in kids]
        centre = _centroid_place(world, candidates)
        reps[node] = centre
    return reps


def _set_abstract_lengths(world: World, levels: list[Level]) -> None:
    pairs = [(lv.representative[a], lv.representative[b]) for lv in levels[1:] for a, b in lv.graph.edges]
    dist = pair_distances(world, pairs)
    for lv in levels[1:]:
        reps = lv.representative
        for a, b, data in lv.graph.edges.data():
            d = dist[(reps[a], reps[b])]
            data["length"] = d if math.isfinite(d) else 0.0


def validate(hierarchy: Hierarchy) -> None:
    """Check the AH-graph invariants; raise ``BadInput`` naming the first violation."""
    levels = hierarchy.levels
    if len(levels) < 2:
        raise BadInput("a hierarchy needs a ground level and a universal level")
    if levels[-1].graph.number_of_nodes() != 1:
        raise BadInput("the top level of a hierarchy must have exactly one node")
    for k, lv in enumerate(levels[:-1]):
        upper = levels[k + 1]
        for n in lv.graph.nodes:
            p = lv.parent.get(n)
            if p is None or p not in upper.graph:
                raise BadInput(f"hierarchy level {k}: node {n!r} has no parent in level {k + 1}")
        for p in upper.graph.nodes:
            if not upper.children.get(p):
                raise BadInput(f"hierarchy level {k + 1}: node {p!r} has no children")


def load_parent_maps(data: object, source: str) -> list[dict[str, str]]:
    """Parent maps from a hierarchy file's JSON content (``{"levels": [{node: parent}, ...]}``)."""
    if not isinstance(data, dict) or not isinstance(data.get("levels"), list):
        raise BadInput(f"{source}: a hierarchy file is an object with a 'levels' list of parent maps")
    check_format(data, source, HIERARCHY_FORMAT, (1,))
    maps = []
    for k, entry in enumerate(data["levels"]):
        if not isinstance(entry, dict) or not all(
            isinstance(a, str) and isinstance(b, str) for a, b in entry.items()
        ):
            raise BadInput(f"{source}: levels[{k}] must map node ids to parent ids (strings)")
        maps.append(dict(entry))
    return maps


def nodes_at(hierarchy: Hierarchy, level: int) -> Iterable[str]:
    """The node ids of a level."""
    return hierarchy.levels[level].graph.nodes
