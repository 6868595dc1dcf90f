"""The evaluation pool: worker processes that score hierarchies against a fitness context, for every optimizer.

``optimize`` uses it with one context for the whole run; the life-long run sets a new context at every optimizer
step and both of its GA variants submit to the same pool, so their jobs share the cores.

A new context is written once to a file (pickled world, tasks and cost model); each job names its context and a
worker loads the file the first time it meets that name. So a context change costs one small file, not new
processes, and every worker keeps its subproblem cache (kept across world versions) and its warm engine for the
whole run. With ``workers=1`` the jobs run in this process, on the same code.

``remeasure`` measures items again from scratch (no cache, no memo), for the GA's honest selection
(``hierarchy.ga.remeasure``).

What is scored is an individual of the GA (decoded in the worker) or a named baseline (``Baseline``: built by
its builder on the evaluator's planning world, so that e.g. the rooms hierarchy keeps its room centres).

A hierarchy is identified by its decoded levels (which node goes to which cluster, level by level): distinct
individuals often decode to the same AH-graph (e.g. every one-seed chromosome makes one cluster of everything).
The **plan memo** keeps, per hierarchy, the HPWA plan of each task for the context's ``plan_key`` (the scene,
and the cost model when the planner plans on learned driving times); the plans do not depend on the task
frequencies, so when only those change a known hierarchy is re-scored from its plans, in a worker, without
planning. Scores are reused as they are within one context. Planning times travel with the plans, so a
re-scored hierarchy keeps the planning time it was measured with.

The workers are forked when the pool is made, before the caller starts any thread; the kernel kills a worker
whose parent dies (``lifetime.die_with_parent``), and an error or a signal unwinding the run kills them at once.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import pickle
import shutil
import signal
import tempfile
import threading
from collections.abc import Hashable, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Self

from elvira_pddl.atoms import Atom
from elvira_pddl.costmodel import ExecutionCostModel
from elvira_pddl.hierarchy.ahgraph import Hierarchy
from elvira_pddl.hierarchy.baselines import baseline_hierarchy
from elvira_pddl.hierarchy.ga.clustering import IndexedGraph, as_indexed
from elvira_pddl.hierarchy.ga.decode import decode_hierarchy, decode_world
from elvira_pddl.hierarchy.ga.encoding import Individual
from elvira_pddl.hierarchy.ga.records import Evaluation
from elvira_pddl.hpwa.cache import SubproblemCache
from elvira_pddl.lifetime import die_with_parent
from elvira_pddl.optimize.context import FitnessContext
from elvira_pddl.optimize.fitness import FitnessConfig, HierarchyEvaluator
from elvira_pddl.planner.base import PlanStatus
from elvira_pddl.plans.records import TaskPlan
from elvira_pddl.searches import make_engine
from elvira_pddl.tasks import Task
from elvira_pddl.world import World


@dataclass(frozen=True)
class Baseline:
    """A hierarchy made by a builder (``hierarchy.baselines``) rather than the GA; ``seed`` is the builder's."""

    name: str
    seed: int = 0


#: What the pool scores.
Scored = Individual | Baseline
#: Task goal -> the HPWA plan of that task on one hierarchy.
Plans = dict[tuple[Atom, ...], TaskPlan]
#: A job: the context's key and file, what to score, the plans already known for it, whether to measure afresh
#: (an empty subproblem cache, no known plans: a re-measurement), and the cost cap (``HierarchyEvaluator.evaluate``).
Job = tuple[str, str, Scored, Plans, bool, float | None]
_KEEP = 2  # contexts a worker keeps loaded
_MEMO_LIMIT = 5000  # hierarchies whose plans are kept


@dataclass
class _MemoEvaluator(HierarchyEvaluator):
    """An evaluator that takes the plans it is given instead of planning those tasks again."""

    known: Plans = field(default_factory=dict)

    def plan(self, hierarchy: Hierarchy, task: Task, timeout: float | None = None) -> TaskPlan:
        if task.goal in self.known:
            return self.known[task.goal]
        result = super().plan(hierarchy, task, timeout)
        if result.status is not PlanStatus.TIMEOUT or timeout is None or timeout >= self.config.timeout_s:
            self.known[task.goal] = result  # a task cut short by a cap is not what the hierarchy plans
        return result


class _Worker:
    """The state of one worker: its cache and engine, and the contexts it has loaded."""

    def __init__(self, config: FitnessConfig) -> None:
        self.config = config
        self.engine = make_engine(config.engine, config.search)
        self.cache = SubproblemCache(keep_across_versions=True)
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
        key, path, scored, plans, fresh, cap = job
        evaluator, ground = self.scorer(key, path)
        evaluator.known = {} if fresh else dict(plans)
        if isinstance(scored, Baseline):
            hierarchy = baseline_hierarchy(evaluator.plan_world, scored.name, scored.seed)
        else:
            hierarchy = evaluator.hierarchy(decode_world(scored, ground))
        if not fresh:
            return evaluator.evaluate(hierarchy, cap), evaluator.known
        warm = evaluator.cache
        evaluator.cache = SubproblemCache()
        try:
            return evaluator.evaluate(hierarchy, cap), {}
        finally:
            evaluator.cache = warm


_WORKER: _Worker | None = None


def _init(config: FitnessConfig, parent: int) -> None:
    global _WORKER
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides when to stop
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    die_with_parent(parent)
    _WORKER = _Worker(config)


def _ready() -> bool:
    return _WORKER is not None


def _run(job: Job) -> tuple[Evaluation, Plans]:
    assert _WORKER is not None
    return _WORKER.run(job)


class EvaluationPool:
    """Scores individuals and baselines of the current context on ``workers`` processes (1: in this process)."""

    def __init__(self, config: FitnessConfig, workers: int = 2, directory: Path | None = None) -> None:
        """Context files go to ``directory`` (emptied first; default: a new temporary folder, removed on close)."""
        self.config = config
        if directory is None:
            self._dir = Path(tempfile.mkdtemp(prefix="elvira-contexts-"))
        else:
            shutil.rmtree(directory, ignore_errors=True)
            directory.mkdir(parents=True)
            self._dir = directory
        self._local: _Worker | None = None
        self._executor: ProcessPoolExecutor | None = None
        if workers <= 1:
            self._local = _Worker(config)
        else:
            self._executor = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork"),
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

    def _cap(self) -> float | None:
        """``cap_factor`` times the best cost scored in this context so far (None: no cap yet, or none wanted)."""
        if self.config.cap_factor is None:
            return None
        costs = [ev.cost for ev in self._scores.values() if not ev.extra.get("capped") and math.isfinite(ev.cost)]
        return self.config.cap_factor * min(costs) if costs else None

    def _identity(self, item: Scored) -> Hashable:
        """What the evaluation depends on besides the context: the decoded levels, or the baseline."""
        assert self.context is not None
        if isinstance(item, Baseline):
            return item
        return tuple(level.owner for level in decode_hierarchy(item, self.context.ground).levels[1:])

    def _submit(self, job: Job) -> Future[tuple[Evaluation, Plans]]:
        if self._executor is not None:
            return self._executor.submit(_run, job)
        assert self._local is not None
        future: Future[tuple[Evaluation, Plans]] = Future()
        try:
            future.set_result(self._local.run(job))
        except BaseException as exc:  # noqa: BLE001 - handed to the caller through the future, as a process would
            future.set_exception(exc)
        return future

    def evaluate(self, items: Sequence[Scored]) -> list[Evaluation]:
        """One evaluation per item, in order; safe to call from several threads (a hierarchy that another call
        is already scoring is waited for, not scored twice)."""
        assert self.context is not None, "set a context first"
        ids = [self._identity(item) for item in items]
        waiting: dict[Hashable, Future[tuple[Evaluation, Plans]]] = {}
        submitted = 0
        with self._lock:
            for i, item in zip(ids, items):
                if i in self._scores or i in waiting:
                    continue
                if i not in self._running:
                    job = (self.context.key, self._file, item, self._plans.get(i, {}), False, self._cap())
                    self._running[i] = self._submit(job)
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

    def remeasure(self, items: Sequence[Scored]) -> list[Evaluation]:
        """A new measurement of each item, in order: planned again with an empty subproblem cache and no known
        plans, in parallel; nothing is reused and the results are not kept as the items' scores."""
        assert self.context is not None, "set a context first"
        futures = [self._submit((self.context.key, self._file, item, {}, True, self._cap())) for item in items]
        with self._lock:
            self.jobs += len(items)
        return [future.result()[0] for future in futures]

    def close(self, abandon: bool = False) -> None:
        """Stop the workers and delete the context files; with ``abandon`` (an error or a signal is unwinding
        the run) the workers are killed at once instead of finishing their jobs."""
        if self._executor is not None:
            if abandon:
                for process in list(getattr(self._executor, "_processes", {}).values()):
                    process.kill()
            self._executor.shutdown(wait=True, cancel_futures=True)
            self._executor = None
        shutil.rmtree(self._dir, ignore_errors=True)

    def __enter__(self) -> Self:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, *exc: object) -> None:
        self.close(abandon=exc_type is not None)
