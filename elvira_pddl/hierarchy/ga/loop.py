"""The genetic optimizer of the hierarchy (section IV): evaluate, select, recombine, mutate, with elitism.

A generation (``step``) evaluates the current population through the caller's ``evaluate`` callback — only the
individuals whose key is not cached, each once, so the caller may evaluate a batch in parallel — records it,
then breeds the next population: the ``elite`` best distinct individuals pass unchanged (so the best one is
never lost), the rest are children of parents drawn by roulette wheel (or tournament), recombined with
probability ``pc`` and each mutated with probability ``pm``. Everything random comes from the one generator.

The whole state is JSON-ready (``to_state`` / ``from_state``): a resumed run continues exactly as an
uninterrupted one with the same seed.
"""

from __future__ import annotations

import hashlib
import math
import signal
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, replace
from typing import Any

import networkx as nx
import numpy as np

from elvira_pddl.hierarchy.ga.clustering import IndexedGraph, as_indexed
from elvira_pddl.hierarchy.ga.decode import repair
from elvira_pddl.hierarchy.ga.encoding import Individual, IndividualKey
from elvira_pddl.hierarchy.ga.operators import mutate, recombine
from elvira_pddl.hierarchy.ga.population import initial_population
from elvira_pddl.hierarchy.ga.records import (
    Evaluation,
    GenerationRecord,
    rng_from_json,
    rng_state_to_json,
)
from elvira_pddl.hierarchy.ga.remeasure import median_evaluation
from elvira_pddl.hierarchy.ga.selection import roulette_select, tournament_select

Evaluate = Callable[[list[Individual]], list[Evaluation]]
#: Measures items anew: individuals, and whatever else the caller gives as a ``reference`` (e.g. a baseline).
Remeasure = Callable[[list[Any]], list[Evaluation]]
#: Measures pairs anew, the two of a pair side by side (task by task, under the same load).
RemeasurePairs = Callable[[list[tuple[Any, Any]]], list[tuple[Evaluation, Evaluation]]]
STATE_FORMAT = "elvira-ga-state"


@dataclass(frozen=True)
class GAConfig:
    """Parameters of the optimizer (population 15 as in the paper; pc, pm are not given there)."""

    population_size: int = 15
    pc: float = 0.7
    pm: float = 0.3
    elite: int = 1
    selection: str = "roulette"
    tournament_size: int = 2
    max_levels: int = 5
    min_ratio: float = 1 / 8
    max_ratio: float = 1 / 2
    add_prob: float = 0.5
    new_level_prob: float = 0.0
    #: extra measurements of the head of each generation before it can be the run's best (``remeasure.py``)
    remeasure: int = 0

    def __post_init__(self) -> None:
        if self.population_size < 2:
            raise ValueError("population_size must be >= 2")
        if not 1 <= self.elite < self.population_size:
            raise ValueError("elite must be in 1..population_size-1 (the best individual is never lost)")
        if self.selection not in ("roulette", "tournament"):
            raise ValueError("selection is 'roulette' or 'tournament'")
        for name in ("pc", "pm", "add_prob", "new_level_prob"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"{name} must be a probability")
        if self.remeasure < 0:
            raise ValueError("remeasure must be >= 0")


def ground_fingerprint(ground: IndexedGraph) -> str:
    """A digest of the ground graph's nodes and edges (to detect a checkpoint taken on another world)."""
    return hashlib.sha256(repr((ground.nodes, ground.adj)).encode()).hexdigest()


class GeneticOptimizer:
    """Any-time optimizer of the hierarchy over one ground graph; call ``step`` (or ``run``) repeatedly."""

    def __init__(
        self,
        ground: nx.Graph | IndexedGraph,
        evaluate: Evaluate,
        rng: np.random.Generator,
        config: GAConfig | None = None,
        initial: Sequence[Individual] = (),
        remeasure: Remeasure | None = None,
        reference: object | None = None,
        remeasure_pairs: RemeasurePairs | None = None,
    ) -> None:
        """``initial`` individuals (e.g. a rooms hierarchy) are injected before the random ones; ``remeasure``
        measures individuals anew (no cached result), needed when ``config.remeasure`` > 0. A ``reference``
        (an item ``remeasure`` measures: an individual, or the caller's handle of a baseline hierarchy) is
        measured beside the best each time one is crowned (``_crown``). ``remeasure_pairs``, when given,
        measures the two of each such comparison together, task by task (otherwise they alternate in one
        ``remeasure`` batch)."""
        self.config = config or GAConfig()
        if self.config.remeasure and remeasure is None:
            raise ValueError("config.remeasure > 0 needs a remeasure callback")
        self.evaluate = evaluate
        self.remeasure = remeasure
        self.remeasure_pairs = remeasure_pairs
        self.reference = reference
        self.rng = rng
        self._set_ground_graph(ground)
        cfg = self.config
        self.population: list[Individual] = initial_population(
            self.ground, rng, cfg.population_size, include=initial,
            max_levels=cfg.max_levels, min_ratio=cfg.min_ratio, max_ratio=cfg.max_ratio,
        )
        self.cache: dict[IndividualKey, Evaluation] = {}
        self.measurements: dict[IndividualKey, list[Evaluation]] = {}
        #: the measurements made after an individual was picked to challenge the run's best (``_verdict``)
        self.verdicts: dict[IndividualKey, Evaluation] = {}
        self.generation = 0
        self.evaluations = 0
        self.history: list[GenerationRecord] = []
        self.best: tuple[Individual, Evaluation] | None = None

    def _set_ground_graph(self, ground: nx.Graph | IndexedGraph) -> None:
        self.ground = as_indexed(ground)
        self.fingerprint = ground_fingerprint(self.ground)

    def invalidate(self) -> None:
        """Forget every cached evaluation and the best so far (the tasks or the world changed)."""
        self.cache.clear()
        self.measurements.clear()
        self.verdicts.clear()
        self.best = None

    def set_ground(self, ground: nx.Graph | IndexedGraph) -> None:
        """Adopt a changed ground graph: repair the population against it and invalidate the cache."""
        self._set_ground_graph(ground)
        self.population = [repair(ind, self.ground) for ind in self.population]
        self.invalidate()

    def _evaluations(self) -> list[Evaluation]:
        pending: dict[IndividualKey, Individual] = {}
        for ind in self.population:
            if ind.key() not in self.cache:
                pending.setdefault(ind.key(), ind)
        if pending:
            batch = list(pending.values())
            results = list(self.evaluate(batch))
            if len(results) != len(batch):
                raise ValueError(f"evaluate returned {len(results)} evaluations for {len(batch)} individuals")
            for ind, ev in zip(batch, results):
                self.cache[ind.key()] = ev
                self.measurements[ind.key()] = [ev]
            self.evaluations += len(batch)
        return [self.cache[ind.key()] for ind in self.population]

    def _confirmed(self, key: IndividualKey) -> bool:
        return len(self.measurements.get(key, ())) > self.config.remeasure

    def _confirm_head(self) -> list[Evaluation]:
        """Measure the distinct ``elite + 1`` best individuals again until each is confirmed (``remeasure.py``;
        one more than the elite, so that the runner-up is measured in parallel); the population's evaluations
        afterwards."""
        cfg = self.config
        for _ in range(cfg.remeasure * len(self.population)):
            ranked = sorted(range(len(self.population)),
                            key=lambda j: (self.cache[self.population[j].key()].rank_cost, j))
            head: dict[IndividualKey, Individual] = {}
            for j in ranked:
                if len(head) == cfg.elite + 1:
                    break
                head.setdefault(self.population[j].key(), self.population[j])
            pending = [ind for key, ind in head.items() if not self._confirmed(key)]
            if not pending:
                break
            assert self.remeasure is not None
            results = list(self.remeasure(pending))
            if len(results) != len(pending):
                raise ValueError(f"remeasure returned {len(results)} evaluations for {len(pending)} individuals")
            for ind, ev in zip(pending, results):
                self.measurements[ind.key()].append(ev)
                self.cache[ind.key()] = median_evaluation(self.measurements[ind.key()])
            self.evaluations += len(pending)
        return [self.cache[ind.key()] for ind in self.population]

    def _fresh_median(self, ind: Individual, beside: object | None = None) -> tuple[Evaluation, Evaluation | None]:
        """``1 + remeasure`` new measurements of ``ind`` (kept with its others): the median of these alone; with
        ``beside``, as many of it alternating with them in the same batch, and their median too."""
        assert self.remeasure is not None
        n = 1 + self.config.remeasure
        if beside is not None and self.remeasure_pairs is not None:
            pairs = list(self.remeasure_pairs([(ind, beside)] * n))
            if len(pairs) != n:
                raise ValueError(f"remeasure_pairs returned {len(pairs)} pairs for {n}")
            fresh = [ev for pair in pairs for ev in pair]
        else:
            items: list[object] = [ind] * n if beside is None else [ind, beside] * n
            fresh = list(self.remeasure(items))
            if len(fresh) != len(items):
                raise ValueError(f"remeasure returned {len(fresh)} evaluations for {len(items)}")
        self.evaluations += len(fresh)
        mine = fresh if beside is None else fresh[0::2]
        self.measurements[ind.key()].extend(mine)
        self.cache[ind.key()] = median_evaluation(self.measurements[ind.key()])
        return median_evaluation(mine), None if beside is None else median_evaluation(fresh[1::2])

    def _verdict(self, challenger: Individual, selected_on: Evaluation) -> tuple[Evaluation, float]:
        """What ``challenger``, picked for the measurements it has, costs by ``1 + remeasure`` measurements made
        after it was picked (``remeasure.py``): the median of those alone, free of the luck that picked it; and the
        cost it must beat to become the run's best. Its measurements alternate with as many of the run's best in
        one batch, and the bar is the best's median among them: the two are compared under the same load, as the
        machine's speed may drift over a run. A challenger judged before (and lost) keeps its verdict and faces
        the best's own verdict; so does every challenger without re-measurement, on its evaluation as it is."""
        bar = math.inf if self.best is None else self._best_verdict()
        if not self.config.remeasure:
            return selected_on, bar
        key = challenger.key()
        if key in self.verdicts:  # judged before (and lost): its luck is not measured again
            return self.verdicts[key], bar
        verdict, beside = self._fresh_median(challenger, None if self.best is None else self.best[0])
        self.verdicts[key] = verdict
        return verdict, bar if beside is None else beside.rank_cost

    def _best_verdict(self) -> float:
        assert self.best is not None
        return self.verdicts.get(self.best[0].key(), self.best[1]).rank_cost

    def _crown(self, winner: Individual, verdict: Evaluation) -> None:
        """Make ``winner`` the run's best. Its verdict won a comparison, so it too is the lowest of several noisy
        values; the cost reported for the best is measured once more, after it won (``remeasure.py``).

        With a ``reference``, those measurements alternate with as many of the reference in one batch (the two
        measured side by side, under the same load), and the reference's median goes into the best's
        ``extra["reference_cost"]``: the best's cost relative to it does not drift with the machine's load over
        the run, as an absolute cost measured at one moment does."""
        if not self.config.remeasure:
            self.best = (winner, verdict)
            return
        best, reference = self._fresh_median(winner, self.reference)
        if reference is not None:
            best = Evaluation(best.cost, best.planning_s, best.execution_s,
                              {**best.extra, "reference_cost": reference.cost})
        self.best = (winner, best)

    def _select(self, costs: list[float], n: int) -> list[int]:
        if self.config.selection == "tournament":
            return tournament_select(costs, n, self.rng, self.config.tournament_size)
        return roulette_select(costs, n, self.rng)

    def _breed(self, costs: list[float]) -> list[Individual]:
        cfg, pop = self.config, self.population
        children: list[Individual] = []
        seen: set[IndividualKey] = set()
        for j in sorted(range(len(pop)), key=lambda j: (costs[j], j)):
            if len(children) == cfg.elite:
                break
            if pop[j].key() not in seen:
                seen.add(pop[j].key())
                children.append(pop[j])
        pairs = math.ceil((cfg.population_size - len(children)) / 2)
        parents = self._select(costs, 2 * pairs)
        for a, b in zip(parents[::2], parents[1::2]):
            x, y = pop[a], pop[b]
            if self.rng.random() < cfg.pc:
                x, y = recombine(x, y, self.rng, self.ground)
            for child in (x, y):
                if self.rng.random() < cfg.pm:
                    child = mutate(child, self.rng, self.ground,
                                   add_prob=cfg.add_prob, new_level_prob=cfg.new_level_prob)
                if len(children) < cfg.population_size:
                    children.append(child)
        return children

    def step(self) -> GenerationRecord:
        """Evaluate the current generation, record it and breed the next one.

        The step is atomic: if it raises (e.g. KeyboardInterrupt inside ``evaluate``) the population, the
        generation counter and the generator state are those from before it (evaluations done stay cached).
        """
        start = time.perf_counter()
        rng_state = self.rng.bit_generator.state
        before = self.evaluations
        try:
            evaluations = self._evaluations()
            if self.config.remeasure:
                evaluations = self._confirm_head()
            costs = [ev.rank_cost for ev in evaluations]
            b = min(range(len(costs)), key=lambda j: (costs[j], j))
            candidates = [j for j in range(len(costs)) if self._confirmed(self.population[j].key())]
            if candidates:
                c = min(candidates, key=lambda j: (costs[j], j))
                if self.best is None or costs[c] < self._best_verdict():
                    verdict, bar = self._verdict(self.population[c], evaluations[c])
                    if self.best is None or verdict.rank_cost < bar:
                        self._crown(self.population[c], verdict)
                    evaluations = [self.cache[ind.key()] for ind in self.population]
                    costs = [ev.rank_cost for ev in evaluations]
                    b = min(range(len(costs)), key=lambda j: (costs[j], j))
            finite = [c for c in costs if math.isfinite(c)]
            best_ev = evaluations[b]
            record = GenerationRecord(
                generation=self.generation,
                best_cost=costs[b],
                mean_cost=sum(finite) / len(finite) if finite else math.inf,
                best_individual=self.population[b],
                best_planning_s=best_ev.planning_s,
                best_execution_s=best_ev.execution_s,
                seconds=0.0,
                evaluations=self.evaluations,
                new_evaluations=self.evaluations - before,
            )
            population = self._breed(costs)
        except BaseException:
            self.rng.bit_generator.state = rng_state
            raise
        record = replace(record, seconds=time.perf_counter() - start)
        self.population = population
        self.generation += 1
        self.history.append(record)
        return record

    def run(
        self,
        generations: int | None = None,
        time_budget_s: float | None = None,
        on_generation: Callable[[GenerationRecord], bool | None] | None = None,
    ) -> tuple[Individual, Evaluation] | None:
        """Step until ``generations`` steps, ``time_budget_s`` seconds (checked between steps), a true return of
        ``on_generation`` or Ctrl-C, and return the best (individual, evaluation) found (None if none yet).

        A first Ctrl-C (SIGINT, main thread only) lets the current generation finish and then stops; a second
        one abandons the current generation (``step`` is atomic) and is raised on (KeyboardInterrupt: the user
        asked to stop at once); a KeyboardInterrupt raised elsewhere abandons the current generation and
        returns the best so far.
        """
        start = time.perf_counter()
        interrupted = False
        abandoned = False

        def on_sigint(signum: int, frame: Any) -> None:
            nonlocal interrupted, abandoned
            if interrupted:
                abandoned = True
                raise KeyboardInterrupt
            interrupted = True

        main = threading.current_thread() is threading.main_thread()
        previous = signal.signal(signal.SIGINT, on_sigint) if main else None
        done = 0
        try:
            while not interrupted and (generations is None or done < generations):
                if time_budget_s is not None and time.perf_counter() - start >= time_budget_s:
                    break
                record = self.step()
                done += 1
                if on_generation is not None and on_generation(record):
                    break
        except KeyboardInterrupt:
            if abandoned:
                raise
        finally:
            if main:
                signal.signal(signal.SIGINT, signal.default_int_handler if previous is None else previous)
        return self.best

    def to_state(self) -> dict[str, Any]:
        """The JSON-ready state (config, population, cache, generator, counters, history, best)."""
        return {
            "format": STATE_FORMAT,
            "version": 1,
            "ground": self.fingerprint,
            "config": asdict(self.config),
            "generation": self.generation,
            "evaluations": self.evaluations,
            "population": [ind.to_obj() for ind in self.population],
            "cache": [[Individual(key).to_obj(), ev.to_obj()] for key, ev in self.cache.items()],
            "measurements": [[Individual(key).to_obj(), [ev.to_obj() for ev in evs]]
                             for key, evs in self.measurements.items() if len(evs) > 1],
            "verdicts": [[Individual(key).to_obj(), ev.to_obj()] for key, ev in self.verdicts.items()],
            "best": None if self.best is None else [self.best[0].to_obj(), self.best[1].to_obj()],
            "history": [r.to_obj() for r in self.history],
            "rng": rng_state_to_json(self.rng),
        }

    @classmethod
    def from_state(
        cls, state: dict[str, Any], ground: nx.Graph | IndexedGraph, evaluate: Evaluate,
        remeasure: Remeasure | None = None, reference: object | None = None,
        remeasure_pairs: RemeasurePairs | None = None,
    ) -> GeneticOptimizer:
        """Resume from ``to_state``; if ``ground`` is not the checkpoint's graph, the population is repaired
        against it and the cache and best are dropped. ``remeasure``, ``reference`` and ``remeasure_pairs`` as in
        the constructor."""
        if state.get("format") != STATE_FORMAT or state.get("version") != 1:
            raise ValueError("not an elvira GA state (version 1)")
        opt = cls.__new__(cls)
        opt.config = GAConfig(**state["config"])
        opt.evaluate = evaluate
        opt.rng = rng_from_json(state["rng"])
        opt._set_ground_graph(ground)
        opt.population = [Individual.from_obj(x) for x in state["population"]]
        if not opt.population:
            raise ValueError("the population is empty")
        opt.remeasure = remeasure
        opt.remeasure_pairs = remeasure_pairs
        opt.reference = reference
        if opt.config.remeasure and remeasure is None:
            raise ValueError("config.remeasure > 0 needs a remeasure callback")
        opt.cache = {Individual.from_obj(k).key(): Evaluation.from_obj(ev) for k, ev in state["cache"]}
        opt.measurements = {key: [ev] for key, ev in opt.cache.items()}
        opt.verdicts = {Individual.from_obj(k).key(): Evaluation.from_obj(ev) for k, ev in state.get("verdicts", [])}
        for k, evs in state.get("measurements", []):
            opt.measurements[Individual.from_obj(k).key()] = [Evaluation.from_obj(ev) for ev in evs]
        opt.generation = int(state["generation"])
        opt.evaluations = int(state["evaluations"])
        opt.history = [GenerationRecord.from_obj(r) for r in state["history"]]
        best = state["best"]
        opt.best = None if best is None else (Individual.from_obj(best[0]), Evaluation.from_obj(best[1]))
        if state["ground"] != opt.fingerprint:
            opt.set_ground(opt.ground)
        return opt
