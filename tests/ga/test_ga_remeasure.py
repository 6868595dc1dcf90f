"""Honest selection under noise: the head of each generation is measured again before it can be the best."""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest
from grids import grid

from elvira_pddl.hierarchy.ga import (
    Evaluation,
    GAConfig,
    GeneticOptimizer,
    IndexedGraph,
    Individual,
    decode_hierarchy,
)
from elvira_pddl.hierarchy.ga.population import initial_population
from elvira_pddl.hierarchy.ga.remeasure import median_evaluation


class Noisy:
    """True cost: level-1 size + levels. The first measurement of every individual is lucky with probability
    ``p`` (a tenth of its cost), like a planning time measured at a quiet moment; later ones are true."""

    def __init__(self, ground: IndexedGraph, p: float, seed: int) -> None:
        self.ground, self.p = ground, p
        self.rng = np.random.default_rng(seed)
        self.measured: dict[tuple, int] = {}

    def true_cost(self, ind: Individual) -> float:
        sizes = decode_hierarchy(ind, self.ground).sizes()
        return float(sizes[1] + len(sizes))

    def lucky(self, n: int) -> bool:
        """Whether an individual's measurement number ``n`` (0: the first) is lucky."""
        return n == 0 and self.rng.random() < self.p

    def __call__(self, batch: list[Individual]) -> list[Evaluation]:
        out = []
        for ind in batch:
            n = self.measured.get(ind.key(), 0)
            self.measured[ind.key()] = n + 1
            cost = self.true_cost(ind)
            if self.lucky(n):
                cost /= 10
            out.append(Evaluation(cost, planning_s=cost))
        return out


def test_median_evaluation() -> None:
    evs = [Evaluation(3.0, 3.0, 1.0), Evaluation(1.0, 1.0, 2.0), Evaluation(2.0, 2.0, 3.0)]
    m = median_evaluation(evs)
    assert (m.cost, m.execution_s) == (2.0, 3.0) and m.extra["measurements"] == [3.0, 1.0, 2.0]
    assert median_evaluation(evs[:2]).cost == 3.0  # the higher middle of an even count
    assert median_evaluation(evs[:1]) is evs[0]


def test_without_remeasuring_a_lucky_measurement_wins_with_it_the_best_is_true() -> None:
    ig = grid(8, 8)
    lucky = Noisy(ig, 0.3, seed=1)
    naive = GeneticOptimizer(ig, lucky, np.random.default_rng(2), GAConfig(pm=0.6))
    ind, ev = naive.run(generations=12)
    assert ev.cost < lucky.true_cost(ind) - 1e-9  # the winner's curse

    honest_noise = Noisy(ig, 0.3, seed=1)
    honest = GeneticOptimizer(ig, honest_noise, np.random.default_rng(2), GAConfig(pm=0.6, remeasure=2),
                              remeasure=honest_noise)
    ind, ev = honest.run(generations=12)
    assert ev.cost == pytest.approx(honest_noise.true_cost(ind))
    # 3 measurements before it could challenge the best, 3 made after it was picked (its verdict) and 3 after it
    # won (the cost reported)
    assert len(honest.measurements[ind.key()]) == 9 and len(ev.extra["measurements"]) == 3
    for record in honest.history:  # every generation's best was confirmed before it was recorded
        key = record.best_individual.key()
        assert len(honest.measurements[key]) >= 3


class LuckyEarly(Noisy):
    """Each of an individual's first ``until`` measurements is lucky (a tenth of the cost) with probability ``p``;
    later ones are true. ``until`` 3: its confirmed median can be lucky; 6: its verdict too."""

    def __init__(self, ground: IndexedGraph, p: float, seed: int, until: int) -> None:
        super().__init__(ground, p, seed)
        self.until = until

    def lucky(self, n: int) -> bool:
        return n < self.until and self.rng.random() < self.p


def test_the_best_is_judged_on_measurements_made_after_it_was_picked() -> None:
    ig = grid(8, 8)
    noise = LuckyEarly(ig, 0.5, seed=3, until=3)
    opt = GeneticOptimizer(ig, noise, np.random.default_rng(4), GAConfig(pm=0.6, remeasure=2), remeasure=noise)
    ind, ev = opt.run(generations=12)
    # the confirmed medians were lucky somewhere: a generation's best looked cheaper than it is
    assert any(r.best_cost < noise.true_cost(r.best_individual) - 1e-9 for r in opt.history)
    assert ev.cost == pytest.approx(noise.true_cost(ind))  # the run's best: its verdict, the true cost
    assert all(v.cost == pytest.approx(noise.true_cost(Individual(k))) for k, v in opt.verdicts.items())


def test_the_cost_reported_for_the_best_is_measured_after_it_won() -> None:
    ig = grid(8, 8)
    noise = LuckyEarly(ig, 0.5, seed=3, until=6)
    opt = GeneticOptimizer(ig, noise, np.random.default_rng(4), GAConfig(pm=0.6, remeasure=2), remeasure=noise)
    ind, ev = opt.run(generations=12)
    # verdicts were lucky somewhere (the best is chosen on them), the reported cost is not
    assert any(v.cost < noise.true_cost(Individual(k)) - 1e-9 for k, v in opt.verdicts.items())
    assert ev.cost == pytest.approx(noise.true_cost(ind))


def test_remeasure_needs_its_callback_and_survives_a_checkpoint() -> None:
    ig = grid(6, 6)
    with pytest.raises(ValueError, match="remeasure callback"):
        GeneticOptimizer(ig, Noisy(ig, 0.0, 0), np.random.default_rng(0), GAConfig(remeasure=1))
    with pytest.raises(ValueError, match="remeasure must be >= 0"):
        GAConfig(remeasure=-1)

    def run(split: bool) -> tuple[list, dict]:
        noise = Noisy(ig, 0.3, seed=5)
        opt = GeneticOptimizer(ig, noise, np.random.default_rng(3), GAConfig(remeasure=2), remeasure=noise)
        opt.run(generations=3)
        if split:
            state = json.loads(json.dumps(opt.to_state()))
            opt = GeneticOptimizer.from_state(state, ig, noise, remeasure=noise)
        opt.run(generations=3)
        return [r.to_obj() for r in opt.history], {k: len(v) for k, v in opt.measurements.items()}

    whole, split = run(False), run(True)
    for a, b in zip(whole[0], split[0]):
        a.pop("seconds"), b.pop("seconds")
    assert whole == split


class Drifting(Noisy):
    """True cost times the machine's load, which grows by half with every batch measured (a busier machine as
    the run goes on); within a batch every measurement sees the same load."""

    def __init__(self, ground: IndexedGraph) -> None:
        super().__init__(ground, 0.0, seed=0)
        self.batches: list[list[tuple]] = []

    def __call__(self, batch: list[Individual]) -> list[Evaluation]:
        load = 1.0 + 0.5 * len(self.batches)
        self.batches.append([ind.key() for ind in batch])
        return [Evaluation(self.true_cost(ind) * load, planning_s=self.true_cost(ind) * load) for ind in batch]


def test_a_reference_measured_beside_the_crowned_best_cancels_the_load_drift() -> None:
    ig = grid(8, 8)
    reference = initial_population(ig, np.random.default_rng(99), 2)[1]

    def run(with_reference: bool) -> tuple[GeneticOptimizer, Drifting]:
        noise = Drifting(ig)
        opt = GeneticOptimizer(ig, noise, np.random.default_rng(4), GAConfig(pm=0.6, remeasure=2), remeasure=noise,
                               reference=reference if with_reference else None)
        opt.run(generations=8)
        return opt, noise

    plain, _ = run(False)
    beside, noise = run(True)
    assert plain.best is not None and beside.best is not None
    ind, ev = beside.best
    assert ev.cost > noise.true_cost(ind) * 1.4  # measured on a busier machine than at the start
    assert ev.extra["reference_cost"] / ev.cost == pytest.approx(noise.true_cost(reference) / noise.true_cost(ind))
    assert [ind.key(), reference.key()] * 3 in noise.batches  # alternated in one batch: the same load
    # the reference is measured, never selected on: the run picks what it picks without it
    assert [r.best_individual.key() for r in plain.history] == [r.best_individual.key() for r in beside.history]
    assert "reference_cost" not in plain.best[1].extra
    state = json.loads(json.dumps(beside.to_state()))
    resumed = GeneticOptimizer.from_state(state, ig, noise, remeasure=noise, reference=reference)
    assert resumed.reference == reference and resumed.best is not None
    assert resumed.best[1].extra["reference_cost"] == ev.extra["reference_cost"]


class Quieting(Drifting):
    """True cost times the machine's load, which falls by a third with every batch measured (the machine grows
    quieter as the run goes on); within a batch every measurement sees the same load."""

    def __call__(self, batch: list[Individual]) -> list[Evaluation]:
        load = (2 / 3) ** len(self.batches)
        self.batches.append([ind.key() for ind in batch])
        return [Evaluation(self.true_cost(ind) * load, planning_s=self.true_cost(ind) * load) for ind in batch]


class Crowns(GeneticOptimizer):
    """The optimizer, keeping every individual it made the run's best."""

    crowned: list[Individual]

    def _crown(self, winner: Individual, verdict: Evaluation) -> None:
        self.__dict__.setdefault("crowned", []).append(winner)
        super()._crown(winner, verdict)


def test_a_challenger_is_judged_beside_the_best_so_a_quieter_machine_cannot_pick_for_it() -> None:
    ig = grid(8, 8)
    noise = Quieting(ig)
    opt = Crowns(ig, noise, np.random.default_rng(4), GAConfig(pm=0.6, remeasure=2), remeasure=noise)
    opt.run(generations=10)
    true = [noise.true_cost(ind) for ind in opt.crowned]
    assert len(true) > 1
    # each new best is truly cheaper than the one before: measured on a quieter machine than the best's verdict,
    # a dearer challenger would look cheaper than it
    assert all(b < a for a, b in itertools.pairwise(true))
    # every verdict after the first was measured in one batch alternating with the best of the moment
    judged = [batch for batch in noise.batches if len(batch) == 6 and batch[0::2] == [batch[0]] * 3
              and batch[1::2] == [batch[1]] * 3 and batch[0] != batch[1]]
    assert len(judged) >= len(true) - 1
