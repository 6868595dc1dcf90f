"""Property tests: on random connected and disconnected graphs, decoded hierarchies of random, raw and
operated-on individuals keep the AH-graph invariants, and the operators move references as specified."""

from __future__ import annotations

import networkx as nx
import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from elvira_pddl.hierarchy.ga import (
    IndexedGraph,
    Individual,
    decode,
    decode_hierarchy,
    mutate,
    random_individual,
    recombine,
    recombine_at,
    repair,
)
from elvira_pddl.hierarchy.ga.clustering import Adjacency, cluster_indices, seed_owners
from elvira_pddl.hierarchy.ga.operators import mutate_add, mutate_delete
from elvira_pddl.hierarchy.ga.references import to_anchor_form

SETTINGS = settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _named(g: nx.Graph) -> nx.Graph:
    return nx.relabel_nodes(g, {v: f"n{k}" for k, v in enumerate(sorted(g.nodes))})


@st.composite
def graphs(draw: st.DrawFn) -> nx.Graph:
    n = draw(st.integers(5, 60))
    seed = draw(st.integers(0, 2**31))
    kind = draw(st.sampled_from(["tree", "watts", "grid", "gnp", "components"]))
    if kind == "tree":
        g = nx.random_labeled_tree(n, seed=seed)
    elif kind == "watts":
        g = nx.connected_watts_strogatz_graph(n, 4, 0.3, seed=seed)
    elif kind == "grid":
        g = nx.grid_2d_graph(max(1, n // 6), 6)
    elif kind == "gnp":  # often disconnected, with isolated nodes
        g = nx.gnp_random_graph(n, draw(st.floats(0.01, 0.15)), seed=seed)
    else:
        parts = [nx.random_labeled_tree(max(1, n // 4), seed=seed + j) for j in range(3)]
        g = nx.disjoint_union_all([*parts, nx.empty_graph(draw(st.integers(0, 4)))])
    return _named(g)


@st.composite
def raw_individuals(draw: st.DrawFn, g: nx.Graph) -> Individual:
    """Chromosomes with valid, unknown, repeated and out-of-range seeds, and empty chromosomes."""
    names = sorted(g.nodes)
    first = draw(st.lists(st.sampled_from([*names, "zz", "n999"]), max_size=12))
    upper = draw(st.lists(st.lists(st.integers(-2, 30), max_size=8), max_size=4))
    return Individual((tuple(first), *map(tuple, upper)))


@SETTINGS
@given(data=st.data())
def test_random_individuals_decode_to_valid_ah_graphs(data: st.DataObject, check_hierarchy) -> None:
    g = data.draw(graphs())
    rng = np.random.default_rng(data.draw(st.integers(0, 2**31)))
    ind = random_individual(g, rng, max_levels=data.draw(st.integers(2, 6)))
    dh = decode_hierarchy(ind, g)
    check_hierarchy(dh, g)
    assert dh.individual == ind
    assert len(ind) <= 5


@SETTINGS
@given(data=st.data())
def test_repair_is_canonical_and_keeps_the_hierarchy(data: st.DataObject, check_hierarchy) -> None:
    g = data.draw(graphs())
    raw = data.draw(raw_individuals(g))
    fixed = repair(raw, g)
    check_hierarchy(decode_hierarchy(fixed, g), g)
    assert repair(fixed, g) == fixed
    assert decode(raw, g) == decode(fixed, g)


@SETTINGS
@given(data=st.data())
def test_operator_sequences_keep_invariants(data: st.DataObject, check_hierarchy) -> None:
    g = data.draw(graphs())
    ig = IndexedGraph.from_graph(g)
    rng = np.random.default_rng(data.draw(st.integers(0, 2**31)))
    pool = [random_individual(ig, rng), random_individual(ig, rng), repair(data.draw(raw_individuals(g)), ig)]
    ops = data.draw(st.lists(st.sampled_from(["mutate", "grow", "recombine", "repair"]), min_size=1, max_size=10))
    for op in ops:
        a, b = (int(x) for x in rng.choice(len(pool), size=2, replace=False))
        if op == "mutate":
            pool[a] = mutate(pool[a], rng, ig)
        elif op == "grow":
            pool[a] = mutate(pool[a], rng, ig, new_level_prob=0.7)
        elif op == "recombine":
            pool[a], pool[b] = recombine(pool[a], pool[b], rng, ig)
        else:
            pool[a] = repair(pool[a], ig)
        for ind in pool:
            dh = decode_hierarchy(ind, ig)
            check_hierarchy(dh, g)
            assert dh.individual == ind, "operators return repaired individuals"


@SETTINGS
@given(data=st.data())
def test_exchanged_seeds_carry_their_sub_hierarchy(data: st.DataObject) -> None:
    """Crossing the ground chromosome: a seed moving from i to h takes its direct reference chain along (every
    chromosome of h* up to the chain's length refers to it), and i* keeps no reference to it."""
    g = data.draw(graphs())
    ig = IndexedGraph.from_graph(g)
    rng = np.random.default_rng(data.draw(st.integers(0, 2**31)))
    i, h = random_individual(ig, rng, max_levels=6), random_individual(ig, rng, max_levels=6)
    if not (i and h):
        return
    s = data.draw(st.integers(1, min(len(i[0]), len(h[0]))))
    i_star, h_star = recombine_at(i, h, 0, s, ig)
    fi, fi_star, fh_star = (to_anchor_form(decode_hierarchy(x, ig)) for x in (i, i_star, h_star))
    for seed in i[0][s:]:
        if seed in h[0]:
            continue
        chain = 0
        while chain < len(fi) and seed in fi[chain]:
            chain += 1
        assert all(seed in fh_star[k] for k in range(chain))
        assert not any(seed in fi_star[k] for k in range(len(fi_star)))


@SETTINGS
@given(data=st.data())
def test_mutations_keep_other_references(data: st.DataObject) -> None:
    """Deleting a seed removes every reference to it and nothing else; adding one changes no reference but may
    invalidate some; no other node is ever referenced."""
    g = data.draw(graphs())
    ig = IndexedGraph.from_graph(g)
    rng = np.random.default_rng(data.draw(st.integers(0, 2**31)))
    ind = random_individual(ig, rng, max_levels=6)
    if not ind:
        return
    c = data.draw(st.integers(0, len(ind) - 1))
    before = to_anchor_form(decode_hierarchy(ind, ig))
    position = data.draw(st.integers(0, len(ind[c]) - 1))
    gone = before[c][position]
    after = to_anchor_form(decode_hierarchy(mutate_delete(ind, c, position, ig), ig))
    assert after[:c] == before[:c]
    above_before = {a for chromosome in before[c + 1:] for a in chromosome}
    above_after = {a for chromosome in after[c:] for a in chromosome}
    assert gone not in above_after
    assert above_after <= above_before | set(before[c])
    if len(before[c]) > 1:
        assert after[c] == [a for a in before[c] if a != gone]
    free = [v for v in (sorted(g.nodes) if c == 0 else range(decode_hierarchy(ind, ig).sizes()[c]))
            if v not in ind[c]]
    if free:
        added = mutate_add(ind, c, free[int(rng.integers(len(free)))], ig)
        grown = to_anchor_form(decode_hierarchy(added, ig))
        assert grown[:c] == before[:c]
        assert grown[c][:-1] == before[c]
        assert {a for ch in grown[c + 1:] for a in ch} <= above_before


@SETTINGS
@given(data=st.data())
def test_seed_owners_is_fig4_ownership(data: st.DataObject) -> None:
    """The vectorised ownership equals the plain clustering's on random graphs and seed lists (ties across
    clusters in a round go to the earlier seed; nodes no seed reaches are -1 there, unitary clusters here)."""
    ig = IndexedGraph.from_graph(data.draw(graphs()))
    seeds = data.draw(st.lists(st.integers(0, len(ig) - 1), min_size=1, max_size=len(ig), unique=True))
    _, owner = cluster_indices(ig.adj, seeds)
    expected = [o if o < len(seeds) else -1 for o in owner]
    assert seed_owners(Adjacency.of(ig.adj), seeds).tolist() == expected
