"""The generational loop: elitism, caching, improvement, checkpoint/resume, stopping."""

from __future__ import annotations

import json
import math
import os
import signal
import time
from dataclasses import replace
from itertools import pairwise

import networkx as nx
import numpy as np
import pytest
from grids import grid

from elvira_pddl.hierarchy.ga import (
    Evaluation,
    GAConfig,
    GenerationRecord,
    GeneticOptimizer,
    IndexedGraph,
    Individual,
    decode_hierarchy,
)


class Toy:
    """cost = nodes of level 1 + levels, or the distance to 8 nodes on level 1 and 4 levels; counts its calls."""

    def __init__(self, ground: IndexedGraph, target: bool = False) -> None:
        self.ground, self.target = ground, target
        self.seen: list[tuple] = []

    def __call__(self, batch: list[Individual]) -> list[Evaluation]:
        out = []
        for ind in batch:
            self.seen.append(ind.key())
            sizes = decode_hierarchy(ind, self.ground).sizes()
            cost = 1 + abs(sizes[1] - 8) + 3 * abs(len(sizes) - 4) if self.target else sizes[1] + len(sizes)
            out.append(Evaluation(float(cost), planning_s=0.1 * len(sizes), execution_s=float(sizes[1])))
        return out


def without_seconds(history: list) -> list:
    return [replace(r, seconds=0.0) for r in history]


def test_elitism_best_cost_never_increases() -> None:
    ig = grid()
    opt = GeneticOptimizer(ig, Toy(ig), np.random.default_rng(4), GAConfig(pm=0.6))
    best = opt.run(generations=25)
    costs = [r.best_cost for r in opt.history]
    assert all(b <= a for a, b in pairwise(costs))
    assert costs[-1] < costs[0]
    assert best is not None and best[1].cost == costs[-1]
    assert opt.best is not None and opt.best[0] in opt.population  # the best is carried to the next population


def test_optimizer_improves_a_toy_objective() -> None:
    ig = grid()
    opt = GeneticOptimizer(ig, Toy(ig, target=True), np.random.default_rng(1))
    best = opt.run(generations=60)
    assert opt.history[0].best_cost > 3
    assert opt.history[-1].best_cost == 1.0
    assert best is not None
    sizes = decode_hierarchy(best[0], ig).sizes()
    assert sizes[1] == 8 and len(sizes) == 4


def test_tournament_and_new_levels_also_converge() -> None:
    ig = grid()
    cfg = GAConfig(selection="tournament", tournament_size=3, new_level_prob=0.2, elite=2)
    opt = GeneticOptimizer(ig, Toy(ig, target=True), np.random.default_rng(2), cfg)
    opt.run(generations=60)
    assert opt.history[-1].best_cost <= 2.0 < opt.history[0].best_cost


def test_cache_never_reevaluates_an_individual_until_invalidated() -> None:
    ig = grid(6, 6)
    toy = Toy(ig)
    opt = GeneticOptimizer(ig, toy, np.random.default_rng(0))
    opt.run(generations=10)
    assert len(toy.seen) == len(set(toy.seen)) == opt.evaluations == len(opt.cache)
    assert sum(r.new_evaluations for r in opt.history) == opt.evaluations == opt.history[-1].evaluations
    assert opt.history[1].new_evaluations < 15  # at least the elite was cached
    opt.invalidate()
    assert opt.best is None and not opt.cache
    population = list(opt.population)
    rec = opt.step()
    assert rec.new_evaluations == len({ind.key() for ind in population}) == len(opt.cache)
    assert len(toy.seen) == opt.evaluations


def test_record_fields() -> None:
    ig = grid(6, 6)
    opt = GeneticOptimizer(ig, Toy(ig), np.random.default_rng(0))
    rec = opt.step()
    evaluations = [opt.cache[k] for k in opt.cache]
    assert rec.generation == 0 and opt.generation == 1
    assert rec.best_cost == min(e.cost for e in evaluations)
    assert opt.best is not None
    assert rec.best_planning_s == opt.best[1].planning_s and rec.best_execution_s == opt.best[1].execution_s
    assert rec.seconds > 0 and rec.evaluations == rec.new_evaluations == len(opt.cache)
    assert len(opt.population) == 15


def test_failed_evaluations_are_survivable() -> None:
    ig = grid(6, 6)

    def flaky(batch: list[Individual]) -> list[Evaluation]:
        return [Evaluation(math.inf if len(ind) % 2 else float(1 + len(ind))) for ind in batch]

    opt = GeneticOptimizer(ig, flaky, np.random.default_rng(0))
    opt.run(generations=5)
    assert all(math.isfinite(r.best_cost) and math.isfinite(r.mean_cost) for r in opt.history)
    assert any(math.isinf(ev.cost) for ev in opt.cache.values())

    opt = GeneticOptimizer(ig, lambda batch: [Evaluation(math.nan) for _ in batch], np.random.default_rng(0))
    rec = opt.step()
    assert rec.best_cost == math.inf and rec.mean_cost == math.inf
    assert json.loads(json.dumps(opt.to_state(), allow_nan=False))["history"][0]["best_cost"] == "inf"


def test_wrong_number_of_evaluations_is_an_error() -> None:
    ig = grid(6, 6)
    opt = GeneticOptimizer(ig, lambda batch: [], np.random.default_rng(0))
    with pytest.raises(ValueError):
        opt.step()


def test_checkpoint_resume_is_exact() -> None:
    ig = grid()
    straight = GeneticOptimizer(ig, Toy(ig, target=True), np.random.default_rng(11))
    straight.run(generations=12)

    first = GeneticOptimizer(ig, Toy(ig, target=True), np.random.default_rng(11))
    first.run(generations=5)
    text = json.dumps(first.to_state(), allow_nan=False)
    resumed = GeneticOptimizer.from_state(json.loads(text), ig, Toy(ig, target=True))
    assert resumed.generation == 5 and resumed.cache.keys() == first.cache.keys()
    resumed.run(generations=7)

    assert without_seconds(resumed.history) == without_seconds(straight.history)
    assert resumed.population == straight.population
    assert resumed.best == straight.best
    assert resumed.evaluations == straight.evaluations
    states = [resumed.to_state(), straight.to_state()]
    for state in states:
        state["history"] = [{**r, "seconds": 0.0} for r in state["history"]]
    assert states[0] == states[1]  # population, cache, generator, counters, best


def test_resume_with_another_bit_generator() -> None:
    ig = grid(6, 6)
    opt = GeneticOptimizer(ig, Toy(ig), np.random.Generator(np.random.Philox(3)))
    opt.step()
    clone = GeneticOptimizer.from_state(json.loads(json.dumps(opt.to_state())), ig, Toy(ig))
    for _ in range(3):
        opt.step()
        clone.step()
    assert clone.population == opt.population
    with pytest.raises(ValueError):
        GeneticOptimizer.from_state({**opt.to_state(), "rng": {"bit_generator": "os"}}, ig, Toy(ig))
    with pytest.raises(ValueError):
        GeneticOptimizer.from_state({"format": "other"}, ig, Toy(ig))


def test_resume_on_a_changed_world_repairs_and_invalidates(check_hierarchy) -> None:
    ig = grid(6, 6)
    opt = GeneticOptimizer(ig, Toy(ig), np.random.default_rng(0))
    opt.run(generations=3)
    smaller = nx.grid_2d_graph(6, 4)
    smaller = nx.relabel_nodes(smaller, {v: f"p{v[0]}-{v[1]}" for v in smaller})
    resumed = GeneticOptimizer.from_state(opt.to_state(), smaller, Toy(IndexedGraph.from_graph(smaller)))
    assert not resumed.cache and resumed.best is None
    for ind in resumed.population:
        check_hierarchy(decode_hierarchy(ind, smaller), smaller)
    resumed.step()
    assert resumed.evaluations > opt.evaluations


def test_run_stops_on_budget_and_callback() -> None:
    ig = grid(6, 6)
    opt = GeneticOptimizer(ig, Toy(ig), np.random.default_rng(0))
    assert opt.run(generations=0) is None
    opt.run(time_budget_s=0.0)
    assert opt.generation == 0
    seen: list[int] = []

    def stop_after_three(record: GenerationRecord) -> bool:
        seen.append(record.generation)
        return len(seen) == 3

    opt.run(on_generation=stop_after_three)
    assert seen == [0, 1, 2] and opt.generation == 3
    opt.run(generations=1000, time_budget_s=0.1, on_generation=lambda r: time.sleep(0.02))
    assert 3 < opt.generation <= 3 + 6  # each generation sleeps 20 ms at least


def test_first_ctrl_c_finishes_the_generation() -> None:
    ig = grid(6, 6)
    toy = Toy(ig)
    calls = []

    def evaluate(batch: list[Individual]) -> list[Evaluation]:
        calls.append(len(batch))
        if len(calls) == 3:
            os.kill(os.getpid(), signal.SIGINT)
        return toy(batch)

    opt = GeneticOptimizer(ig, evaluate, np.random.default_rng(0))
    # as in a terminal (a job started in the background inherits an ignored SIGINT)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        best = opt.run()
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # put back after the run
    finally:
        signal.signal(signal.SIGINT, previous)
    assert opt.generation == 3 and len(opt.history) == 3
    assert best == opt.best


def test_a_second_ctrl_c_abandons_the_generation_and_stops_at_once() -> None:
    """The first Ctrl-C asks to stop after the generation; a second one, during it, stops now (the command exits
    130): the generation is abandoned whole and the KeyboardInterrupt goes on."""
    ig = grid(6, 6)
    toy = Toy(ig)
    opt = GeneticOptimizer(ig, toy, np.random.default_rng(0))
    opt.run(generations=2)
    before = (list(opt.population), opt.generation, opt.rng.bit_generator.state)

    def evaluate(batch: list[Individual]) -> list[Evaluation]:
        os.kill(os.getpid(), signal.SIGINT)  # the first: finish this generation
        os.kill(os.getpid(), signal.SIGINT)  # the second, before it is done: stop now
        return toy(batch)

    opt.evaluate = evaluate
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            opt.run(generations=5)
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    finally:
        signal.signal(signal.SIGINT, previous)
    assert (list(opt.population), opt.generation, opt.rng.bit_generator.state) == before


def test_interrupted_step_is_atomic() -> None:
    ig = grid(6, 6)
    toy = Toy(ig)
    state = {"raise": False}

    def evaluate(batch: list[Individual]) -> list[Evaluation]:
        if state["raise"]:
            raise KeyboardInterrupt
        return toy(batch)

    opt = GeneticOptimizer(ig, evaluate, np.random.default_rng(0), GAConfig(pm=1.0))
    opt.run(generations=2)
    before = (list(opt.population), opt.generation, opt.rng.bit_generator.state)
    state["raise"] = True
    assert opt.run(generations=5) == opt.best
    assert (list(opt.population), opt.generation, opt.rng.bit_generator.state) == before
    with pytest.raises(KeyboardInterrupt):
        opt.step()
    assert (list(opt.population), opt.generation, opt.rng.bit_generator.state) == before


def test_set_ground_adopts_a_changed_world(check_hierarchy) -> None:
    ig = grid(6, 6)
    opt = GeneticOptimizer(ig, Toy(ig), np.random.default_rng(0))
    opt.run(generations=2)
    g = nx.grid_2d_graph(6, 6)
    g = nx.relabel_nodes(g, {v: f"p{v[0]}-{v[1]}" for v in g})
    g.remove_nodes_from([f"p{x}-5" for x in range(6)])
    opt.set_ground(g)
    assert not opt.cache and opt.best is None
    for ind in opt.population:
        check_hierarchy(decode_hierarchy(ind, g), g)


def test_config_validation() -> None:
    with pytest.raises(ValueError):
        GAConfig(elite=0)
    with pytest.raises(ValueError):
        GAConfig(population_size=1)
    with pytest.raises(ValueError):
        GAConfig(selection="rank")
    with pytest.raises(ValueError):
        GAConfig(pc=1.5)
