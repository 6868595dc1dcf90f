"""Hierarchy builders: flat, rooms, room groups (several abstract levels), and hierarchy files."""

from __future__ import annotations

import math
from pathlib import Path

import networkx as nx

from elvira_pddl.errors import BadInput
from elvira_pddl.fileio import read_json, write_json_atomic
from elvira_pddl.hierarchy.ahgraph import Hierarchy, build_hierarchy, load_parent_maps
from elvira_pddl.memo import PerObjectMemo
from elvira_pddl.world import World

BUILDER_NAMES = ("flat", "rooms", "groups")
_FLAT: PerObjectMemo[World, Hierarchy] = PerObjectMemo()


def flat_hierarchy(world: World) -> Hierarchy:
    """Ground level plus the universal node (built once per world object)."""
    return _FLAT.get(world, lambda w: build_hierarchy(w, [], name="flat"))


def _room_parent_map(world: World) -> tuple[dict[str, str], dict[str, str]]:
    reps: dict[str, str] = {}
    for room, places in world.rooms().items():
        centres = [p for p in places if world.places[p].kind == "room-centre"]
        if centres:
            reps[room] = centres[0]
    return {p.id: p.room for p in world.places.values()}, reps


def rooms_hierarchy(world: World) -> Hierarchy:
    """Places -> rooms -> universe; a room is represented by its room-centre place."""
    if len(world.rooms()) == 1:
        return flat_hierarchy(world)
    pmap, reps = _room_parent_map(world)
    return build_hierarchy(world, [pmap], name="rooms", representatives=[reps])


def group_nodes(graph: nx.Graph, positions: dict[str, tuple[float, float]], size: int, prefix: str) -> dict[str, str]:
    """Partition a level's graph into connected groups of about ``size`` nodes.

    Seeds are spread by farthest-point sampling on the graph distance; every node joins its nearest seed
    (a graph Voronoi partition, so each group is connected within its component).
    """
    nodes = sorted(graph.nodes)
    count = max(1, math.ceil(len(nodes) / size))
    start = min(nodes, key=lambda n: (positions[n][0] + positions[n][1], n))
    seeds = [start]
    dist = dict(nx.single_source_dijkstra_path_length(graph, start, weight="length"))
    while len(seeds) < count:
        far = max(nodes, key=lambda n: (dist.get(n, math.inf), n))
        if far in seeds:
            break
        seeds.append(far)
        for n, d in nx.single_source_dijkstra_path_length(graph, far, weight="length").items():
            if d < dist.get(n, math.inf):
                dist[n] = d
    _, paths = nx.multi_source_dijkstra(graph, set(seeds), weight="length")
    seed_name = {s: f"{prefix}{i}" for i, s in enumerate(seeds)}
    parent = {}
    for n in nodes:
        if n in paths:
            parent[n] = seed_name[paths[n][0]]
        else:  # not reachable from any seed: a group of its own component
            parent[n] = f"{prefix}x-{n}"
    return parent


def groups_hierarchy(world: World, size: int = 5) -> Hierarchy:
    """Places -> rooms -> groups of about ``size`` adjacent rooms -> ... -> universe (the deepest builder)."""
    if len(world.rooms()) <= size:
        return rooms_hierarchy(world)
    pmap, reps = _room_parent_map(world)
    maps = [pmap]
    current = build_hierarchy(world, maps, name="groups", representatives=[reps])
    level = 1
    while current.levels[level].graph.number_of_nodes() > size:
        lv = current.levels[level]
        positions = {n: (world.places[r].x, world.places[r].y) for n, r in lv.representative.items()}
        maps.append(group_nodes(lv.graph, positions, size, prefix=f"g{level + 1}-"))
        level += 1
        current = build_hierarchy(world, maps, name="groups", representatives=[reps])
    return current


def load_hierarchy(world: World, path: str | Path) -> Hierarchy:
    """Load a hierarchy file (``{"format": "elvira-hierarchy", "levels": [...]}``) for ``world``."""
    source = str(path)
    data = read_json(path)
    maps = load_parent_maps(data, source)
    name = data.get("name", Path(path).stem)
    if not isinstance(name, str):
        raise BadInput(f"{source}: 'name' must be a string")
    try:
        return build_hierarchy(world, maps, name=name)
    except BadInput as exc:
        raise BadInput(f"{source}: {exc}") from None


def save_hierarchy(hierarchy: Hierarchy, path: str | Path) -> None:
    """Write a hierarchy file atomically."""
    write_json_atomic(path, hierarchy.to_dict())


def resolve_hierarchy(world: World, spec: str) -> Hierarchy:
    """``flat``, ``rooms``, ``groups`` or the path of a hierarchy file."""
    if spec == "flat":
        return flat_hierarchy(world)
    if spec == "rooms":
        return rooms_hierarchy(world)
    if spec == "groups":
        return groups_hierarchy(world)
    if not Path(spec).exists():
        raise BadInput(f"hierarchy {spec!r} is neither one of {', '.join(BUILDER_NAMES)} nor an existing file")
    return load_hierarchy(world, spec)
