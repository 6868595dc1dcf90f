"""Parent selection: roulette wheel on fitness = 1/cost (section IV-D, eq. 11), or tournament.

Costs must be positive; an infinite or NaN cost (a failed evaluation) has fitness 0. A zero cost is an
infinite fitness: when some costs are zero the roulette picks uniformly among those. When every fitness is 0
the roulette is uniform.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np


def fitness(costs: Sequence[float]) -> np.ndarray:
    """1/cost per individual (0 for inf/NaN, inf for 0); a negative cost is an error."""
    out = np.empty(len(costs))
    for j, cost in enumerate(costs):
        if math.isnan(cost) or cost == math.inf:
            out[j] = 0.0
        elif cost < 0:
            raise ValueError(f"cost {cost} is negative")
        else:
            out[j] = math.inf if cost == 0 else 1.0 / cost
    return out


def roulette_probabilities(costs: Sequence[float]) -> np.ndarray:
    """Selection probability of each individual, proportional to its fitness."""
    if not costs:
        raise ValueError("no individuals to select from")
    f = fitness(costs)
    if np.isinf(f).any():
        weights = np.isinf(f).astype(float)
    elif f.sum() == 0:
        weights = np.ones(len(f))
    else:
        weights = f
    return weights / weights.sum()


def roulette_select(costs: Sequence[float], n: int, rng: np.random.Generator) -> list[int]:
    """``n`` indices drawn with replacement by roulette wheel."""
    return [int(j) for j in rng.choice(len(costs), size=n, p=roulette_probabilities(costs))]


def _rank_cost(cost: float) -> float:
    return math.inf if math.isnan(cost) else cost


def tournament_select(costs: Sequence[float], n: int, rng: np.random.Generator, k: int = 2) -> list[int]:
    """``n`` winners of tournaments among ``k`` distinct random individuals (lowest cost wins, ties: first)."""
    if not costs:
        raise ValueError("no individuals to select from")
    if k < 1:
        raise ValueError("tournament size must be >= 1")
    size = min(k, len(costs))
    winners = []
    for _ in range(n):
        entrants = [int(j) for j in rng.choice(len(costs), size=size, replace=False)]
        winners.append(min(entrants, key=lambda j: (_rank_cost(costs[j]), j)))
    return winners
