"""Random initial individuals and individuals encoding a given partition (rooms)."""

from __future__ import annotations

from collections import Counter

import networkx as nx
import numpy as np
import pytest

from elvira_pddl.hierarchy.ga import (
    Individual,
    decode,
    decode_hierarchy,
    individual_from_parent_maps,
    individual_from_partition,
    initial_population,
    random_individual,
)


def named_grid(w: int, h: int) -> nx.Graph:
    g = nx.grid_2d_graph(w, h)
    return nx.relabel_nodes(g, {v: f"p{v[0]:02d}-{v[1]:02d}" for v in g})


def xy(node: str) -> tuple[int, int]:
    a, b = node[1:].split("-")
    return int(a), int(b)


def rooms_graph() -> tuple[nx.Graph, dict[str, str]]:
    """Six rooms of 3x3 places in a row, each joined to the next by one door edge."""
    g = nx.Graph()
    room = {}
    for r in range(6):
        cell = nx.relabel_nodes(nx.grid_2d_graph(3, 3), {v: f"r{r}-{v[0]}{v[1]}" for v in nx.grid_2d_graph(3, 3)})
        g.update(cell)
        room.update({v: f"room{r}" for v in cell})
        if r:
            g.add_edge(f"r{r - 1}-21", f"r{r}-01")
    return g, room


def clusters_of(pmap: dict) -> set[frozenset]:
    out: dict = {}
    for node, parent in pmap.items():
        out.setdefault(parent, set()).add(node)
    return {frozenset(v) for v in out.values()}


def majority_agreement(pmap: dict, blocks: dict) -> float:
    votes: dict = {}
    for node, parent in pmap.items():
        votes.setdefault(parent, Counter())[blocks[node]] += 1
    winner = {p: c.most_common(1)[0][0] for p, c in votes.items()}
    return sum(winner[pmap[n]] == blocks[n] for n in pmap) / len(pmap)


def test_random_individual_levels_and_ratios(check_hierarchy) -> None:
    g = named_grid(20, 20)
    rng = np.random.default_rng(0)
    depths = set()
    for _ in range(40):
        ind = random_individual(g, rng, max_levels=4)
        dh = decode_hierarchy(ind, g)
        check_hierarchy(dh, g)
        assert 1 <= len(ind) <= 3
        depths.add(len(ind))
        sizes = dh.sizes()
        for q, chromosome in enumerate(ind):
            assert max(1, round(sizes[q] / 8)) <= len(chromosome) <= max(1, round(sizes[q] / 2))
    assert depths == {1, 2, 3}
    assert random_individual(g, np.random.default_rng(7)) == random_individual(g, np.random.default_rng(7))
    with pytest.raises(ValueError):
        random_individual(g, rng, max_levels=1)


def test_single_node_ground_stops_early() -> None:
    g = nx.Graph()
    g.add_node("only")
    assert random_individual(g, np.random.default_rng(0), max_levels=5) == Individual()
    assert decode(Individual(), g) == []
    with pytest.raises(ValueError):
        decode(Individual(), nx.Graph())


def test_initial_population_injects_repaired_individuals() -> None:
    g = named_grid(6, 6)
    given = Individual.of(("p00-00", "nowhere", "p00-00"), ())
    pop = initial_population(g, np.random.default_rng(0), 5, include=[given])
    assert len(pop) == 5
    assert pop[0] == Individual.of(("p00-00",))


def test_rooms_partition_is_reproduced_exactly(check_hierarchy) -> None:
    g, room = rooms_graph()
    ind = individual_from_partition(g, room)
    dh = decode_hierarchy(ind, g)
    check_hierarchy(dh, g)
    assert len(ind) == 1 and len(ind[0]) == 6
    assert all(str(seed).endswith("-11") for seed in ind[0])  # each room's centre place
    assert clusters_of(dh.parent_maps()[0]) == clusters_of(room)


@pytest.mark.parametrize("block", [3, 4, 5, 10])
def test_grid_blocks_are_reproduced(block: int) -> None:
    g = named_grid(20, 20)
    blocks = {n: (xy(n)[0] // block, xy(n)[1] // block) for n in g}
    pmap = decode(individual_from_partition(g, blocks), g)[0]
    assert clusters_of(pmap) == clusters_of(blocks)


def test_large_blocks_use_the_estimated_centre() -> None:
    g = named_grid(20, 20)  # two blocks of 200 places, above the exact-eccentricity limit
    halves = {n: xy(n)[0] // 10 for n in g}
    assert clusters_of(decode(individual_from_partition(g, halves), g)[0]) == clusters_of(halves)
    assert majority_agreement(decode(individual_from_partition(g, halves, candidates=1), g)[0], halves) >= 0.9


def test_multi_level_parent_maps(check_hierarchy) -> None:
    g, room = rooms_graph()
    wing = {f"room{r}": f"wing{r // 3}" for r in range(6)}
    ind = individual_from_parent_maps(g, [room, wing, {"wing0": "universe", "wing1": "universe"}])
    dh = decode_hierarchy(ind, g)
    check_hierarchy(dh, g)
    assert dh.sizes() == [54, 6, 2, 1]
    maps = dh.parent_maps()
    assert clusters_of(maps[0]) == clusters_of(room)
    ground_wing = {n: maps[1][maps[0][n]] for n in g}
    assert clusters_of(ground_wing) == clusters_of({n: wing[room[n]] for n in g})


def test_decoded_hierarchies_are_approximately_recovered() -> None:
    g = named_grid(12, 12)
    for seed in range(3):
        maps = decode(random_individual(g, np.random.default_rng(seed), max_levels=4), g)
        back = decode(individual_from_parent_maps(g, maps), g)
        assert len(back) == len(maps)
        assert majority_agreement(back[0], maps[0]) >= 0.85


def test_partition_must_cover_the_ground() -> None:
    g, room = rooms_graph()
    del room["r0-00"]
    with pytest.raises(ValueError, match="r0-00"):
        individual_from_partition(g, room)
