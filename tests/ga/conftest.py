"""Shared fixtures of the GA tests: the AH-graph invariant checker and the paper's example graph."""

from __future__ import annotations

from collections.abc import Callable
from typing import cast

import networkx as nx
import pytest

from elvira_pddl.hierarchy.ga import UNIVERSE, DecodedHierarchy


def check_ah_graph(dh: DecodedHierarchy, ground: nx.Graph) -> None:
    """Assert the AH-graph invariants of a decoded hierarchy and that its individual is canonical."""
    maps = dh.parent_maps()
    assert dh.depth == len(maps) + 1
    assert set(dh.names(0)) == set(ground.nodes)
    top = dh.names(dh.depth - 1)
    assert len(top) == 1
    for q, pmap in enumerate(maps):
        below, above = dh.names(q), dh.names(q + 1)
        assert set(pmap) == set(below), "every node has exactly one parent"
        assert set(pmap.values()) == set(above), "every parent has a child"
        graph = dh.graph(q)
        assert set(graph.nodes) == set(below)
        children: dict = {}
        for node, parent in pmap.items():
            children.setdefault(parent, []).append(node)
        if above != [UNIVERSE]:
            for kids in children.values():
                assert nx.is_connected(graph.subgraph(kids)), "clusters are connected"
        expected = {frozenset((pmap[u], pmap[v])) for u, v in graph.edges if pmap[u] != pmap[v]}
        assert {frozenset(e) for e in dh.graph(q + 1).edges} == expected, "upper edges come from children's"
    sizes = dh.sizes()
    for q, chromosome in enumerate(dh.individual):
        assert chromosome, "no empty chromosome"
        assert len(set(chromosome)) == len(chromosome), "no repeated seed"
        if q == 0:
            assert all(s in ground for s in chromosome)
        else:
            assert all(0 <= cast(int, s) < sizes[q] for s in chromosome)


@pytest.fixture(scope="session")
def check_hierarchy() -> Callable[[DecodedHierarchy, nx.Graph], None]:
    return check_ah_graph


@pytest.fixture(scope="session")
def paper_graph() -> nx.Graph:
    """A 14-place ground graph standing for Fig. 5 (whose drawing is not in the text): three rooms in a row,
    {1..5}, {6..9}, {10..14}, chosen so that i = {(2,8,10),(1,3),(2)} builds 3, 2, 1 nodes above the ground and
    h = {(3,13),(1)} builds 2, 1, as the text describes."""
    g = nx.Graph()
    g.add_edges_from([("1", "2"), ("2", "3"), ("3", "4"), ("4", "5"), ("1", "3"),
                      ("5", "6"), ("6", "7"), ("7", "8"), ("8", "9"), ("6", "8"),
                      ("9", "10"), ("10", "11"), ("11", "12"), ("12", "13"), ("13", "14"), ("11", "13")])
    return g
