"""Edge cases of the operators: empty individuals, full chromosomes, the new-level extension, bad arguments."""

from __future__ import annotations

from collections import Counter

import networkx as nx
import numpy as np
import pytest

from elvira_pddl.hierarchy.ga import (
    Individual,
    add_level,
    decode_hierarchy,
    mutate,
    mutate_add,
    mutate_delete,
    recombine,
)


def test_empty_individual_grows_a_first_chromosome(paper_graph: nx.Graph) -> None:
    child = mutate(Individual(), np.random.default_rng(0), paper_graph, add_prob=0.0)
    assert len(child) == 1 and len(child[0]) == 1 and child[0][0] in paper_graph


def test_add_on_a_full_level_becomes_a_delete() -> None:
    g = nx.path_graph(["a", "b", "c"])
    full = Individual.of(("a", "b", "c"))
    assert decode_hierarchy(full, g).sizes() == [3, 3, 1]  # no reduction is allowed
    child = mutate(full, np.random.default_rng(0), g, add_prob=1.0)
    assert len(child[0]) == 2


def test_mutation_type_frequencies(paper_graph: nx.Graph) -> None:
    rng = np.random.default_rng(5)
    start = Individual.of(("2", "8", "10"), (0, 2), (1,))
    kinds = Counter(
        "add" if (child := mutate(start, rng, paper_graph)).n_seeds > start.n_seeds else "delete" for _ in range(400)
    )
    assert 160 < kinds["add"] < 240 and kinds["add"] + kinds["delete"] == 400
    assert child != start


def test_mutate_add_and_delete_validation(paper_graph: nx.Graph) -> None:
    i = Individual.of(("2", "8", "10"), (0, 2), (1,))
    with pytest.raises(ValueError):
        mutate_add(i, 0, "8", paper_graph)  # already a seed
    with pytest.raises(ValueError):
        mutate_add(i, 1, 7, paper_graph)  # level 1 has 3 nodes
    with pytest.raises(ValueError):
        mutate_add(i, 1, "x", paper_graph)
    with pytest.raises(ValueError):
        mutate_add(i, 4, 0, paper_graph)
    with pytest.raises(ValueError):
        mutate_delete(i, 2, 1, paper_graph)
    assert mutate_add(i, 1, 1, paper_graph) == Individual.of(("2", "8", "10"), (0, 2, 1), (1,))
    assert mutate_add(i, 3, 0, paper_graph) == Individual.of(("2", "8", "10"), (0, 2), (1,), (0,))


def test_adding_a_seed_keeps_references_to_the_same_nodes() -> None:
    """A new ground seed renumbers the unitary clusters of level 1; c2's seed follows its node."""
    g = nx.Graph([("a0", "a1"), ("a1", "a2"), ("b0", "b1")])
    i = Individual.of(("a1",), (1,))  # level 1: cluster of a1, then the unitary b0 (index 1) and b1
    assert decode_hierarchy(i, g).parent_maps()[1]["c1-1"] == "c2-0"
    child = mutate_add(i, 0, "a0", g)  # level 1: a1's, a0's, then b0 (now index 2) and b1
    assert child == Individual.of(("a1", "a0"), (2,))
    assert mutate_add(i, 0, "b1", g) == Individual.of(("a1", "b1"))  # b0 is absorbed: the reference is lost


def test_new_level_extension(paper_graph: nx.Graph) -> None:
    i = Individual.of(("1", "4", "7", "10", "13"),)
    child = mutate(i, np.random.default_rng(0), paper_graph, new_level_prob=1.0)
    assert child[0] == i[0] and len(child) == 2 and 2 <= len(child[1]) <= 3  # about half of 5 nodes
    small = Individual.of(("2", "8"),)  # top level of 2 nodes: a regular mutation instead
    assert len(mutate(small, np.random.default_rng(0), paper_graph, new_level_prob=1.0)) == 1
    assert add_level(Individual(), ["3", "zz"], paper_graph) == Individual.of(("3",))
    assert add_level(i, [4, 4, 0], paper_graph) == Individual.of(i[0], (4, 0))


def test_recombination_choices_are_random(paper_graph: nx.Graph) -> None:
    i = Individual.of(("2", "8", "10"), (0, 2), (1,))
    h = Individual.of(("3", "13"), (0,))
    rng = np.random.default_rng(0)
    outcomes = Counter(recombine(i, h, rng, paper_graph) for _ in range(200))
    assert len(outcomes) >= 2
    assert (Individual.of(("2", "13"), (0,)), Individual.of(("3", "8", "10"), (0, 2), (1,))) in outcomes
    assert recombine(Individual(), h, rng, paper_graph) == (Individual(), h)
    assert recombine(Individual.of(("zz",)), h, rng, paper_graph) == (Individual(), h)
