"""The Individual: immutability, key, JSON, paper notation."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from elvira_pddl.hierarchy.ga import Individual


def test_individual_is_immutable_and_hashable() -> None:
    ind = Individual.of(["2", "8", "10"], [np.int64(0), 2], [1])
    assert ind.chromosomes == (("2", "8", "10"), (0, 2), (1,))
    assert type(ind[1][0]) is int
    assert len(ind) == 3 and ind.n_seeds == 6 and list(ind)[2] == (1,)
    with pytest.raises(dataclasses.FrozenInstanceError):
        ind.chromosomes = ()  # type: ignore[misc]
    assert {ind.key(): 1}[Individual.of(("2", "8", "10"), (0, 2), (1,)).key()] == 1
    assert Individual().key() == ()


def test_upper_seeds_must_be_integers() -> None:
    with pytest.raises(TypeError):
        Individual.of(("a",), ("b",))
    with pytest.raises(TypeError):
        Individual.of(("a",), (True,))


def test_json_round_trip() -> None:
    ind = Individual.of(("2", "8", "10"), (0, 2), (1,))
    assert ind.to_json() == '[["2","8","10"],[0,2],[1]]'
    assert Individual.from_json(ind.to_json()) == ind
    assert Individual.from_obj(ind.to_obj()) == ind
    assert Individual.from_json("[]") == Individual()
    with pytest.raises(ValueError):
        Individual.from_json('["ab"]')


def test_paper_notation_is_one_based() -> None:
    assert Individual.of(("2", "8", "10"), (0, 2), (1,)).paper_notation() == "{(2,8,10),(1,3),(2)}"
