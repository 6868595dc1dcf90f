"""Roulette wheel and tournament selection statistics and edge cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from elvira_pddl.hierarchy.ga.selection import (
    fitness,
    roulette_probabilities,
    roulette_select,
    tournament_select,
)


def test_roulette_is_proportional_to_inverse_cost() -> None:
    costs = [1.0, 2.0, 4.0]
    assert np.allclose(roulette_probabilities(costs), [4 / 7, 2 / 7, 1 / 7])
    picks = roulette_select(costs, 7000, np.random.default_rng(3))
    freq = np.bincount(picks, minlength=3) / len(picks)
    assert freq[0] > freq[1] > freq[2]
    assert np.allclose(freq, [4 / 7, 2 / 7, 1 / 7], atol=0.02)


def test_failed_and_perfect_costs() -> None:
    assert list(fitness([math.inf, math.nan, 0.0, 2.0])) == [0.0, 0.0, math.inf, 0.5]
    assert list(roulette_probabilities([math.inf, 3.0])) == [0.0, 1.0]
    assert list(roulette_probabilities([0.0, 3.0, 0.0])) == [0.5, 0.0, 0.5]
    assert list(roulette_probabilities([math.inf, math.nan])) == [0.5, 0.5]
    assert set(roulette_select([math.inf, 5.0, math.inf], 50, np.random.default_rng(0))) == {1}
    with pytest.raises(ValueError):
        fitness([-1.0])
    with pytest.raises(ValueError):
        roulette_probabilities([])


def test_tournament_prefers_lower_cost() -> None:
    costs = [5.0, 1.0, 3.0, math.nan]
    picks = tournament_select(costs, 4000, np.random.default_rng(1), k=2)
    freq = np.bincount(picks, minlength=4) / len(picks)
    assert freq[1] > freq[2] > freq[0] > freq[3]
    assert np.isclose(freq[1], 0.5, atol=0.03)  # the best wins every tournament it enters: 3/6 pairs
    assert freq[3] == 0.0
    assert tournament_select(costs, 10, np.random.default_rng(1), k=10) == [1] * 10
    with pytest.raises(ValueError):
        tournament_select(costs, 1, np.random.default_rng(1), k=0)
    with pytest.raises(ValueError):
        tournament_select([], 1, np.random.default_rng(1))
