"""The paper's worked examples: Fig. 5 individual, recombination eqs. 6-8 with footnotes 3-4, mutation eq. 10."""

from __future__ import annotations

import networkx as nx
import pytest

from elvira_pddl.hierarchy.ga import Individual, decode_hierarchy, mutate_delete, recombine_at
from elvira_pddl.hierarchy.ga.references import contains_reference_to_seed

# The paper's 1-based integer seeds are 0-based here: (1,3) is (0,2), (2) is (1,).
I = Individual.of(("2", "8", "10"), (0, 2), (1,))
H = Individual.of(("3", "13"), (0,))


def test_fig5_individual_builds_the_described_hierarchy(paper_graph: nx.Graph, check_hierarchy) -> None:
    dh = decode_hierarchy(I, paper_graph)
    check_hierarchy(dh, paper_graph)
    assert dh.individual == I
    assert dh.sizes() == [14, 3, 2, 1]
    assert [lv.n_seeded for lv in dh.levels] == [0, 3, 2, 1]
    maps = dh.parent_maps()
    assert {n for n, p in maps[0].items() if p == "c1-2"} == {"10", "11", "12", "13", "14"}
    assert maps[1] == {"c1-0": "c2-0", "c1-1": "c2-0", "c1-2": "c2-1"}
    assert maps[2] == {"c2-0": "c3-0", "c2-1": "c3-0"}
    assert decode_hierarchy(H, paper_graph).sizes() == [14, 2, 1]


def test_footnote4_direct_and_indirect_references(paper_graph: nx.Graph) -> None:
    dh = decode_hierarchy(I, paper_graph)
    assert contains_reference_to_seed(dh, 1, 0, "10")  # direct: seed (3) of c2 is the cluster of 10
    assert contains_reference_to_seed(dh, 2, 0, "10")  # indirect: c3's (2) -> c2's (3) -> c1's 10
    assert contains_reference_to_seed(dh, 2, 1, 2)
    assert contains_reference_to_seed(dh, 1, 0, "2")
    assert not contains_reference_to_seed(dh, 2, 0, "2")
    assert not contains_reference_to_seed(dh, 1, 0, "8")
    assert not contains_reference_to_seed(dh, 0, 0, "10")
    assert not contains_reference_to_seed(dh, 1, 0, "5")  # not a seed


def test_recombination_eqs_6_to_8(paper_graph: nx.Graph, check_hierarchy) -> None:
    h_star, i_star = recombine_at(H, I, chromosome=0, cross_point=1, ground=paper_graph)
    assert h_star == Individual.of(("3", "8", "10"), (0, 2), (1,))
    assert i_star == Individual.of(("2", "13"), (0,))
    assert h_star.paper_notation() == "{(3,8,10),(1,3),(2)}"
    assert i_star.paper_notation() == "{(2,13),(1)}"
    for child in (h_star, i_star):
        check_hierarchy(decode_hierarchy(child, paper_graph), paper_graph)
    # the other argument order gives the same pair, swapped
    assert recombine_at(I, H, 0, 1, paper_graph) == (i_star, h_star)


def test_seeds_missing_in_the_receptor_are_not_considered(paper_graph: nx.Graph) -> None:
    """Footnote 3: crossing c2 after one seed sends i's (3) to h, whose level 1 has only 2 nodes."""
    i_star, h_star = recombine_at(I, H, chromosome=1, cross_point=1, ground=paper_graph)
    assert h_star == H
    assert i_star == Individual.of(("2", "8", "10"), (0,))  # lost (3) and the (2) of c3 that referred to it


def test_upper_chromosome_seeds_are_read_in_the_receptor(paper_graph: nx.Graph) -> None:
    """Crossing c2: integer seeds keep their value, read as nodes of the receptor's level 1; their references
    above follow them, renumbered."""
    i = Individual.of(("2", "8", "10"), (0, 2), (1,))
    h = Individual.of(("3", "7", "12"), (1, 0, 2))
    i_star, h_star = recombine_at(i, h, chromosome=1, cross_point=1, ground=paper_graph)
    # i keeps (0); of h's (0, 2), 0 repeats the kept seed (not considered) and 2 is i's cluster of 10.
    # i's c3 referred to its seed 2, which left for h: i loses c3.
    assert i_star == Individual.of(("2", "8", "10"), (0, 2))
    # h keeps (1) and gets i's 2, read as h's cluster of 12; the c3 reference follows it, renumbered to the
    # level-2 node that seed grows in h (its second one).
    assert h_star == Individual.of(("3", "7", "12"), (1, 2), (1,))


def test_mutation_eq_10(paper_graph: nx.Graph, check_hierarchy) -> None:
    i = Individual.of(("2", "8", "10"), (0, 2), (0,))
    i_star = mutate_delete(i, chromosome=1, position=0, ground=paper_graph)
    assert i_star == Individual.of(("2", "8", "10"), (2,))
    assert i_star.paper_notation() == "{(2,8,10),(3)}"
    check_hierarchy(decode_hierarchy(i_star, paper_graph), paper_graph)


def test_invalid_cross_parameters(paper_graph: nx.Graph) -> None:
    with pytest.raises(ValueError):
        recombine_at(I, H, chromosome=2, cross_point=1, ground=paper_graph)
    with pytest.raises(ValueError):
        recombine_at(I, H, chromosome=0, cross_point=3, ground=paper_graph)
    with pytest.raises(ValueError):
        recombine_at(I, H, chromosome=0, cross_point=0, ground=paper_graph)
