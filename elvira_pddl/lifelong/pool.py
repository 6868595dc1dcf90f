"""Evaluation worker processes that outlive fitness contexts, and the plan memo of the run.

The pool is created once per run. A new fitness context is written once to a file (pickled world, tasks and cost
model); each job names its context and a worker loads the file the first time it meets that name. So a context
change costs one small file, not new processes, and every worker keeps its ``ContentCache`` (and its warm
engine) for the whole run. Both GA variants submit to the same pool, so their jobs share the cores.

A hierarchy is identified by its decoded levels (which node goes to which cluster, level by level): distinct
individuals often decode to the same AH-graph (e.g. every one-seed chromosome makes one cluster of everything).
The **plan memo** keeps, per hierarchy, the HPWA plan of each task for the context's ``plan_key`` (the scene,
and the cost model when the planner plans on learned driving times); the plans do not depend on the task
frequencies, so when only those change a known hierarchy is re-scored from its plans, in a worker, without
planning. Scores are reused as they are within one context. Planning times travel with the plans, so a
re-scored hierarchy keeps the planning time it was measured with. Hierarchies are built over the evaluator's
planning world (``HierarchyEvaluator.hierarchy``), so the abstract lengths are those the planner plans on.

The workers are forked when the pool is made (``fork`` starts them all at the first job, which the constructor
submits), before the caller starts any thread; a worker whose parent was killed exits by itself.
"""

from __future__ import annotations

import multiprocessing
import os
import pickle
import shutil
import signal
import tempfile
import threading
import time
from collections.abc import Hashable
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from elvira_pddl.costmodel import ExecutionCostModel
from elvira_pddl.hierarchy.ahgraph import Hierarchy
from elvira_pddl.hierarchy.builders import rooms_hierarchy
from elvira_pddl.hierarchy.ga.clustering import IndexedGraph, as_indexed
from elvira_pddl.hierarchy.ga.decode import decode, decode_hierarchy
from elvira_pddl.hierarchy.ga.encoding import Individual
from elvira_pddl.hierarchy.ga.records import Evaluation
from elvira_pddl.lifelong.evaluation import ContentCache, FitnessContext
from elvira_pddl.optimize.fitness import FitnessConfig, HierarchyEvaluator, WeightedTask
from elvira_pddl.planner.registry import get_engine
from elvira_pddl.plans import TaskPlan
from elvira_pddl.world import World

#: Task goal -> the HPWA plan of that task on one hierarchy.
Plans = dict[tuple[tuple[str, ...], ...], TaskPlan]
#: A job: the context's key and file, what to score (an individual, or None for the rooms hierarchy) and the
#: plans already known for it.
Job = tuple[str, str, Individual | None, Plans]
_KEEP = 2  # contexts a worker keeps loaded
_MEMO_LIMIT = 5000  # hierarchies whose plans are kept


@dataclass
class _MemoEvaluator(HierarchyEvaluator):
    """An evaluator that takes the plans it is given instead of planning those tasks again."""

    known: Plans = field(default_factory=dict)

    def plan(self, hierarchy: Hierarchy, task: WeightedTask) -> TaskPlan:
        if task.goal not in self.known:
            self.known[task.goal] = super().plan(hierarchy, task)
        return self.known[task.goal]


class _Worker:
    """The state of one worker process: its cache and engine, and the contexts it has loaded."""

    def __init__(self, config: FitnessConfig) -> None:
        self.config = config
        self.engine = get_engine(config.engine, config.search)
        self.cache = ContentCache()
        self.loaded: dict[str, tuple[_MemoEvaluator, IndexedGraph]] = {}

    def scorer(self, key: str, path: str) -> tuple[_MemoEvaluator, IndexedGraph]:
        if key not in self.loaded:
            with open(path, "rb") as handle:
                world_data, tasks, model_data = pickle.load(handle)
            world = World.from_dict(world_data, "context world")
            model = ExecutionCostModel.from_dict(model_data, world)
            evaluator = _MemoEvaluator(world, list(tasks), model, self.config, self.engine, self.cache)
            while len(self.loaded) >= _KEEP:
                self.loaded.pop(next(iter(self.loaded)))
            self.loaded[key] = (evaluator, as_indexed(world.graph()))
        return self.loaded[key]

    def run(self, job: Job) -> tuple[Evaluation, Plans]:
        key, path, individual, plans = job
        evaluator, ground = self.scorer(key, path)
        evaluator.known = dict(plans)
        hierarchy: Hierarchy
        if individual is None:
            hierarchy = rooms_hierarchy(evaluator.plan_world)
        else:
            hierarchy = evaluator.hierarchy(decode(individual, ground))
        return evaluator.evaluate(hierarchy), evaluator.known


_WORKER: _Worker | None = None


def _exit_with(parent: int) -> None:
    """Leave when the parent is gone (killed: nobody will send jobs or shut the pool down)."""
    while os.getppid() == parent:
        time.sleep(1.0)
    os._exit(1)


def _init(config: FitnessConfig, parent: int) -> None:
    global _WORKER
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides when to stop
    threading.Thread(target=_exit_with, args=(parent,), daemon=True).start()
    _WORKER = _Worker(config)


def _ready() -> bool:
    return _WORKER is not None


def _run(job: Job) -> tuple[Evaluation, Plans]:
    assert _WORKER is not None
    return _WORKER.run(job)


class EvaluationPool:
    """Scores individuals (and the rooms hierarchy) of the current context on ``workers`` processes."""

    def __init__(self, config: FitnessConfig, workers: int = 2, directory: Path | None = None) -> None:
        """Context files go to ``directory`` (emptied first; default: a new temporary folder)."""
        self.config = config
        if directory is None:
            self._dir = Path(tempfile.mkdtemp(prefix="elvira-contexts-"))
        else:
            shutil.rmtree(directory, ignore_errors=True)
            directory.mkdir(parents=True)
            self._dir = directory
        self._executor = ProcessPoolExecutor(max(1, workers), mp_context=multiprocessing.get_context("fork"),
                                             initializer=_init, initargs=(config, os.getpid()))
        self._executor.submit(_ready).result()
        self.context: FitnessContext | None = None
        self._file = ""
        self._plans: dict[Hashable, Plans] = {}
        self._scores: dict[Hashable, Evaluation] = {}
        self._running: dict[Hashable, Future[tuple[Evaluation, Plans]]] = {}
        self._lock = threading.Lock()
        self.jobs = self.reused = 0

    def set_context(self, context: FitnessContext) -> None:
        """Score from now on against ``context`` (written once for the workers to load)."""
        if self.context is not None and context.key == self.context.key:
            return
        path = self._dir / f"{context.key}.pickle"
        payload: Any = (context.world.to_dict(), tuple(context.tasks), context.model.to_dict())
        tmp = path.with_suffix(".tmp")
        tmp.write_bytes(pickle.dumps(payload))
        tmp.replace(path)
        if self._file:  # every job of the previous context has finished
            Path(self._file).unlink(missing_ok=True)
        if self.context is None or context.plan_key != self.context.plan_key or len(self._plans) > _MEMO_LIMIT:
            self._plans.clear()
        self._scores.clear()
        self.context, self._file = context, str(path)

    def _identity(self, item: Individual | None) -> Hashable:
        """What the evaluation depends on besides the context: the decoded levels."""
        assert self.context is not None
        if item is None:
            return "rooms"
        return tuple(level.owner for level in decode_hierarchy(item, self.context.ground).levels[1:])

    def _jobs(self, items: list[Individual | None]) -> list[Evaluation]:
        """Evaluations of ``items``; safe to call from several threads (a hierarchy that another call is
        already scoring is waited for, not scored twice)."""
        assert self.context is not None, "set a context first"
        ids = [self._identity(item) for item in items]
        waiting: dict[Hashable, Future[tuple[Evaluation, Plans]]] = {}
        submitted = 0
        with self._lock:
            for i, item in zip(ids, items):
                if i in self._scores or i in waiting:
                    continue
                if i not in self._running:
                    job = (self.context.key, self._file, item, self._plans.get(i, {}))
                    self._running[i] = self._executor.submit(_run, job)
                    submitted += 1
                waiting[i] = self._running[i]
            self.jobs += submitted
            self.reused += len(items) - submitted
        for i, future in waiting.items():
            evaluation, plans = future.result()
            with self._lock:
                self._scores[i], self._plans[i] = evaluation, plans
                self._running.pop(i, None)
        return [self._scores[i] for i in ids]

    def evaluate(self, individuals: list[Individual]) -> list[Evaluation]:
        """One evaluation per individual, in order."""
        return self._jobs(list(individuals))

    def evaluate_rooms(self) -> Evaluation:
        """The evaluation of the rooms hierarchy of the context's world."""
        return self._jobs([None])[0]

    def close(self) -> None:
        """Stop the workers and delete the context files."""
        self._executor.shutdown(wait=True, cancel_futures=True)
        shutil.rmtree(self._dir, ignore_errors=True)
