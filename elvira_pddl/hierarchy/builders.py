"""Hierarchy builders: flat, rooms, room groups (several abstract levels), the site (rooms, floors, buildings),
and hierarchy files."""

from __future__ import annotations

import heapq
import math
from pathlib import Path

from elvira_pddl.errors import BadInput
from elvira_pddl.fileio import read_json, write_json_atomic
from elvira_pddl.graphs import Graph
from elvira_pddl.hierarchy.ahgraph import Hierarchy, build_hierarchy, load_parent_maps
from elvira_pddl.memo import PerObjectMemo
from elvira_pddl.world import World

BUILDER_NAMES = ("flat", "rooms", "groups", "site")
#: The site hierarchy's node for everything outdoors (at the floor and building levels).
OUTDOORS = "outdoors"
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


def group_nodes(graph: Graph, positions: dict[str, tuple[float, float]], size: int, prefix: str) -> dict[str, str]:
    """Partition a level's graph into connected groups of about ``size`` nodes.

    Seeds are spread by farthest-point sampling on the graph distance; every node joins its nearest seed
    (a graph Voronoi partition, so each group is connected within its component). Each new seed's search
    stops where it no longer brings a node closer to the seeds (only its own Voronoi cell is explored) and the
    farthest node comes from a heap, so the whole is near-linear in the level's size.
    """
    nodes = sorted(graph.nodes)
    order = {n: i for i, n in enumerate(nodes)}
    count = max(1, math.ceil(len(nodes) / size))
    start = min(nodes, key=lambda n: (positions[n][0] + positions[n][1], n))
    seeds = [start]
    chosen = {start}
    dist: dict[str, float] = {}
    owner: dict[str, str] = {}
    farthest: list[tuple[float, int]] = [(-math.inf, -order[n]) for n in nodes]
    heapq.heapify(farthest)

    def settle(seed: str) -> None:
        heap = [(0.0, order[seed], seed)]
        while heap:
            d, _, u = heapq.heappop(heap)
            if d >= dist.get(u, math.inf):
                continue
            dist[u], owner[u] = d, seed
            heapq.heappush(farthest, (-d, -order[u]))
            for v, data in graph.adj[u].items():
                nd = d + data.get("length", 0.0)
                if nd < dist.get(v, math.inf):
                    heapq.heappush(heap, (nd, order[v], v))

    settle(start)
    while len(seeds) < count:
        while True:  # the farthest node, dropping stale heap entries
            d, neg = farthest[0]
            node = nodes[-neg]
            if -d == dist.get(node, math.inf):
                break
            heapq.heappop(farthest)
        if node in chosen:
            break
        seeds.append(node)
        chosen.add(node)
        settle(node)
    seed_name = {s: f"{prefix}{i}" for i, s in enumerate(seeds)}
    return {n: seed_name[owner[n]] if n in owner else f"{prefix}x-{n}" for n in nodes}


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


def site_parent_maps(world: World) -> list[dict[str, str]]:
    """Parent maps of places -> rooms -> floors -> buildings (outdoor rooms go to ``OUTDOORS`` twice); a level
    with as many nodes as the one below is left out (e.g. the floor level when every building has one floor: the
    rooms' parents are then the buildings)."""
    if all(p.building is None for p in world.places.values()):
        raise BadInput(f"world {world.name!r} has no buildings: the site hierarchy needs places with 'building' "
                       f"and 'floor' (a campus world)")
    taken = {p.building for p in world.places.values()} | {p.room for p in world.places.values()}
    outdoors = OUTDOORS
    while outdoors in taken:
        outdoors += "_"
    rooms = {p.id: p.room for p in world.places.values()}
    floors: dict[str, str] = {}
    buildings: dict[str, str] = {}
    for p in world.places.values():
        if p.room in floors:
            continue
        if p.building is None:
            floors[p.room] = outdoors
            buildings.setdefault(outdoors, outdoors)
        else:
            floor = f"{p.building}-f{p.floor}"
            floors[p.room] = floor
            buildings.setdefault(floor, p.building)
    maps: list[dict[str, str]] = []
    carry: dict[str, str] | None = None  # current top nodes -> nodes of a level that was left out
    size = len(world.places)
    for pmap in (rooms, floors, buildings):
        composed = pmap if carry is None else {n: pmap[up] for n, up in carry.items()}
        above = len(set(composed.values()))
        if above < size:
            maps.append(composed)
            carry, size = None, above
        else:
            carry = composed
    if carry is not None and maps:  # the top levels copied the last one: its nodes take their names
        maps[-1] = {node: carry[parent] for node, parent in maps[-1].items()}
    return maps


def site_hierarchy(world: World) -> Hierarchy:
    """Places -> rooms -> floors -> buildings -> campus, from the places' ``building`` and ``floor`` fields;
    rooms are represented by their room-centre place. ``BadInput`` on a world without buildings."""
    maps = site_parent_maps(world)
    _, reps = _room_parent_map(world)
    return build_hierarchy(world, maps, name="site", representatives=[reps])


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
    """``flat``, ``rooms``, ``groups``, ``site`` or the path of a hierarchy file."""
    if spec == "flat":
        return flat_hierarchy(world)
    if spec == "rooms":
        return rooms_hierarchy(world)
    if spec == "groups":
        return groups_hierarchy(world)
    if spec == "site":
        return site_hierarchy(world)
    if not Path(spec).exists():
        raise BadInput(f"hierarchy {spec!r} is neither one of {', '.join(BUILDER_NAMES)} nor an existing file")
    return load_hierarchy(world, spec)
