"""What an evaluator's workers run, whatever the backend: a job, the context it names, and the worker's state.

A **job** names its context by key and carries what to score (a GA individual, decoded on the worker, or a
named ``Baseline``) and the plans already known for that hierarchy. A **context payload** is the world, tasks
and cost model in plain data, made once per context and loaded by a worker the first time a job names it.
A worker's **state** (``WorkerState``) lives as long as the worker: its warm engine, its subproblem cache (kept
across world versions) and the last contexts it loaded, so that a generation costs the workers only their
evaluations.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from elvira_pddl.atoms import Atom
from elvira_pddl.costmodel import ExecutionCostModel
from elvira_pddl.hierarchy.ahgraph import Hierarchy
from elvira_pddl.hierarchy.baselines import baseline_hierarchy
from elvira_pddl.hierarchy.ga.clustering import IndexedGraph, as_indexed
from elvira_pddl.hierarchy.ga.decode import decode_world
from elvira_pddl.hierarchy.ga.encoding import Individual
from elvira_pddl.hierarchy.ga.records import Evaluation
from elvira_pddl.hpwa.cache import SubproblemCache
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


#: What an evaluator scores.
Scored = Individual | Baseline
#: Task goal -> the HPWA plan of that task on one hierarchy.
Plans = dict[tuple[Atom, ...], TaskPlan]
#: A context in plain data: the world's and the cost model's dictionaries and the weighted tasks.
ContextPayload = tuple[dict[str, Any], tuple[Task, ...], dict[str, Any]]
#: What a job returns: the evaluation, the plans of every task (those it was given and those it made; none
#: unless the job asked for them), the CPU seconds the job took (see ``job_cpu_seconds``) and the evaluation of
#: the job's ``beside`` item (None without one).
Outcome = tuple[Evaluation, Plans, float, Evaluation | None]

KEEP_CONTEXTS = 2  # contexts a worker keeps loaded


@dataclass(frozen=True)
class Job:
    """Score ``item`` against the context ``key``, reusing the ``plans`` already known for its hierarchy; return
    the plans of every task only when ``return_plans`` (they are what a later context may re-score from).

    ``fresh``: measure anew (an empty subproblem cache, no known plans: a re-measurement, see
    ``hierarchy.ga.remeasure``); ``cap``: stop once the cost passes it (``HierarchyEvaluator.evaluate``);
    ``beside`` (with ``fresh``): measure that item too, task by task with ``item``
    (``HierarchyEvaluator.evaluate_together``), so that the two are compared under the same load."""

    key: str
    item: Scored
    plans: Plans
    return_plans: bool = True
    fresh: bool = False
    cap: float | None = None
    beside: Scored | None = None


def job_cpu_seconds() -> float:
    """CPU time of this thread plus that of the finished child processes (the planner's): with one job at a time
    per process, what a job costs is the difference of two readings."""
    times = os.times()
    return time.thread_time() + times.children_user + times.children_system


def context_payload(context: FitnessContext) -> ContextPayload:
    """What a worker needs of a context to score against it."""
    return context.world.to_dict(), tuple(context.tasks), context.model.to_dict()


@dataclass
class _MemoEvaluator(HierarchyEvaluator):
    """An evaluator that takes the plans it is given instead of planning those tasks again."""

    #: None for a re-measurement, which may score several hierarchies at once: every task is planned anew
    known: Plans | None = field(default_factory=dict)

    def plan(self, hierarchy: Hierarchy, task: Task, timeout: float | None = None) -> TaskPlan:
        if self.known is None:
            return super().plan(hierarchy, task, timeout)
        if task.goal in self.known:
            return self.known[task.goal]
        result = super().plan(hierarchy, task, timeout)
        if result.status is not PlanStatus.TIMEOUT or timeout is None or timeout >= self.config.timeout_s:
            self.known[task.goal] = result  # a task cut short by a cap is not what the hierarchy plans
        return result


class WorkerState:
    """The state of one worker: its engine and cache, and the contexts it has loaded (the last two)."""

    def __init__(self, config: FitnessConfig) -> None:
        self.config = config
        self.engine = make_engine(config.engine, config.search)
        self.cache = SubproblemCache(keep_across_versions=True)
        self.loaded: dict[str, tuple[_MemoEvaluator, IndexedGraph]] = {}

    def scorer(self, key: str, payload: Callable[[], ContextPayload]) -> tuple[_MemoEvaluator, IndexedGraph]:
        """The evaluator of context ``key`` (built from ``payload()`` the first time it is named)."""
        if key not in self.loaded:
            world_data, tasks, model_data = payload()
            world = World.from_dict(world_data, "context world")
            model = ExecutionCostModel.from_dict(model_data, world)
            evaluator = _MemoEvaluator(world, list(tasks), model, self.config, self.engine, self.cache)
            while len(self.loaded) >= KEEP_CONTEXTS:
                self.loaded.pop(next(iter(self.loaded)))
            self.loaded[key] = (evaluator, as_indexed(world.graph()))
        return self.loaded[key]

    def run(self, job: Job, payload: Callable[[], ContextPayload]) -> Outcome:
        """Score the job's item; ``payload`` gives the job's context when it is not loaded yet."""
        start = job_cpu_seconds()
        evaluator, ground = self.scorer(job.key, payload)
        known = None if job.fresh else dict(job.plans)
        evaluator.known = known

        def hierarchy(item: Scored) -> Hierarchy:
            if isinstance(item, Baseline):
                return baseline_hierarchy(evaluator.plan_world, item.name, item.seed)
            return evaluator.hierarchy(decode_world(item, ground))

        if known is not None:
            evaluation = evaluator.evaluate(hierarchy(job.item), job.cap)
            return evaluation, known if job.return_plans else {}, job_cpu_seconds() - start, None
        items = [job.item] if job.beside is None else [job.item, job.beside]
        evaluations = evaluator.evaluate_together([hierarchy(item) for item in items], job.cap)  # empty caches
        return evaluations[0], {}, job_cpu_seconds() - start, evaluations[1] if job.beside is not None else None
