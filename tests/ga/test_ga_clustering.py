"""Fig. 4 clustering: a hand example, contested nodes, equivalence with a literal transcription, speed."""

from __future__ import annotations

import statistics
import time

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from elvira_pddl.hierarchy.ga import IndexedGraph, cluster
from elvira_pddl.hierarchy.ga.clustering import cluster_indices


def hand_graph() -> nx.Graph:
    #  a - b - c - d - e      i (isolated)     j - k (no seed)
    #  |           |
    #  f - g       h
    g = nx.Graph([("a", "b"), ("b", "c"), ("c", "d"), ("d", "e"), ("a", "f"), ("f", "g"), ("d", "h"), ("j", "k")])
    g.add_node("i")
    return g


def test_hand_example_exact_clusters() -> None:
    cl = cluster(hand_graph(), ["c", "a"])
    # round 1: c takes b, d; a takes f (b is already c's). round 2: c takes e, h; a takes g. Then nothing grows;
    # the unreached i, j, k become unitary clusters in sorted order.
    assert cl.clusters == [["c", "b", "d", "e", "h"], ["a", "f", "g"], ["i"], ["j"], ["k"]]
    assert cl.n_seeded == 2
    assert cl.unitary == [["i"], ["j"], ["k"]]
    assert cl.assignment == {"a": 1, "b": 0, "c": 0, "d": 0, "e": 0, "f": 1, "g": 1, "h": 0, "i": 2, "j": 3, "k": 4}


def test_contested_node_goes_to_the_earlier_seed() -> None:
    path = nx.path_graph(["x1", "x2", "x3", "x4", "x5"])
    assert cluster(path, ["x1", "x5"]).clusters == [["x1", "x2", "x3"], ["x5", "x4"]]
    assert cluster(path, ["x5", "x1"]).clusters == [["x5", "x4", "x3"], ["x1", "x2"]]


def test_growth_is_one_hop_per_round_not_greedy() -> None:
    # s1's long arm must not run ahead of s2: after 2 rounds s2 has taken t.
    g = nx.Graph([("s1", "a1"), ("a1", "a2"), ("a2", "a3"), ("a3", "t"), ("s2", "b1"), ("b1", "t")])
    assert cluster(g, ["s1", "s2"]).assignment["t"] == 1


def test_bad_seeds_are_rejected() -> None:
    with pytest.raises(ValueError):
        cluster(hand_graph(), ["a", "zz"])
    with pytest.raises(ValueError):
        cluster(hand_graph(), ["a", "a"])
    with pytest.raises(ValueError):
        IndexedGraph.from_graph(nx.DiGraph([("a", "b")]))


def literal_fig4(g: nx.Graph, seeds: list) -> list[list]:
    """Fig. 4 transcribed as written (ConnectedNodes of the whole cluster each round), plus unitary clusters."""
    clusters = [[s] for s in seeds]
    clustered = set(seeds)
    grew = True
    while len(clustered) < g.number_of_nodes() and grew:
        grew = False
        for c in clusters:
            out = [v for u in list(c) for v in sorted(g.adj[u])]
            for v in out:
                if v not in clustered:
                    c.append(v)
                    clustered.add(v)
                    grew = True
    return clusters + [[v] for v in sorted(g.nodes) if v not in clustered]


@settings(max_examples=120, deadline=None)
@given(n=st.integers(1, 40), p=st.floats(0.02, 0.4), seed=st.integers(0, 2**31), k=st.integers(1, 8))
def test_matches_literal_transcription(n: int, p: float, seed: int, k: int) -> None:
    g = nx.relabel_nodes(nx.gnp_random_graph(n, p, seed=seed), lambda v: f"n{v:02d}")
    rng = np.random.default_rng(seed)
    seeds = [f"n{int(v):02d}" for v in rng.choice(n, size=min(k, n), replace=False)]
    cl = cluster(g, seeds)
    assert cl.clusters == literal_fig4(g, seeds)
    for c in cl.clusters:
        assert nx.is_connected(g.subgraph(c))


def test_speed_1500_nodes_200_seeds() -> None:
    grid = nx.grid_2d_graph(30, 50)
    ig = IndexedGraph.from_graph(nx.relabel_nodes(grid, {v: f"p{v[0]}-{v[1]}" for v in grid}))
    seeds = [int(j) for j in np.random.default_rng(0).choice(len(ig), 200, replace=False)]
    times = []
    for _ in range(15):
        t = time.perf_counter()
        cluster_indices(ig.adj, seeds)
        times.append(time.perf_counter() - t)
    assert statistics.median(times) < 0.010  # measured about 0.3 ms; generous for shared CPUs
