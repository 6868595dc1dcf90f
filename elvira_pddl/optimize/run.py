"""The optimize run: tasks and cost model from the history, baselines, the GA, checkpoints, best hierarchy.

The run is any-time: after every generation the best hierarchy so far is written (atomically) and a
checkpoint holds the whole optimizer state, so a run stopped by a budget, Ctrl-C or a kill resumes exactly.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from elvira_pddl.costmodel import ExecutionCostModel
from elvira_pddl.errors import BadInput
from elvira_pddl.fileio import read_json, structure_of, write_json_atomic
from elvira_pddl.hierarchy.ahgraph import Hierarchy, build_hierarchy
from elvira_pddl.hierarchy.baselines import baseline_hierarchies, baseline_hierarchy
from elvira_pddl.hierarchy.ga.decode import decode_world
from elvira_pddl.hierarchy.ga.encoding import Individual
from elvira_pddl.hierarchy.ga.loop import GAConfig, GeneticOptimizer
from elvira_pddl.hierarchy.ga.population import individual_from_parent_maps
from elvira_pddl.hierarchy.ga.records import Evaluation, GenerationRecord
from elvira_pddl.history import HistoryRecord, task_frequencies, task_names
from elvira_pddl.optimize.context import FitnessContext
from elvira_pddl.optimize.evaluator import open_evaluator
from elvira_pddl.optimize.fitness import FitnessConfig
from elvira_pddl.optimize.jobs import Baseline
from elvira_pddl.optimize.kinds import CostKind
from elvira_pddl.tasks import Task, format_atom, parse_atom
from elvira_pddl.world import World

CHECKPOINT_FORMAT = "elvira-optimize-checkpoint"
#: Baselines scored before the others: they are never far from the best, so they set the cost cap.
CHEAP_BASELINES = ("rooms", "site")


def tasks_from_history(records: list[HistoryRecord], decay_half_life_s: float | None = None) -> list[Task]:
    """The distinct tasks of a history with their (normalised) frequencies, most frequent first."""
    freqs = task_frequencies(records, decay_half_life_s)
    names = task_names(records)
    tasks = [Task(names[key], key, f) for key, f in freqs.items()]
    return sorted(tasks, key=lambda t: (-t.frequency, t.name))


def tasks_in_world(tasks: list[Task], world: World) -> list[Task]:
    """``tasks`` with their goals in ``world``'s ids (a history writes an id with blanks as its PDDL name);
    ``BadInput`` for a goal naming what ``world`` does not hold (the history of another world)."""
    checked = []
    for task in tasks:
        try:
            goal = tuple(parse_atom(format_atom(atom), world) for atom in task.goal)
        except BadInput as exc:
            raise BadInput(f"the history's task {task.name!r}: {exc} (a history of another world?)") from None
        checked.append(Task(task.name, goal, task.frequency))
    return checked


@dataclass
class OptimizeSettings:
    """Everything a run needs besides the world and the history (``cluster``: a Dask address instead of the
    local pool of ``workers`` processes, see ``optimize.evaluator``)."""

    generations: int | None = 30
    time_budget_s: float | None = None
    seed: int = 0
    ga: GAConfig = field(default_factory=GAConfig)
    fitness: FitnessConfig = field(default_factory=FitnessConfig)
    workers: int | None = None
    cluster: str | None = None
    decay_half_life_s: float | None = None
    seed_baselines: bool = True
    out: Path | None = None
    checkpoint: Path | None = None
    resume: bool = False


@dataclass
class OptimizeResult:
    """Best hierarchy and evaluation, the baselines' evaluations and the per-generation records."""

    best: Hierarchy
    best_evaluation: Evaluation
    best_individual: Individual
    baselines: dict[str, Evaluation]
    records: list[GenerationRecord]
    tasks: list[Task]
    seconds: float
    #: every distinct hierarchy the run scored, with its (median, when measured again) evaluation
    evaluations: list[Evaluation] = field(default_factory=list)
    #: the baseline measured beside the best each time one was crowned (``GeneticOptimizer._crown``; None
    #: without re-measurement); its median cost then is ``best_evaluation.extra["reference_cost"]``
    reference: str | None = None
    #: the baseline returned instead of the GA's best, which cost more than it (see ``run_optimize``), and the
    #: GA's own best then (individual, evaluation)
    kept_baseline: str | None = None
    ga_best: tuple[Individual, Evaluation] | None = None

    @property
    def ga_individual(self) -> Individual:
        """The GA's own best individual (``best_individual`` unless a baseline was kept)."""
        return self.best_individual if self.ga_best is None else self.ga_best[0]

    @property
    def ga_evaluation(self) -> Evaluation:
        """The GA's own best's evaluation (``best_evaluation`` unless a baseline was kept)."""
        return self.best_evaluation if self.ga_best is None else self.ga_best[1]

    def to_json(self) -> dict[str, Any]:
        return {
            "best_cost": self.best_evaluation.cost,
            "best_planning_s": self.best_evaluation.planning_s,
            "best_execution_s": self.best_evaluation.execution_s,
            "best_levels": [lv.graph.number_of_nodes() for lv in self.best.levels],
            "best_individual": self.best_individual.to_obj(),
            "baselines": {k: {"cost": v.cost, "planning_s": v.planning_s, "execution_s": v.execution_s}
                          for k, v in self.baselines.items()},
            "generations": [r.to_obj() for r in self.records],
            "tasks": [{"name": t.name, "frequency": t.frequency} for t in self.tasks],
            "seconds": self.seconds,
            "reference": None if self.reference is None else {
                "name": self.reference, "cost_beside_best": self.best_evaluation.extra.get("reference_cost")},
            "kept_baseline": None if self.kept_baseline is None else {
                "name": self.kept_baseline, "ga_best_cost": self.ga_evaluation.cost,
                "ga_best_levels": self.ga_evaluation.extra.get("sizes")},
        }


def hierarchy_of(world: World, individual: Individual, name: str = "optimized") -> Hierarchy:
    """Decode an individual into an AH-graph over ``world``."""
    return build_hierarchy(world, decode_world(individual, world.graph()), name=name)


def reference_baseline(baselines: dict[str, Evaluation]) -> str | None:
    """The name of the cheapest baseline (None when none has a finite, uncapped cost)."""
    costs = {n: ev.cost for n, ev in baselines.items() if math.isfinite(ev.cost) and not ev.extra.get("capped")}
    return min(costs, key=lambda n: (costs[n], n)) if costs else None


def _checkpoint_data(opt: GeneticOptimizer, baselines: dict[str, Evaluation], settings: OptimizeSettings,
                     world: World) -> dict[str, Any]:
    return {
        "format": CHECKPOINT_FORMAT, "world": world.name, "world_version": world.version,
        "fitness": settings.fitness.to_dict(), "ga": opt.to_state(),
        "baselines": {k: v.to_obj() for k, v in baselines.items()},
    }


def _load_checkpoint(path: Path) -> dict[str, Any]:
    data = read_json(path)
    if not isinstance(data, dict) or data.get("format") != CHECKPOINT_FORMAT:
        raise BadInput(f"{path}: not an optimize checkpoint")
    return data


def run_optimize(
    world: World,
    records: list[HistoryRecord],
    settings: OptimizeSettings,
    on_generation: Callable[[GenerationRecord, dict[str, Evaluation]], None] | None = None,
) -> OptimizeResult:
    """Optimize the hierarchy of ``world`` for the tasks of ``records``; see the module docstring."""
    start = time.perf_counter()
    if not settings.fitness.cost.measured and settings.ga.remeasure:  # an effort is exact: nothing to measure again
        settings = replace(settings, ga=replace(settings.ga, remeasure=0))
    tasks = tasks_from_history(records, settings.decay_half_life_s)
    if not tasks:
        raise BadInput("the history has no usable task record")
    tasks = tasks_in_world(tasks, world)
    model = ExecutionCostModel.learn(records, world)
    ground = world.graph()
    workers = max(1, settings.workers if settings.workers is not None else (os.cpu_count() or 1))
    with open_evaluator(settings.fitness, workers, settings.cluster, remember_plans=False) as pool:
        pool.set_context(FitnessContext.make(world, tuple(tasks), model, settings.fitness.plan_costs))

        def evaluate(batch: list[Individual]) -> list[Evaluation]:
            return pool.evaluate(batch)

        resumed = settings.resume and settings.checkpoint is not None and settings.checkpoint.exists()
        if resumed:
            assert settings.checkpoint is not None
            data = _load_checkpoint(settings.checkpoint)
            if data.get("fitness") != settings.fitness.to_dict():
                raise BadInput(f"{settings.checkpoint}: it was made with other fitness settings "
                               f"({data.get('fitness')})")
            with structure_of(str(settings.checkpoint), "optimize checkpoint"):
                opt = GeneticOptimizer.from_state(data["ga"], ground, evaluate, pool.remeasure,
                                                  remeasure_pairs=pool.remeasure_pairs)
                baselines = {k: Evaluation.from_obj(v) for k, v in data["baselines"].items()}
        else:
            named = baseline_hierarchies(world, settings.seed)
            # the cheap ones first, so that a cost cap (FitnessConfig.cap_factor) already holds for the others
            first = [n for n in named if n in CHEAP_BASELINES]
            rest = [n for n in named if n not in CHEAP_BASELINES]
            evaluations = pool.evaluate([Baseline(n, settings.seed) for n in first])
            evaluations += pool.evaluate([Baseline(n, settings.seed) for n in rest])
            baselines = {n: evaluations[(first + rest).index(n)] for n in named}
            initial = []
            if settings.seed_baselines:
                initial = [individual_from_parent_maps(ground, h.parent_maps()) for h in named.values()]
            opt = GeneticOptimizer(ground, evaluate, np.random.default_rng(settings.seed), settings.ga, initial,
                                   remeasure=pool.remeasure, remeasure_pairs=pool.remeasure_pairs)
        reference = reference_baseline(baselines) if settings.ga.remeasure else None
        if reference is not None:  # the baseline itself, not its nearest individual (see GeneticOptimizer._crown)
            opt.reference = Baseline(reference, settings.seed)

        def save_checkpoint() -> None:
            if settings.checkpoint is not None:
                write_json_atomic(settings.checkpoint, _checkpoint_data(opt, baselines, settings, world), indent=None)

        if not resumed:
            save_checkpoint()  # the baselines and the first population: a kill in generation 1 loses no more

        def after(record: GenerationRecord) -> bool:
            save_checkpoint()
            if settings.out is not None and opt.best is not None:
                write_json_atomic(settings.out, hierarchy_of(world, opt.best[0]).to_dict())
            if on_generation is not None:
                on_generation(record, baselines)
            return False

        remaining = settings.generations
        if remaining is not None and resumed:
            remaining = max(0, remaining - opt.generation)
        opt.run(generations=remaining, time_budget_s=settings.time_budget_s, on_generation=after)
    if opt.best is None:
        raise BadInput("no generation finished: nothing to report")
    best_ind, best_eval = opt.best
    result = OptimizeResult(hierarchy_of(world, best_ind), best_eval, best_ind, baselines, list(opt.history), tasks,
                            time.perf_counter() - start, list(opt.cache.values()),
                            reference if "reference_cost" in best_eval.extra else None)
    kept = cheaper_baseline(result, settings.fitness.cost)
    if kept is None:
        return result
    name, cost = kept
    hierarchy = baseline_hierarchy(world, name, settings.seed)
    base = baselines[name]
    planning = cost - base.execution_s if settings.fitness.cost.with_execution else cost
    if settings.out is not None:
        write_json_atomic(settings.out, hierarchy.to_dict())
    return replace(result, best=hierarchy, best_individual=individual_from_parent_maps(ground, hierarchy.parent_maps()),
                   best_evaluation=Evaluation(cost, planning, base.execution_s,
                                              {**base.extra, "kept_baseline": name, "reference_cost": cost}),
                   kept_baseline=name, ga_best=(best_ind, best_eval))


def cheaper_baseline(result: OptimizeResult, kind: CostKind) -> tuple[str, float] | None:
    """The baseline to return instead of the GA's best, with its cost, when it costs less: with a measured cost,
    the baseline measured beside the best (``reference_cost``: under the same load); with an exact effort, the
    cheapest baseline's evaluation. None when the GA's best is at least as cheap, or when a measured best has no
    baseline measured beside it (without re-measurement)."""
    best = result.best_evaluation
    if kind.measured:
        if result.reference is None or "reference_cost" not in best.extra:
            return None
        name, cost = result.reference, float(best.extra["reference_cost"])
    else:
        cheapest = reference_baseline(result.baselines)
        if cheapest is None:
            return None
        name, cost = cheapest, result.baselines[cheapest].cost
    return (name, cost) if cost < best.cost else None

