"""Baseline hierarchies the optimizer is measured against: flat, rooms, groups, site (campus worlds only) and
community detection."""

from __future__ import annotations

import networkx as nx

from elvira_pddl.graphs import to_networkx
from elvira_pddl.hierarchy.ahgraph import Hierarchy, build_hierarchy
from elvira_pddl.hierarchy.builders import (
    flat_hierarchy,
    groups_hierarchy,
    resolve_hierarchy,
    rooms_hierarchy,
    site_hierarchy,
)
from elvira_pddl.world import World

BASELINE_NAMES = ("flat", "rooms", "groups", "site", "community")


def community_hierarchy(world: World, seed: int = 0, min_nodes: int = 3) -> Hierarchy:
    """Louvain communities of the place graph, applied again to the graph of communities until it stops
    shrinking or has at most ``min_nodes`` nodes (networkx ``louvain_communities``, deterministic by ``seed``)."""
    maps: list[dict[str, str]] = []
    graph = to_networkx(world.graph())
    level = 1
    while graph.number_of_nodes() > min_nodes:
        communities = nx.community.louvain_communities(graph, seed=seed)
        if len(communities) >= graph.number_of_nodes():
            break
        ordered = sorted((sorted(c) for c in communities), key=lambda c: c[0])
        parent = {n: f"m{level}-{i}" for i, members in enumerate(ordered) for n in members}
        maps.append(parent)
        upper = nx.Graph()
        upper.add_nodes_from(f"m{level}-{i}" for i in range(len(ordered)))  # in order: Louvain's result
        # depends on the node order, and a set's order on the interpreter's string hashing
        upper.add_edges_from((parent[a], parent[b]) for a, b in graph.edges if parent[a] != parent[b])
        graph = upper
        level += 1
    return build_hierarchy(world, maps, name="community")


def baseline_names(world: World) -> tuple[str, ...]:
    """The baselines that apply to ``world``: all of ``BASELINE_NAMES``, ``site`` only on a campus world."""
    campus = any(p.building is not None for p in world.places.values())
    return tuple(n for n in BASELINE_NAMES if campus or n != "site")


def baseline_hierarchy(world: World, name: str, seed: int = 0) -> Hierarchy:
    """The baseline called ``name`` (one of ``BASELINE_NAMES``; ``seed`` is community detection's)."""
    if name == "flat":
        return flat_hierarchy(world)
    if name == "rooms":
        return rooms_hierarchy(world)
    if name == "groups":
        return groups_hierarchy(world)
    if name == "site":
        return site_hierarchy(world)
    if name == "community":
        return community_hierarchy(world, seed)
    raise ValueError(f"unknown baseline {name!r} (baselines: {', '.join(BASELINE_NAMES)})")


def baseline_hierarchies(world: World, seed: int = 0) -> dict[str, Hierarchy]:
    """The baselines that apply to ``world`` (``baseline_names``), by name."""
    return {name: baseline_hierarchy(world, name, seed) for name in baseline_names(world)}


def resolve_any_hierarchy(world: World, spec: str, seed: int = 0) -> Hierarchy:
    """``flat``, ``rooms``, ``groups``, ``site``, ``community`` (``seed``: community detection's) or a
    hierarchy file."""
    if spec == "community":
        return community_hierarchy(world, seed)
    return resolve_hierarchy(world, spec)
