"""``graphs.Graph`` against networkx: the same nodes, edges, neighbour orders, components and distances after any
sequence of the operations it offers, a conversion that keeps the orders, and the world's place graph as
networkx built it."""

from __future__ import annotations

import math
from pathlib import Path

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from elvira_pddl.graphs import (
    Graph,
    connected_components,
    is_connected,
    node_connected_component,
    shortest_path_lengths,
    to_networkx,
)
from elvira_pddl.hierarchy.ahgraph import mean
from elvira_pddl.world import load_world

ROOT = Path(__file__).resolve().parents[1]
NAMES = [f"n{i}" for i in range(9)]
node = st.sampled_from(NAMES)
length = st.one_of(st.integers(0, 5), st.floats(0, 10, allow_nan=False).map(lambda x: round(x, 2)))
operation = st.one_of(
    st.tuples(st.just("node"), node, length),
    st.tuples(st.just("edge"), node, node, length),
    st.tuples(st.just("remove_edge"), st.integers(0, 50)),
    st.tuples(st.just("remove_node"), node),
    st.tuples(st.just("copy")),
)


def apply(ops: list[tuple], ours: Graph, theirs: nx.Graph) -> tuple[Graph, nx.Graph]:
    for op in ops:
        if op[0] == "node":
            ours.add_node(op[1], x=op[2])
            theirs.add_node(op[1], x=op[2])
        elif op[0] == "edge":
            ours.add_edge(op[1], op[2], length=op[3])
            theirs.add_edge(op[1], op[2], length=op[3])
        elif op[0] == "remove_edge" and theirs.number_of_edges():
            u, v = list(theirs.edges)[op[1] % theirs.number_of_edges()]
            ours.remove_edge(v, u) if op[1] % 2 else ours.remove_edge(u, v)
            theirs.remove_edge(u, v)
        elif op[0] == "remove_node" and op[1] in theirs:
            ours.remove_node(op[1])
            theirs.remove_node(op[1])
        elif op[0] == "copy":
            ours, theirs = ours.copy(), theirs.copy()
    return ours, theirs


def assert_same(ours: Graph, theirs: nx.Graph) -> None:
    assert list(ours.nodes) == list(theirs.nodes)
    assert [ours.nodes[n] for n in ours.nodes] == [theirs.nodes[n] for n in theirs.nodes]
    assert list(ours.edges) == list(theirs.edges)
    assert list(ours.edges.data()) == list(theirs.edges(data=True))
    assert {n: list(ours.adj[n].items()) for n in ours} == {n: list(theirs.adj[n].items()) for n in theirs}
    assert len(ours) == len(theirs) and ours.number_of_nodes() == theirs.number_of_nodes()
    assert ours.number_of_edges() == theirs.number_of_edges() == len(ours.edges)
    for n in theirs:
        assert ours.degree(n) == theirs.degree(n)
        assert list(ours.neighbors(n)) == list(theirs.neighbors(n))
        for m in NAMES:
            assert ours.has_edge(n, m) == theirs.has_edge(n, m)
            assert ((n, m) in ours.edges) == theirs.has_edge(n, m)


@settings(max_examples=300, deadline=None)
@given(st.lists(operation, max_size=40))
def test_every_operation_keeps_networkx_orders(ops: list[tuple]) -> None:
    ours, theirs = apply(ops, Graph(), nx.Graph())
    assert_same(ours, theirs)
    back = to_networkx(ours)
    assert list(back.nodes(data=True)) == list(theirs.nodes(data=True))
    assert {n: list(back.adj[n].items()) for n in back} == {n: list(theirs.adj[n].items()) for n in theirs}
    assert list(back.edges(data=True)) == list(theirs.edges(data=True))


@settings(max_examples=200, deadline=None)
@given(st.lists(operation, max_size=40), st.sets(node))
def test_components_distances_and_subgraphs_are_networkx_ones(ops: list[tuple], keep: set[str]) -> None:
    ours, theirs = apply(ops, Graph(), nx.Graph())
    assert list(connected_components(ours)) == list(nx.connected_components(theirs))
    if len(theirs):
        assert is_connected(ours) == nx.is_connected(theirs)
    else:
        with pytest.raises(ValueError):
            is_connected(ours)
    for n in theirs:
        assert node_connected_component(ours, n) == nx.node_connected_component(theirs, n)
        expected = nx.single_source_dijkstra_path_length(theirs, n, weight="length")
        assert list(shortest_path_lengths(ours, n).items()) == list(expected.items())
    sub = ours.subgraph(keep)
    assert set(sub.nodes) == set(theirs.subgraph(keep).nodes)
    assert {frozenset(e) for e in sub.edges} == {frozenset(e) for e in theirs.subgraph(keep).edges}
    assert list(sub.nodes) == [n for n in ours.nodes if n in keep]


def test_missing_nodes_and_edges_are_key_errors() -> None:
    g = Graph()
    g.add_edge("a", "b", length=1.0)
    with pytest.raises(KeyError):
        g.remove_edge("a", "c")
    with pytest.raises(KeyError):
        g.remove_node("c")
    with pytest.raises(KeyError):
        shortest_path_lengths(g, "c")
    assert not g.has_edge("c", "a") and "c" not in g and ("a", "c") not in g.edges


@pytest.mark.parametrize("world", ["elvira-end.json", "elvira-xl.json", "tiny.json"])
def test_a_world_graph_is_the_one_networkx_built(world: str) -> None:
    w = load_world(ROOT / "problems" / world)
    old = nx.Graph()
    old.add_nodes_from((p.id, {"x": p.x, "y": p.y, "room": p.room, "kind": p.kind}) for p in w.places.values())
    old.add_edges_from((c.a, c.b, {"length": c.length}) for c in w.connections)
    graph = w.graph()
    assert list(graph.nodes) == list(old.nodes)
    assert all(graph.nodes[n] == old.nodes[n] for n in old)
    assert list(graph.edges.data()) == list(old.edges(data=True))
    assert all(list(graph.adj[n]) == list(old.adj[n]) for n in old)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.floats(-1e7, 1e7, allow_nan=False), min_size=1, max_size=600))
def test_the_centroid_mean_is_numpy_mean_to_the_last_bit(values: list[float]) -> None:
    assert mean(values) == float(np.array(values).mean())


def test_the_centroid_mean_on_long_inputs() -> None:
    rng = np.random.default_rng(3)
    for n in (127, 128, 129, 1000, 4099, 20011):
        values = [float(v) for v in rng.uniform(-500, 500, n)]
        assert mean(values) == float(np.array(values).mean())
        assert math.isclose(mean(values), math.fsum(values) / n, rel_tol=1e-9, abs_tol=1e-9)


def test_a_pickled_graph_keeps_its_orders() -> None:
    """Worlds travel to evaluation processes pickled, their place graph with them."""
    import pickle

    w = load_world(ROOT / "problems" / "elvira-end.json")
    g = w.graph()
    g.remove_edge(*next(iter(g.edges)))
    again = pickle.loads(pickle.dumps(w)).graph()
    assert again is not g and list(again.edges.data()) == list(g.edges.data())
    assert all(list(again.adj[n]) == list(g.adj[n]) for n in g)
    assert list(to_networkx(again).edges) == list(to_networkx(g).edges)
    again.add_edge("r0-c", "r1-c", length=1.0)
    assert again.has_edge("r1-c", "r0-c") and not g.has_edge("r1-c", "r0-c")
