"""Evaluate hierarchies in parallel: worker processes, each with a warm evaluator (engine and cache).

Hierarchies travel as parent maps (plain dicts); every worker rebuilds the AH-graph on its own copy of the
world. With one worker everything runs in this process.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
from concurrent.futures import ProcessPoolExecutor
from typing import Any, Self

from elvira_pddl.costmodel import ExecutionCostModel
from elvira_pddl.hierarchy.ga.records import Evaluation
from elvira_pddl.optimize.fitness import FitnessConfig, HierarchyEvaluator, WeightedTask
from elvira_pddl.world import World

ParentMaps = list[dict[str, str]]
_EVALUATOR: HierarchyEvaluator | None = None


def _make_evaluator(world_data: dict[str, Any], tasks: list[WeightedTask], model_data: dict[str, Any],
                    config: FitnessConfig) -> HierarchyEvaluator:
    world = World.from_dict(world_data, "world")
    model = ExecutionCostModel.from_dict(model_data, world)
    return HierarchyEvaluator(world, tasks, model, config)


def _init_worker(world_data: dict[str, Any], tasks: list[WeightedTask], model_data: dict[str, Any],
                 config: FitnessConfig) -> None:
    global _EVALUATOR
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides when to stop
    _EVALUATOR = _make_evaluator(world_data, tasks, model_data, config)


def _evaluate_in_worker(maps: ParentMaps) -> Evaluation:
    assert _EVALUATOR is not None
    return _EVALUATOR.evaluate(_EVALUATOR.hierarchy(maps))


class EvaluatorPool:
    """Evaluates batches of hierarchies (as parent maps) on ``workers`` processes."""

    def __init__(self, world: World, tasks: list[WeightedTask], model: ExecutionCostModel,
                 config: FitnessConfig, workers: int | None = None) -> None:
        self.workers = max(1, workers if workers is not None else (os.cpu_count() or 1))
        self.world = world
        self._args = (world.to_dict(), tasks, model.to_dict(), config)
        self._local: HierarchyEvaluator | None = None
        self._pool: ProcessPoolExecutor | None = None

    def _ensure(self) -> None:
        if self.workers == 1:
            if self._local is None:
                self._local = _make_evaluator(*self._args)
        elif self._pool is None:
            self._pool = ProcessPoolExecutor(
                self.workers, mp_context=multiprocessing.get_context("fork"),
                initializer=_init_worker, initargs=self._args,
            )

    def evaluate(self, batch: list[ParentMaps]) -> list[Evaluation]:
        """One evaluation per hierarchy, in order."""
        self._ensure()
        if self._local is not None:
            return [self._local.evaluate(self._local.hierarchy(maps)) for maps in batch]
        assert self._pool is not None
        return list(self._pool.map(_evaluate_in_worker, batch))

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
